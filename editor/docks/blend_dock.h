#pragma once
// How the preview blends the views: samples per direction (1 switches crisply from one view's
// colour to the next, 4 to 6 blend neighbours), the direction bins samples are sorted into, and
// YIQ (intensity from the samples facing the right way, colour from those nearest on the
// surface). Each change is one undo step (a slider drag merges into one) and the preview bakes
// again in the background. A scrubber moves the viewport's camera between two chosen views, to
// watch one view's drawing hand over to the next; a sphere shows which directions hold data.

#include <QDockWidget>

#include "document/project_document.h"

class QCheckBox;
class QComboBox;
class QLabel;
class QSlider;

namespace aspect::editor {

class DirectionSphere;

class BlendDock : public QDockWidget {
  Q_OBJECT

 public:
  explicit BlendDock(ProjectDocument& document, QWidget* parent = nullptr);
  QSlider* samplesSlider() const { return samples_; }
  QCheckBox* yiqBox() const { return yiq_; }
  QSlider* scrubber() const { return between_; }
  QComboBox* fromView() const { return from_; }
  QComboBox* toView() const { return to_; }
  DirectionSphere* directionSphere() const { return sphere_; }

 Q_SIGNALS:
  void errorOccurred(const QString& message);
  // The scrubber moved: show the camera a fraction t of the way from view `from` to `to`.
  void betweenViewsRequested(const std::string& from, const std::string& to, double t);
  // The scrubber is being dragged (true) or let go (false).
  void scrubbing(bool dragging);

 private:
  void showSettings();
  void listViews();
  void showDirections();
  void apply(const project::Settings& settings);

  ProjectDocument& document_;
  QSlider* samples_;
  QLabel* samplesValue_;
  QComboBox* bins_;
  QCheckBox* yiq_;
  QComboBox *from_, *to_;
  QSlider* between_;
  DirectionSphere* sphere_;
  bool showing_ = false;
};

}  // namespace aspect::editor
