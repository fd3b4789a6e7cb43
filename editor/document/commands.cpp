#include "document/commands.h"

#include <QObject>

namespace aspect::editor {
namespace {

QString shown(const std::string& name) {
  return "\u201c" + QString::fromStdString(name) + "\u201d";
}

}  // namespace

AddViewCommand::AddViewCommand(ProjectDocument& document, size_t index, project::View view)
    : document_(document), index_(index), name_(view.name), view_(TakenView{std::move(view), {}}) {
  setText(QObject::tr("Add view %1").arg(shown(name_)));
}
void AddViewCommand::redo() {
  document_.applyInsertView(index_, std::move(*view_));
}
void AddViewCommand::undo() {
  view_ = document_.applyTakeView(name_);
}

RemoveViewCommand::RemoveViewCommand(ProjectDocument& document, const std::string& name)
    : document_(document), name_(name), index_(document.project().indexOf(name).value_or(0)) {
  setText(QObject::tr("Delete view %1").arg(shown(name_)));
}
void RemoveViewCommand::redo() {
  view_ = document_.applyTakeView(name_);
}
void RemoveViewCommand::undo() {
  document_.applyInsertView(index_, std::move(*view_));
}

RenameViewCommand::RenameViewCommand(ProjectDocument& document, std::string from, std::string to)
    : document_(document), from_(std::move(from)), to_(std::move(to)) {
  setText(QObject::tr("Rename view %1 to %2").arg(shown(from_), shown(to_)));
}
void RenameViewCommand::redo() {
  document_.applyRename(from_, to_);
}
void RenameViewCommand::undo() {
  document_.applyRename(to_, from_);
}

MoveViewCommand::MoveViewCommand(ProjectDocument& document, std::string name, size_t from,
                                 size_t to)
    : document_(document), name_(std::move(name)), from_(from), to_(to) {
  setText(QObject::tr("Move view %1").arg(shown(name_)));
}
void MoveViewCommand::redo() {
  document_.applyMove(name_, to_);
}
void MoveViewCommand::undo() {
  document_.applyMove(name_, from_);
}

SetViewWeightCommand::SetViewWeightCommand(ProjectDocument& document, std::string name, float from,
                                           float to)
    : document_(document), name_(std::move(name)), from_(from), to_(to) {
  setText(to == 0.0f     ? QObject::tr("Hide view %1").arg(shown(name_))
          : from == 0.0f ? QObject::tr("Show view %1").arg(shown(name_))
                         : QObject::tr("Change the weight of view %1").arg(shown(name_)));
}
void SetViewWeightCommand::redo() {
  document_.applyWeight(name_, to_);
}
void SetViewWeightCommand::undo() {
  document_.applyWeight(name_, from_);
}

SetViewImageCommand::SetViewImageCommand(ProjectDocument& document, std::string name,
                                         ViewImage image, const QString& text)
    : document_(document), name_(std::move(name)), other_(std::move(image)) {
  setText(text);
}
void SetViewImageCommand::redo() {
  other_ = document_.applyViewImage(name_, std::move(other_));
}
void SetViewImageCommand::undo() {
  other_ = document_.applyViewImage(name_, std::move(other_));
}

PaintStrokeCommand::PaintStrokeCommand(ProjectDocument& document, std::string name,
                                       paint::PixelRect rect, std::vector<float> before,
                                       std::vector<float> after, bool eraser, bool viewHadPaint)
    : document_(document),
      name_(std::move(name)),
      rect_(rect),
      before_(std::move(before)),
      after_(std::move(after)),
      viewHadPaint_(viewHadPaint) {
  setText(eraser ? QObject::tr("Erase in view %1").arg(shown(name_))
                 : QObject::tr("Paint in view %1").arg(shown(name_)));
}
// The first redo (at push) finds the pixels painted already; it writes them again all the same,
// which is cheap and makes every redo the same.
void PaintStrokeCommand::redo() {
  document_.applyPaint(name_, rect_, after_);
}
void PaintStrokeCommand::undo() {
  document_.applyPaint(name_, rect_, before_, viewHadPaint_);
}

SetLayerVisibleCommand::SetLayerVisibleCommand(ProjectDocument& document, std::string name,
                                               bool paintLayer, bool visible)
    : document_(document), name_(std::move(name)), paintLayer_(paintLayer), visible_(visible) {
  const QString layer = paintLayer ? QObject::tr("paint") : QObject::tr("image");
  setText((visible ? QObject::tr("Show the %1 of view %2") : QObject::tr("Hide the %1 of view %2"))
              .arg(layer, shown(name_)));
}
void SetLayerVisibleCommand::redo() {
  document_.applyLayerVisible(name_, paintLayer_, visible_);
}
void SetLayerVisibleCommand::undo() {
  document_.applyLayerVisible(name_, paintLayer_, !visible_);
}

ClearPaintCommand::ClearPaintCommand(ProjectDocument& document, std::string name)
    : document_(document), name_(std::move(name)) {
  setText(QObject::tr("Clear the paint of view %1").arg(shown(name_)));
}
void ClearPaintCommand::redo() {
  layer_ = document_.applyPaintLayer(name_, std::nullopt);
}
void ClearPaintCommand::undo() {
  document_.applyPaintLayer(name_, std::move(layer_));
}

SetViewCameraCommand::SetViewCameraCommand(ProjectDocument& document, std::string name,
                                           camera::Camera from, camera::Camera to,
                                           const QString& text, int mergeKey)
    : document_(document),
      name_(std::move(name)),
      from_(std::move(from)),
      to_(std::move(to)),
      mergeKey_(mergeKey) {
  setText(text);
}
void SetViewCameraCommand::redo() {
  document_.applyCamera(name_, to_);
}
void SetViewCameraCommand::undo() {
  document_.applyCamera(name_, from_);
}
bool SetViewCameraCommand::mergeWith(const QUndoCommand* other) {
  const auto* next = static_cast<const SetViewCameraCommand*>(other);
  if (next->mergeKey_ != mergeKey_ || next->name_ != name_) return false;
  to_ = next->to_;
  return true;
}

SetSettingsCommand::SetSettingsCommand(ProjectDocument& document, const project::Settings& from,
                                       const project::Settings& to)
    : document_(document), from_(from), to_(to) {
  if (from.samplesPerDirection != to.samplesPerDirection)
    setText(QObject::tr("Samples per direction: %1").arg(to.samplesPerDirection));
  else if (from.yiq != to.yiq)
    setText(to.yiq ? QObject::tr("Blend in YIQ") : QObject::tr("Blend in RGB"));
  else
    setText(QObject::tr("Direction bins: %1").arg(to.directionBinTarget));
}
void SetSettingsCommand::redo() {
  document_.applySettings(to_);
}
void SetSettingsCommand::undo() {
  document_.applySettings(from_);
}

int SetSettingsCommand::changedFields() const {
  return (from_.samplesPerDirection != to_.samplesPerDirection ? 1 : 0) |
         (from_.yiq != to_.yiq ? 2 : 0) |
         (from_.directionBinTarget != to_.directionBinTarget ? 4 : 0);
}

bool SetSettingsCommand::mergeWith(const QUndoCommand* other) {
  const auto* next = static_cast<const SetSettingsCommand*>(other);
  // A toggle (YIQ) never merges: two clicks are two steps.
  if (changedFields() != next->changedFields() || changedFields() != 1) return false;
  to_ = next->to_;
  setText(next->text());
  return true;
}

}  // namespace aspect::editor
