#include "window/main_window.h"

#include <QAction>
#include <QApplication>
#include <QCloseEvent>
#include <QDockWidget>
#include <QDragEnterEvent>
#include <QFileDialog>
#include <QFileInfo>
#include <QIcon>
#include <QInputDialog>
#include <QLabel>
#include <QListWidget>
#include <QMenuBar>
#include <QMessageBox>
#include <QMimeData>
#include <QProgressBar>
#include <QProgressDialog>
#include <QPushButton>
#include <QSettings>
#include <QStatusBar>
#include <QtConcurrent/QtConcurrentRun>

#include "aspect/camera/preset_views.h"
#include "dialogs/camera_dialog.h"
#include "dialogs/export_dialog.h"
#include "docks/blend_dock.h"
#include "docks/direction_sphere.h"
#include "docks/paint_dock.h"
#include "docks/views_dock.h"
#include "document/autosave.h"
#include "preview/preview_engine.h"
#include "viewport/viewport.h"

namespace aspect::editor {
namespace {

constexpr int kMaxRecent = 8;
constexpr int kDefaultAutosaveSeconds = 60;
constexpr char kRecentKey[] = "recentFiles";

QString display(const std::filesystem::path& path) {
  return QString::fromStdString(path.filename().string());
}

bool isMesh(const std::filesystem::path& path) {
  std::string ext = path.extension().string();
  for (char& c : ext) c = char(std::tolower(static_cast<unsigned char>(c)));
  return ext == ".obj";
}

}  // namespace

MainWindow::MainWindow() {
  setObjectName("mainWindow");
  setAcceptDrops(true);
  setDockNestingEnabled(true);
  resize(1280, 800);
  buildMenus();
  samplesLabel_ = new QLabel(this);
  workLabel_ = new QLabel(this);
  progress_ = new QProgressBar(this);
  progress_->setRange(0, 100);
  progress_->setMaximumWidth(160);
  progress_->setTextVisible(true);
  progress_->hide();
  statusBar()->addWidget(samplesLabel_);
  statusBar()->addPermanentWidget(workLabel_);
  statusBar()->addPermanentWidget(progress_);
  connect(&import_, &QFutureWatcher<std::shared_ptr<Expected<ImageImport>>>::finished, this,
          [this] {
            if (!importing_) return;  // the document it was for is gone
            std::shared_ptr<Expected<ImageImport>> result = import_.result();
            importing_ = false;
            progress_->hide();
            workLabel_->setText(previewStatus_);
            if (!document_) return;
            if (!result->ok()) return showError(QString::fromStdString(result->error().message));
            ImageImport& imported = **result;
            const QString name = display(*imported.image.image);
            const Status s = document_->setViewImage(
                importView_, std::move(imported.image),
                tr("Import %1 into %2").arg(name, QString::fromStdString(importView_)));
            if (!s.ok()) showError(QString::fromStdString(s.error().message));
            statusBar()->showMessage(
                tr("%1: %2 samples")
                    .arg(name)
                    .arg(document_->project().findView(importView_)
                             ? document_->project().findView(importView_)->samples.size()
                             : 0),
                8000);
          });
  connect(&export_, &QFutureWatcher<Status>::finished, this, [this] {
    if (!exporting_) return;
    exporting_ = false;
    const Status result = export_.result();
    if (exportProgress_) {
      exportProgress_->reset();
      exportProgress_->hide();  // reset() alone hides only an auto-closing dialog
    }
    if (!result.ok()) {
      exportProblem_ = QString::fromStdString(result.error().message);
      if (*exportCancel_)
        statusBar()->showMessage(tr("Export cancelled; nothing was written"), 8000);
      else
        showError(exportProblem_);
      return;
    }
    exportProblem_.clear();
    std::error_code ec;
    const auto bytes = std::filesystem::file_size(exportPath_, ec);
    statusBar()->showMessage(
        tr("Exported %1 (%2 MB)").arg(display(exportPath_)).arg(double(bytes) / 1e6, 0, 'f', 1),
        8000);
  });
  auto* hint = new QLabel(tr("Open a project (.aspect) or a mesh (.obj) with File \u2192 Open, or "
                             "drop one here."),
                          this);
  hint->setAlignment(Qt::AlignCenter);
  setCentralWidget(hint);
  updateTitle();
  updateStatus();
}

MainWindow::~MainWindow() {
  if (importCancel_) *importCancel_ = true;
  import_.waitForFinished();
  stopExport();
  // The viewport and docks refer to the document and the engine: they go first.
  delete viewport_;
  delete viewsDock_;
  delete blendDock_;
  delete paintDock_;
  engine_.reset();
  autosaver_.reset();
  document_.reset();
}

void MainWindow::buildMenus() {
  QMenu* file = menuBar()->addMenu(tr("&File"));
  QAction* open = file->addAction(tr("&Open\u2026"), this, &MainWindow::chooseAndOpen);
  open->setShortcut(QKeySequence::Open);
  open->setToolTip(tr("Open a project, or start one on a mesh (OBJ)"));
  recentMenu_ = file->addMenu(tr("Open &Recent"));
  rebuildRecentMenu();
  file->addSeparator();
  QAction* saveAction = file->addAction(tr("&Save"), this, [this] { save(); });
  saveAction->setShortcut(QKeySequence::Save);
  QAction* saveAsAction = file->addAction(tr("Save &As\u2026"), this, &MainWindow::chooseAndSaveAs);
  saveAsAction->setShortcut(QKeySequence::SaveAs);
  file->addSeparator();
  QAction* exportAction =
      file->addAction(tr("&Export Asset\u2026"), this, &MainWindow::chooseAndExport);
  exportAction->setShortcut(QKeySequence(tr("Ctrl+E")));
  exportAction->setToolTip(tr("Write the project as a glTF asset for renderers and web viewers"));
  file->addSeparator();
  QAction* quit = file->addAction(tr("&Quit"), this, &QWidget::close);
  quit->setShortcut(QKeySequence::Quit);

  QMenu* edit = menuBar()->addMenu(tr("&Edit"));
  undo_ = edit->addAction(tr("&Undo"));
  undo_->setShortcut(QKeySequence::Undo);
  redo_ = edit->addAction(tr("&Redo"));
  redo_->setShortcuts({QKeySequence::Redo, QKeySequence(Qt::CTRL | Qt::SHIFT | Qt::Key_Z)});
  connect(undo_, &QAction::triggered, this, [this] {
    if (document_) document_->undoStack().undo();
  });
  connect(redo_, &QAction::triggered, this, [this] {
    if (document_) document_->undoStack().redo();
  });

  QMenu* view = menuBar()->addMenu(tr("&View"));
  QAction* frame = view->addAction(tr("&Frame All"), this, [this] {
    if (viewport_) viewport_->frameAll();
  });
  frame->setShortcut(Qt::Key_F);
  coverage_ = view->addAction(tr("Show &Coverage"), this, &MainWindow::showCoverage);
  coverage_->setCheckable(true);
  coverage_->setShortcut(Qt::Key_C);
  coverage_->setToolTip(tr("Instead of the blend, how many views saw each point of the surface"));
  const struct {
    const char* text;
    SurfaceOverlay overlay;
    Qt::Key key;
    const char* tip;
  } overlayActions[] = {
      {"Show Chart &Boundaries", SurfaceOverlay::ChartBoundaries, Qt::Key_G,
       "Lines where each chart of the atlas takes over from its neighbours"},
      {"Show Control &Mesh", SurfaceOverlay::ControlMesh, Qt::Key_M,
       "The control mesh the smooth surface is made from; its hidden edges faint"},
      {"Show the Selected View's &Samples", SurfaceOverlay::ViewSamples, Qt::Key_S,
       "Dots where the samples of the view selected in Views lie on the surface"},
  };
  for (const auto& o : overlayActions) {
    QAction* action = view->addAction(tr(o.text), this, [this, overlay = o.overlay](bool on) {
      if (viewport_) viewport_->setOverlayShown(overlay, on);
    });
    action->setCheckable(true);
    action->setShortcut(o.key);
    action->setToolTip(tr(o.tip));
    overlayActions_[int(o.overlay)] = action;
  }
  view->addSeparator();
  struct AxisAction {
    const char* text;
    Axis axis;
    QKeySequence key;
  };
  const AxisAction axes[] = {
      {"Front", Axis::Front, QKeySequence(Qt::KeypadModifier | Qt::Key_1)},
      {"Back", Axis::Back, QKeySequence(Qt::ControlModifier | Qt::KeypadModifier | Qt::Key_1)},
      {"Right", Axis::Right, QKeySequence(Qt::KeypadModifier | Qt::Key_3)},
      {"Left", Axis::Left, QKeySequence(Qt::ControlModifier | Qt::KeypadModifier | Qt::Key_3)},
      {"Top", Axis::Top, QKeySequence(Qt::KeypadModifier | Qt::Key_7)},
      {"Bottom", Axis::Bottom, QKeySequence(Qt::ControlModifier | Qt::KeypadModifier | Qt::Key_7)},
  };
  for (const AxisAction& a : axes) {
    QAction* action =
        view->addAction(tr("Look from the %1").arg(tr(a.text)), this, [this, axis = a.axis] {
          if (viewport_) viewport_->lookAlong(axis);
        });
    action->setShortcut(a.key);
  }
  view->addSeparator();
  view->setObjectName("viewMenu");

  QMenu* tools = menuBar()->addMenu(tr("&Tools"));
  const struct {
    const char* text;
    const char* icon;
    Tool tool;
    Qt::Key key;
  } toolActions[] = {{"&Navigate", "navigate", Tool::Navigate, Qt::Key_N},
                     {"&Brush", "brush", Tool::Brush, Qt::Key_B},
                     {"&Eraser", "eraser", Tool::Eraser, Qt::Key_E},
                     {"Eye&dropper", "eyedropper", Tool::Eyedropper, Qt::Key_I}};
  for (const auto& t : toolActions) {
    QAction* action = tools->addAction(QIcon(QString(":/icons/%1.svg").arg(t.icon)), tr(t.text),
                                       this, [this, tool = t.tool] {
                                         if (paintDock_) paintDock_->setTool(tool);
                                       });
    action->setShortcut(t.key);
  }

  QMenu* views = menuBar()->addMenu(tr("View&s"));
  views->addAction(QIcon(":/icons/add.svg"), tr("&Add View From the Viewport\u2026"), this,
                   &MainWindow::askAndAddView);
  views->addAction(QIcon(":/icons/import.svg"), tr("&Import Image Into the Selected View\u2026"),
                   this, [this] {
                     if (viewsDock_ && !viewsDock_->selectedView().empty())
                       chooseAndImport(viewsDock_->selectedView());
                   });
  views->addAction(tr("Add the &Nine Fish Views"), this, [this] {
    if (!document_) return;
    const Status s = document_->addPresetViews({}, camera::kPresetWidth, camera::kPresetHeight);
    if (!s.ok()) showError(QString::fromStdString(s.error().message));
  });
  views->addAction(QIcon(":/icons/camera.svg"), tr("Edit the Selected View's &Camera\u2026"), this,
                   [this] {
                     if (viewsDock_ && !viewsDock_->selectedView().empty())
                       editCamera(viewsDock_->selectedView());
                   });
}

void MainWindow::setDocument(std::unique_ptr<ProjectDocument> document) {
  if (importCancel_) *importCancel_ = true;
  import_.waitForFinished();
  importing_ = false;
  stopExport();
  progress_->hide();
  delete viewport_;
  delete viewsDock_;
  delete blendDock_;
  delete paintDock_;
  viewport_ = nullptr;
  viewsDock_ = nullptr;
  blendDock_ = nullptr;
  paintDock_ = nullptr;
  engine_.reset();
  autosaver_.reset();
  document_ = std::move(document);
  if (!document_) return;

  const int seconds = QSettings().value("autosaveSeconds", kDefaultAutosaveSeconds).toInt();
  autosaver_ = std::make_unique<Autosaver>(
      *document_, autosaveRoot_.empty() ? defaultAutosaveRoot() : autosaveRoot_, seconds);
  connect(autosaver_.get(), &Autosaver::saved, this, [this] {
    statusBar()->showMessage(
        tr("Autosaved at %1").arg(autosaver_->lastSaved().toString("HH:mm:ss")), 3000);
  });
  connect(autosaver_.get(), &Autosaver::failed, this, [this](const QString& message) {
    statusBar()->showMessage(tr("Autosave failed: %1").arg(message), 10000);
  });

  engine_ = std::make_unique<PreviewEngine>(*document_);
  viewport_ = new Viewport(*document_, *engine_, this);
  if (coverage_) coverage_->setChecked(false);  // a new viewport shows the blend
  setCentralWidget(viewport_);
  viewsDock_ = new ViewsDock(*document_, this);
  blendDock_ = new BlendDock(*document_, this);
  paintDock_ = new PaintDock(*document_, this);
  addDockWidget(Qt::RightDockWidgetArea, viewsDock_);
  addDockWidget(Qt::RightDockWidgetArea, paintDock_);
  addDockWidget(Qt::RightDockWidgetArea, blendDock_);
  tabifyDockWidget(paintDock_, blendDock_);
  paintDock_->raise();
  viewport_->setBrush(paintDock_->brush());
  connect(paintDock_, &PaintDock::toolChanged, viewport_, &Viewport::setTool);
  connect(paintDock_, &PaintDock::brushChanged, viewport_, &Viewport::setBrush);
  connect(paintDock_, &PaintDock::errorOccurred, this, &MainWindow::showError);
  connect(viewport_, &Viewport::colourPicked, paintDock_, [this](const QColor& c) {
    paintDock_->setColour(c);
    paintDock_->setTool(Tool::Brush);
  });
  connect(viewport_, &Viewport::hint, this,
          [this](const QString& text) { statusBar()->showMessage(text, 5000); });
  connect(viewsDock_->list(), &QListWidget::currentItemChanged, paintDock_, [this] {
    paintDock_->setView(viewsDock_->selectedView());
    viewport_->setSampleSitesView(viewsDock_->selectedView());
  });
  paintDock_->setView(viewsDock_->selectedView());
  viewport_->setSampleSitesView(viewsDock_->selectedView());
  // A new viewport shows the overlays the menu has on.
  for (int k = 0; k < 3; ++k)
    if (overlayActions_[k])
      viewport_->setOverlayShown(SurfaceOverlay(k), overlayActions_[k]->isChecked());
  if (QMenu* viewMenu = menuBar()->findChild<QMenu*>("viewMenu")) {
    for (QAction* a : viewMenu->actions())
      if (a->property("dockToggle").toBool()) viewMenu->removeAction(a);
    for (QDockWidget* dock :
         {static_cast<QDockWidget*>(viewsDock_), static_cast<QDockWidget*>(blendDock_)}) {
      QAction* toggle = dock->toggleViewAction();
      toggle->setProperty("dockToggle", true);
      viewMenu->addAction(toggle);
    }
  }

  QUndoStack& stack = document_->undoStack();
  connect(&stack, &QUndoStack::canUndoChanged, undo_, &QAction::setEnabled);
  connect(&stack, &QUndoStack::canRedoChanged, redo_, &QAction::setEnabled);
  connect(&stack, &QUndoStack::undoTextChanged, this,
          [this](const QString& text) { undo_->setText(tr("&Undo %1").arg(text)); });
  connect(&stack, &QUndoStack::redoTextChanged, this,
          [this](const QString& text) { redo_->setText(tr("&Redo %1").arg(text)); });
  undo_->setEnabled(false);
  redo_->setEnabled(false);
  undo_->setText(tr("&Undo"));
  redo_->setText(tr("&Redo"));
  connect(document_.get(), &ProjectDocument::changed, this, [this] {
    updateTitle();
    updateStatus();
  });
  connect(engine_.get(), &PreviewEngine::statusChanged, this, [this](const QString& text) {
    previewStatus_ = text;
    if (!importing_) workLabel_->setText(text);
  });
  connect(engine_.get(), &PreviewEngine::bakeKept, this, [this](const QString& problem) {
    if (!problem.isEmpty())
      statusBar()->showMessage(tr("The bake was not kept in the project: %1").arg(problem), 8000);
  });
  connect(engine_.get(), &PreviewEngine::progressChanged, this, [this](double fraction) {
    if (importing_) return;
    progress_->setVisible(fraction < 1.0);
    progress_->setValue(int(fraction * 100.0));
  });
  connect(viewsDock_, &ViewsDock::goToViewRequested, this,
          [this](const std::string& name) { viewport_->goToView(name); });
  connect(viewsDock_, &ViewsDock::addViewRequested, this, &MainWindow::askAndAddView);
  connect(viewsDock_, &ViewsDock::editCameraRequested, this, &MainWindow::editCamera);
  connect(blendDock_, &BlendDock::betweenViewsRequested, viewport_, &Viewport::showBetween);
  connect(blendDock_, &BlendDock::scrubbing, viewport_, &Viewport::setExternallyMoving);
  auto showEye = [this] {
    const Vec3 toward = viewport_->camera().position() - viewport_->bounds().center();
    if (toward.norm() > 0.0) blendDock_->directionSphere()->setEye(toward);
  };
  connect(viewport_, &Viewport::cameraChanged, blendDock_, showEye);
  showEye();
  connect(viewsDock_, &ViewsDock::importImageRequested, this, &MainWindow::chooseAndImport);
  connect(viewsDock_, &ViewsDock::errorOccurred, this, &MainWindow::showError);
  connect(blendDock_, &BlendDock::errorOccurred, this, &MainWindow::showError);
  updateTitle();
  updateStatus();
  viewport_->setFocus();
}

bool MainWindow::openFile(const std::filesystem::path& path) {
  if (!maybeSave()) return false;
  QApplication::setOverrideCursor(Qt::WaitCursor);
  auto document = isMesh(path) ? ProjectDocument::create(path) : ProjectDocument::open(path);
  QApplication::restoreOverrideCursor();
  if (!document) {
    showError(QString::fromStdString(document.error().message));
    return false;
  }
  setDocument(std::move(*document));
  if (!isMesh(path)) addRecent(std::filesystem::absolute(path));
  return true;
}

bool MainWindow::offerRecovery() {
  std::vector<OrphanedAutosave> orphans =
      findOrphanedAutosaves(autosaveRoot_.empty() ? defaultAutosaveRoot() : autosaveRoot_);
  for (OrphanedAutosave& orphan : orphans) {
    const Autosave& a = orphan.autosave;
    const QString name = a.original.empty() ? tr("a new project") : display(a.original);
    QMessageBox box(QMessageBox::Question, tr("Recover Unsaved Changes"),
                    tr("Aspect did not close normally while %1 had unsaved changes. Recover the "
                       "changes autosaved at %2?")
                        .arg(name, a.savedAt.toString("HH:mm:ss, d MMM")),
                    QMessageBox::NoButton, this);
    QPushButton* recover = box.addButton(tr("Recover"), QMessageBox::AcceptRole);
    QPushButton* discard = box.addButton(tr("Discard"), QMessageBox::DestructiveRole);
    box.addButton(tr("Later"), QMessageBox::RejectRole);
    box.setDefaultButton(recover);
    box.exec();
    if (box.clickedButton() == discard) {
      discardAutosave(a);
      continue;
    }
    if (box.clickedButton() != recover) continue;
    auto document = ProjectDocument::recover(a.manifest, a.original);
    if (!document) {
      showError(tr("Cannot recover the autosave: %1")
                    .arg(QString::fromStdString(document.error().message)));
      continue;
    }
    setDocument(std::move(*document));
    // This session's own autosave first; the old one is removed when the project is saved.
    const Status s = autosaver_->saveNow();
    if (!s.ok()) showError(QString::fromStdString(s.error().message));
    autosaver_->adopt(std::move(orphan));
    return true;
  }
  return false;
}

bool MainWindow::save() {
  if (!document_) return false;
  if (document_->path().empty()) {
    chooseAndSaveAs();
    return !document_->isModified();
  }
  QApplication::setOverrideCursor(Qt::WaitCursor);
  const Status s = document_->save();
  QApplication::restoreOverrideCursor();
  if (!s.ok()) {
    showError(QString::fromStdString(s.error().message));
    return false;
  }
  statusBar()->showMessage(tr("Saved %1").arg(display(document_->path())), 4000);
  engine_->keepBakeInProject();
  return true;
}

bool MainWindow::saveAs(const std::filesystem::path& path) {
  if (!document_) return false;
  QApplication::setOverrideCursor(Qt::WaitCursor);
  const Status s = document_->saveAs(path);
  QApplication::restoreOverrideCursor();
  if (!s.ok()) {
    showError(QString::fromStdString(s.error().message));
    return false;
  }
  addRecent(std::filesystem::absolute(path));
  statusBar()->showMessage(tr("Saved %1").arg(display(path)), 4000);
  engine_->keepBakeInProject();
  return true;
}

void MainWindow::importImage(const std::string& view, const std::filesystem::path& image) {
  if (!document_ || importing_) return;
  const project::View* v = document_->project().findView(view);
  if (!v) return;
  importView_ = view;
  importing_ = true;
  importCancel_ = std::make_shared<std::atomic<bool>>(false);
  auto cancel = importCancel_;
  const workspace::Workspace* workspace = &document_->workspace();
  project::View target = *v;
  target.samples.clear();
  // The paint goes over the new image: a copy of the layer, for the worker.
  std::shared_ptr<const io::ImageRGBA> layer;
  if (v->paint)
    if (const io::ImageRGBA* l = document_->paintLayer(view))
      layer = std::make_shared<io::ImageRGBA>(*l);
  workLabel_->setText(
      tr("Importing %1 into %2\u2026").arg(display(image), QString::fromStdString(view)));
  progress_->setValue(0);
  progress_->show();
  QPointer<QProgressBar> bar = progress_;
  import_.setFuture(QtConcurrent::run([workspace, target, image, layer, cancel, bar] {
    auto keepGoing = [&](double fraction) {
      QMetaObject::invokeMethod(
          bar,
          [bar, fraction] {
            if (bar) bar->setValue(int(fraction * 100));
          },
          Qt::QueuedConnection);
      return !*cancel;
    };
    return std::make_shared<Expected<ImageImport>>(
        editor::importImage(*workspace, target, image, layer.get(), keepGoing));
  }));
}

void MainWindow::stopExport() {
  if (exportCancel_) *exportCancel_ = true;
  export_.waitForFinished();
  exporting_ = false;
  if (exportProgress_) {
    exportProgress_->reset();
    exportProgress_->hide();
  }
}

bool MainWindow::exportAsset(const std::filesystem::path& path,
                             const asset::ExportOptions& options) {
  if (!document_ || exporting_) return false;
  const std::shared_ptr<Preview>& preview = engine_->preview();
  if (!preview || !preview->representation) {
    showError(tr("There is nothing to export yet: import an image into a view or paint first."));
    return false;
  }
  if (!engine_->upToDate()) {
    showError(tr("The preview is still baking the latest changes; export once it is done."));
    return false;
  }
  exporting_ = true;
  exportPath_ = path;
  exportCancel_ = std::make_shared<std::atomic<bool>>(false);
  if (!exportProgress_) {
    exportProgress_ = new QProgressDialog(this);
    exportProgress_->setWindowTitle(tr("Export Asset"));
    exportProgress_->setRange(0, 100);
    exportProgress_->setMinimumDuration(300);
    exportProgress_->setAutoReset(false);
    exportProgress_->setAutoClose(false);
    connect(exportProgress_, &QProgressDialog::canceled, this, [this] {
      if (exportCancel_) *exportCancel_ = true;
    });
  }
  exportProgress_->setLabelText(tr("Exporting %1\u2026").arg(display(path)));
  exportProgress_->setValue(0);
  std::shared_ptr<const compress::ImageRepresentation> rep = preview->representation;
  asset::ExportOptions chosen = options;
  chosen.generator = "Aspect editor";
  QPointer<QProgressDialog> dialog = exportProgress_;
  auto cancel = exportCancel_;
  export_.setFuture(QtConcurrent::run([rep, path, chosen, cancel, dialog]() -> Status {
    // Every chart drawn: the fallback texture takes each triangle's face chart.
    const drawable::ChartMesh mesh = drawable::ChartMesh::buildForDisplay(rep->atlas());
    if (*cancel) return Error{path.string() + ": export cancelled"};
    return asset::exportGltf(*rep, mesh, path, chosen, [&](double fraction) {
      QMetaObject::invokeMethod(
          dialog,
          [dialog, fraction] {
            if (dialog) dialog->setValue(int(fraction * 100));
          },
          Qt::QueuedConnection);
      return !*cancel;
    });
  }));
  return true;
}

ExportDialog* MainWindow::chooseAndExport() {
  if (!document_) return nullptr;
  std::filesystem::path suggested = document_->path();
  suggested = std::filesystem::absolute(
      suggested.empty() ? std::filesystem::path("asset.glb")
                        : suggested.parent_path() / (suggested.stem().string() + ".glb"));
  auto* dialog = new ExportDialog(suggested, this);
  dialog->setAttribute(Qt::WA_DeleteOnClose);
  connect(dialog, &QDialog::accepted, this,
          [this, dialog] { exportAsset(dialog->path(), dialog->options()); });
  dialog->open();  // window-modal
  return dialog;
}

void MainWindow::addViewFromViewport(const std::string& name) {
  if (!document_ || !viewport_) return;
  // The view's image size: the viewport's aspect at 640 pixels wide, as the fish's views are.
  const camera::Camera now = viewport_->camera();
  const int width = 640;
  const int height = std::clamp(int(std::lround(640.0 * now.height() / now.width())), 1, 16384);
  const Status s = document_->addView(name, now.resized(width, height));
  if (!s.ok()) return showError(QString::fromStdString(s.error().message));
  viewsDock_->select(name);
}

void MainWindow::showCoverage(bool on) {
  if (!viewport_) return;
  viewport_->setShowCoverage(on);
  coverage_->setChecked(on);
  if (on)
    statusBar()->showMessage(
        tr("Coverage: how many views saw each point. Blue 1, teal 2, "
           "green 3, yellow 4, red 5 or more; grey none"));
  else
    statusBar()->clearMessage();
}

CameraDialog* MainWindow::editCamera(const std::string& name) {
  if (!document_ || !viewport_ || !document_->project().findView(name)) return nullptr;
  // Through the view's own camera, so that the image lies over the model as it will be captured.
  viewport_->goToView(name, false);
  auto* dialog = new CameraDialog(*document_, *viewport_, name, this);
  dialog->setAttribute(Qt::WA_DeleteOnClose);
  // Beside the viewport (over the docks), so that the model and the image stay in sight.
  dialog->adjustSize();
  const QRect frame = geometry();
  dialog->move(frame.right() - dialog->width() - 8, frame.top() + 48);
  dialog->open();  // window-modal: the viewport shows every change, nothing else edits meanwhile
  return dialog;
}

void MainWindow::askAndAddView() {
  if (!document_) return;
  bool ok = false;
  const QString name = QInputDialog::getText(
      this, tr("Add View"), tr("Name (letters, digits, '_', '.', '-'):"), QLineEdit::Normal,
      QString::fromStdString(document_->freeViewName("view")), &ok);
  if (ok) addViewFromViewport(name.trimmed().toStdString());
}

void MainWindow::chooseAndOpen() {
  const QString path = QFileDialog::getOpenFileName(
      this, tr("Open"), QString(), tr("Projects and meshes (*.aspect *.obj);;All files (*)"));
  if (!path.isEmpty()) openFile(path.toStdString());
}

void MainWindow::chooseAndSaveAs() {
  if (!document_) return;
  QString path =
      QFileDialog::getSaveFileName(this, tr("Save As"), QString(), tr("Projects (*.aspect)"));
  if (path.isEmpty()) return;
  if (!path.endsWith(".aspect")) path += ".aspect";
  saveAs(path.toStdString());
}

void MainWindow::chooseAndImport(const std::string& view) {
  const QString path = QFileDialog::getOpenFileName(
      this, tr("Import Image Into %1").arg(QString::fromStdString(view)), QString(),
      tr("Images (*.png *.jpg *.jpeg *.tif *.tiff *.exr *.hdr *.bmp *.ppm *.pgm *.pnm);;All "
         "files (*)"));
  if (!path.isEmpty()) importImage(view, path.toStdString());
}

bool MainWindow::maybeSave() {
  if (!document_ || !document_->isModified()) return true;
  const auto answer = QMessageBox::question(
      this, tr("Unsaved Changes"),
      tr("Save the changes to %1?")
          .arg(document_->path().empty() ? tr("the new project") : display(document_->path())),
      QMessageBox::Save | QMessageBox::Discard | QMessageBox::Cancel);
  if (answer == QMessageBox::Save) return save();
  return answer == QMessageBox::Discard;
}

void MainWindow::showError(const QString& message) {
  statusBar()->showMessage(message, 10000);
  if (isVisible() && !property("quietErrors").toBool())
    QMessageBox::warning(this, tr("Aspect"), message);
}

void MainWindow::updateTitle() {
  if (!document_) return setWindowTitle(tr("Aspect"));
  const QString name = document_->path().empty() ? tr("New project") : display(document_->path());
  setWindowTitle(tr("%1%2 \u2014 Aspect").arg(name, document_->isModified() ? "*" : ""));
}

void MainWindow::updateStatus() {
  if (!document_) return samplesLabel_->setText(tr("No project"));
  const project::Project& p = document_->project();
  samplesLabel_->setText(tr("%1 views, %2 samples, %3 per direction%4")
                             .arg(p.views().size())
                             .arg(document_->store().sampleCount())
                             .arg(p.settings().samplesPerDirection)
                             .arg(p.settings().yiq ? tr(", YIQ") : QString()));
}

void MainWindow::addRecent(const std::filesystem::path& path) {
  QSettings settings;
  QStringList recent = settings.value(kRecentKey).toStringList();
  const QString entry = QString::fromStdString(path.string());
  recent.removeAll(entry);
  recent.prepend(entry);
  while (recent.size() > kMaxRecent) recent.removeLast();
  settings.setValue(kRecentKey, recent);
  rebuildRecentMenu();
}

void MainWindow::rebuildRecentMenu() {
  recentMenu_->clear();
  const QStringList recent = QSettings().value(kRecentKey).toStringList();
  for (const QString& path : recent)
    recentMenu_
        ->addAction(QFileInfo(path).fileName(), this,
                    [this, path] { openFile(path.toStdString()); })
        ->setToolTip(path);
  recentMenu_->setEnabled(!recent.isEmpty());
}

void MainWindow::closeEvent(QCloseEvent* event) {
  if (maybeSave())
    event->accept();
  else
    event->ignore();
}

void MainWindow::dragEnterEvent(QDragEnterEvent* event) {
  if (event->mimeData()->hasUrls()) event->acceptProposedAction();
}

void MainWindow::dropEvent(QDropEvent* event) {
  const QList<QUrl> urls = event->mimeData()->urls();
  if (urls.isEmpty() || !urls.front().isLocalFile()) return;
  const std::filesystem::path path = urls.front().toLocalFile().toStdString();
  const std::string ext = path.extension().string();
  if (ext == ".aspect" || isMesh(path)) {
    openFile(path);
  } else if (viewsDock_ && !viewsDock_->selectedView().empty()) {
    importImage(viewsDock_->selectedView(), path);  // an image: into the selected view
  } else {
    showError(tr("%1: drop a project or a mesh, or select a view to import an image into")
                  .arg(display(path)));
  }
  event->acceptProposedAction();
}

}  // namespace aspect::editor
