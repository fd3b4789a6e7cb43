#pragma once
// The views: the project's named cameras, each with a thumbnail of its image, in the project's
// order. Double-click goes to a view; its check box shows or hides the view's samples in the
// blend; names are edited in place. The buttons add a view from the viewport's camera, import an
// image into the selected view, and move or delete it. Every change goes through the document
// (one undo step each); the list follows the document's change events.

#include <QDockWidget>

#include <functional>
#include <map>
#include <string>

#include "document/project_document.h"

class QListWidget;
class QListWidgetItem;
class QToolButton;

namespace aspect::editor {

class ViewsDock : public QDockWidget {
  Q_OBJECT

 public:
  explicit ViewsDock(ProjectDocument& document, QWidget* parent = nullptr);

  // The selected view's name, or empty.
  std::string selectedView() const;
  void select(const std::string& name);
  QListWidget* list() const { return list_; }

 Q_SIGNALS:
  void goToViewRequested(const std::string& name);
  void addViewRequested();
  void editCameraRequested(const std::string& name);
  void importImageRequested(const std::string& name);
  void errorOccurred(const QString& message);

 private:
  void rebuild();
  void updateButtons();
  QIcon thumbnail(const project::View& view);

  ProjectDocument& document_;
  QListWidget* list_;
  QToolButton *add_, *camera_, *import_, *up_, *down_, *remove_;
  bool rebuilding_ = false;
  std::map<std::string, QIcon> thumbnails_;  // by image path
};

}  // namespace aspect::editor
