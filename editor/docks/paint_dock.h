#pragma once
// The brush and the selected view's layers: the tool (navigate, brush, eraser, eyedropper), the
// brush's colour, size, hardness and opacity, and for the view selected in the Views dock
// whether its image and its paint take part in its samples, and clearing its paint. Brush
// settings are preferences (QSettings), not project edits; the layer controls are undoable edits.

#include <QDockWidget>

#include <string>

#include "aspect/paint/brush.h"
#include "document/project_document.h"
#include "viewport/viewport.h"

class QButtonGroup;
class QCheckBox;
class QLabel;
class QPushButton;
class QSlider;
class QToolButton;

namespace aspect::editor {

class PaintDock : public QDockWidget {
  Q_OBJECT

 public:
  explicit PaintDock(ProjectDocument& document, QWidget* parent = nullptr);

  paint::Brush brush() const;
  Tool tool() const { return tool_; }
  void setTool(Tool tool);
  // The colour (sRGB) the brush paints.
  void setColour(const QColor& colour);
  // The view whose layers the dock shows (empty: none).
  void setView(const std::string& view);

 Q_SIGNALS:
  void toolChanged(aspect::editor::Tool tool);
  void brushChanged(const aspect::paint::Brush& brush);
  void errorOccurred(const QString& message);

 private:
  void emitBrush();
  void showLayers();

  ProjectDocument& document_;
  Tool tool_ = Tool::Navigate;
  QButtonGroup* tools_;
  QColor colour_;
  QPushButton* colourButton_;
  QSlider *radius_, *hardness_, *opacity_;
  QLabel *radiusValue_, *hardnessValue_, *opacityValue_;
  std::string view_;
  QLabel* viewLabel_;
  QCheckBox *showImage_, *showPaint_;
  QPushButton* clear_;
  bool showing_ = false;
};

}  // namespace aspect::editor
