#pragma once
// The editor's window: the viewport in the middle, the views and blend docks beside it, the
// menus (File, Edit, View, Views) with the usual shortcuts, and a status bar with the sample
// count and the background work under way. One project per window; opening another replaces it
// (after asking to save changes).

#include <QFutureWatcher>
#include <QMainWindow>

#include <filesystem>
#include <memory>

#include "aspect/asset/gltf_export.h"
#include "document/image_import.h"
#include "document/project_document.h"

class QLabel;
class QMenu;
class QProgressBar;
class QProgressDialog;

namespace aspect::editor {

class CameraDialog;
class ExportDialog;

class Autosaver;
class BlendDock;
class PaintDock;
class PreviewEngine;
class ViewsDock;
class Viewport;
enum class SurfaceOverlay : int;

class MainWindow : public QMainWindow {
  Q_OBJECT

 public:
  MainWindow();
  ~MainWindow() override;

  // Opens a project (.aspect) or starts a new one on a mesh (.obj); false (after telling the
  // user) when it cannot be opened.
  bool openFile(const std::filesystem::path& path);
  bool save();
  bool saveAs(const std::filesystem::path& path);
  // Imports an image into a view in the background; the edit lands when the capture is done.
  void importImage(const std::string& view, const std::filesystem::path& image);
  void addViewFromViewport(const std::string& name);
  // Shows (or hides) the coverage heat map instead of the blend (View → Show Coverage).
  void showCoverage(bool on);
  // View → Show Chart Boundaries, Show Control Mesh, Show the Selected View's Samples.
  QAction* overlayAction(SurfaceOverlay overlay) const { return overlayActions_[int(overlay)]; }
  // Opens the camera dialog on a view (dialogs/camera_dialog.h), looking through it.
  CameraDialog* editCamera(const std::string& name);

  // Offers to recover what an editor that did not close normally autosaved; true when a project
  // was recovered (it is then the window's document).
  bool offerRecovery();
  // Where autosaves go (defaultAutosaveRoot() unless set, before a document is opened).
  void setAutosaveRoot(const std::filesystem::path& root) { autosaveRoot_ = root; }

  ProjectDocument* document() const { return document_.get(); }
  Autosaver* autosaver() const { return autosaver_.get(); }
  PreviewEngine* previewEngine() const { return engine_.get(); }
  Viewport* viewport() const { return viewport_; }
  ViewsDock* viewsDock() const { return viewsDock_; }
  BlendDock* blendDock() const { return blendDock_; }
  PaintDock* paintDock() const { return paintDock_; }
  // True from importImage() until its edit has landed (or failed).
  bool importing() const { return importing_; }
  // Exports the preview's image representation as a glTF asset (File → Export Asset), in the
  // background behind a progress dialog whose Cancel stops it (nothing is then written). False,
  // after telling the user, when there is nothing to export yet (no samples, or the preview is
  // still baking the latest edit); false and nothing else while an export is under way.
  bool exportAsset(const std::filesystem::path& path, const asset::ExportOptions& options);
  // File → Export Asset: the dialog of choices (window-modal, open on return), which exports
  // when accepted; null without a document.
  ExportDialog* chooseAndExport();
  bool exporting() const { return exporting_; }
  // The last export's outcome: empty when it succeeded, else what went wrong ("cancelled").
  const QString& exportProblem() const { return exportProblem_; }

 protected:
  void closeEvent(QCloseEvent* event) override;
  void dragEnterEvent(QDragEnterEvent* event) override;
  void dropEvent(QDropEvent* event) override;

 private:
  void setDocument(std::unique_ptr<ProjectDocument> document);
  bool maybeSave();
  void showError(const QString& message);
  void updateTitle();
  void updateStatus();
  void addRecent(const std::filesystem::path& path);
  void rebuildRecentMenu();
  void chooseAndOpen();
  void chooseAndSaveAs();
  void chooseAndImport(const std::string& view);
  void askAndAddView();
  void stopExport();
  void buildMenus();

  std::unique_ptr<ProjectDocument> document_;
  std::unique_ptr<Autosaver> autosaver_;
  std::filesystem::path autosaveRoot_;
  std::unique_ptr<PreviewEngine> engine_;
  Viewport* viewport_ = nullptr;
  ViewsDock* viewsDock_ = nullptr;
  BlendDock* blendDock_ = nullptr;
  PaintDock* paintDock_ = nullptr;

  QMenu* recentMenu_ = nullptr;
  QAction *undo_ = nullptr, *redo_ = nullptr;
  QAction* coverage_ = nullptr;      // View → Show Coverage
  QAction* overlayActions_[3] = {};  // View → Show Chart Boundaries, Control Mesh, Samples
  QLabel* samplesLabel_ = nullptr;
  QLabel* workLabel_ = nullptr;
  QProgressBar* progress_ = nullptr;
  QString previewStatus_;

  QFutureWatcher<std::shared_ptr<Expected<ImageImport>>> import_;
  std::string importView_;
  bool importing_ = false;
  std::shared_ptr<std::atomic<bool>> importCancel_;

  QFutureWatcher<Status> export_;
  bool exporting_ = false;
  std::shared_ptr<std::atomic<bool>> exportCancel_;
  QProgressDialog* exportProgress_ = nullptr;
  std::filesystem::path exportPath_;
  QString exportProblem_;
};

}  // namespace aspect::editor
