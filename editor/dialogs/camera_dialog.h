#pragma once
// A view's camera, edited by the numbers (as a look-at or as K R t) and lined up with its image:
// the image moved, scaled and turned over the model, which changes the camera and never the
// image (camera/image_alignment.h). Every change shows at once, through the viewport looking
// through the view with the image over the model; all of one dialog's changes are one undo
// step, and Cancel takes them back.

#include <QDialog>

#include <array>
#include <string>

#include "aspect/camera/camera.h"

class QDoubleSpinBox;
class QLabel;
class QSlider;
class QTabWidget;

namespace aspect::editor {

class ProjectDocument;
class Viewport;

class CameraDialog : public QDialog {
  Q_OBJECT

 public:
  CameraDialog(ProjectDocument& document, Viewport& viewport, std::string view,
               QWidget* parent = nullptr);
  ~CameraDialog() override;

  void done(int result) override;
  // Opens the point pairs dialog (dialogs/point_pairs_dialog.h) and applies its solved camera.
  void solveFromPoints();

 private:
  void fillFrom(const camera::Camera& camera);
  // The camera the current tab's fields give, or the problem with them.
  Expected<camera::Camera> fieldsCamera() const;
  void applyFields();
  // `camera` becomes the view's and the alignment starts again from it.
  void startAlignmentFrom(const camera::Camera& camera);
  void alignmentChanged();

  void setCamera(const camera::Camera& camera);
  void showProblem(const QString& problem);

  ProjectDocument& document_;
  Viewport& viewport_;
  std::string view_;
  camera::Camera original_, base_;  // at opening, and before the alignment
  int mergeKey_;
  int undoIndexAtOpen_;
  double overlayAtOpen_;

  QTabWidget* tabs_;
  std::array<QDoubleSpinBox*, 3> eye_{}, target_{}, up_{};
  QDoubleSpinBox* fov_ = nullptr;
  std::array<QDoubleSpinBox*, 9> K_{}, R_{};
  std::array<QDoubleSpinBox*, 3> t_{};
  QDoubleSpinBox *offsetX_, *offsetY_, *scale_, *rotation_;
  QSlider* opacity_;
  QLabel* problem_;
  bool filling_ = false;
};

}  // namespace aspect::editor
