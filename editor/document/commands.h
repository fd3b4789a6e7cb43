#pragma once
// One undo command per edit of a ProjectDocument. Each holds what it needs to apply and revert
// itself (a removed view whole, an image's samples before and after) and calls the document's
// apply* functions, which emit the change events.

#include <QUndoCommand>

#include <optional>
#include <string>

#include "document/project_document.h"

namespace aspect::editor {

class AddViewCommand : public QUndoCommand {
 public:
  AddViewCommand(ProjectDocument& document, size_t index, project::View view);
  void redo() override;
  void undo() override;

 private:
  ProjectDocument& document_;
  size_t index_;
  std::string name_;
  std::optional<TakenView> view_;  // while undone
};

class RemoveViewCommand : public QUndoCommand {
 public:
  RemoveViewCommand(ProjectDocument& document, const std::string& name);
  void redo() override;
  void undo() override;

 private:
  ProjectDocument& document_;
  std::string name_;
  size_t index_ = 0;
  std::optional<TakenView> view_;  // while done
};

class RenameViewCommand : public QUndoCommand {
 public:
  RenameViewCommand(ProjectDocument& document, std::string from, std::string to);
  void redo() override;
  void undo() override;

 private:
  ProjectDocument& document_;
  std::string from_, to_;
};

class MoveViewCommand : public QUndoCommand {
 public:
  MoveViewCommand(ProjectDocument& document, std::string name, size_t from, size_t to);
  void redo() override;
  void undo() override;

 private:
  ProjectDocument& document_;
  std::string name_;
  size_t from_, to_;
};

class SetViewWeightCommand : public QUndoCommand {
 public:
  SetViewWeightCommand(ProjectDocument& document, std::string name, float from, float to);
  void redo() override;
  void undo() override;

 private:
  ProjectDocument& document_;
  std::string name_;
  float from_, to_;
};

// Consecutive changes with one merge key (a camera dialog's session) are one step.
class SetViewCameraCommand : public QUndoCommand {
 public:
  SetViewCameraCommand(ProjectDocument& document, std::string name, camera::Camera from,
                       camera::Camera to, const QString& text, int mergeKey);
  void redo() override;
  void undo() override;
  int id() const override { return mergeKey_ > 0 ? 2 : -1; }
  bool mergeWith(const QUndoCommand* other) override;

 private:
  ProjectDocument& document_;
  std::string name_;
  camera::Camera from_, to_;
  int mergeKey_;
};

class SetViewImageCommand : public QUndoCommand {
 public:
  SetViewImageCommand(ProjectDocument& document, std::string name, ViewImage image,
                      const QString& text);
  void redo() override;
  void undo() override;

 private:
  ProjectDocument& document_;
  std::string name_;
  ViewImage other_;  // what the view does not have now: the new image while undone, the old one
                     // while done
};

// One stroke: the pixels of the rectangle it changed, before and after.
class PaintStrokeCommand : public QUndoCommand {
 public:
  PaintStrokeCommand(ProjectDocument& document, std::string name, paint::PixelRect rect,
                     std::vector<float> before, std::vector<float> after, bool eraser,
                     bool viewHadPaint);
  void redo() override;
  void undo() override;

 private:
  ProjectDocument& document_;
  std::string name_;
  paint::PixelRect rect_;
  std::vector<float> before_, after_;
  bool viewHadPaint_;
};

class SetLayerVisibleCommand : public QUndoCommand {
 public:
  SetLayerVisibleCommand(ProjectDocument& document, std::string name, bool paintLayer,
                         bool visible);
  void redo() override;
  void undo() override;

 private:
  ProjectDocument& document_;
  std::string name_;
  bool paintLayer_, visible_;
};

class ClearPaintCommand : public QUndoCommand {
 public:
  ClearPaintCommand(ProjectDocument& document, std::string name);
  void redo() override;
  void undo() override;

 private:
  ProjectDocument& document_;
  std::string name_;
  std::optional<io::ImageRGBA> layer_;  // while done
};

// Consecutive changes of the same field merge (a slider dragged through 2, 3, 4 is one step).
class SetSettingsCommand : public QUndoCommand {
 public:
  SetSettingsCommand(ProjectDocument& document, const project::Settings& from,
                     const project::Settings& to);
  void redo() override;
  void undo() override;
  int id() const override { return 1; }
  bool mergeWith(const QUndoCommand* other) override;

 private:
  // Which fields differ between from_ and to_ (a bit each).
  int changedFields() const;
  ProjectDocument& document_;
  project::Settings from_, to_;
};

}  // namespace aspect::editor
