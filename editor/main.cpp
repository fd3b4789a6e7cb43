// aspect-editor [PROJECT.aspect | MESH.obj] [--view NAME [--dialog camera|points]] [--dialog
// export]
// [--overlay LIST]
// [--screenshot OUT.png]:
// the editor's window on a project, a new project on a mesh, or nothing.
#include <QApplication>
#include <QCommandLineParser>
#include <QDockWidget>
#include <QElapsedTimer>
#include <QIcon>
#include <QPainter>
#include <QSurfaceFormat>
#include <QTimer>

#include <cstdio>
#include <filesystem>

#include "bench/editor_bench.h"
#include "dialogs/camera_dialog.h"
#include "docks/views_dock.h"
#include "preview/preview_engine.h"
#include "viewport/viewport.h"
#include "window/main_window.h"

namespace {

// A widget as it shows on screen. QWidget::grab leaves out the viewport, which draws into a
// native window of its own (viewport_surface.h): its picture goes in where it shows.
QImage pictureOf(QWidget& widget, aspect::editor::Viewport* viewport) {
  QImage picture = widget.grab().toImage();
  if (!viewport || !viewport->isVisible() || !widget.isAncestorOf(viewport)) return picture;
  QPainter painter(&picture);
  painter.drawImage(QRect(viewport->mapTo(&widget, QPoint(0, 0)), viewport->size()),
                    viewport->grabFramebuffer());
  return picture;
}

// Saves the window once the preview has converged (or after `timeoutMs`), then quits: the
// README's screenshots and a quick look at a project without a session.
// `of`: the widget pictured (a dock); null for the window, or the dialog open over it.
void screenshotWhenReady(aspect::editor::MainWindow& window, const QString& path, int timeoutMs,
                         QWidget* of) {
  auto* poll = new QTimer(&window);
  auto* clock = new QElapsedTimer;
  clock->start();
  QObject::connect(poll, &QTimer::timeout, &window, [&window, path, poll, clock, timeoutMs, of] {
    const bool ready =
        !window.viewport() || (window.viewport()->converged() && !window.previewEngine()->baking());
    if (!ready && clock->elapsed() < timeoutMs) return;
    poll->stop();
    // A dock asked for, else an open dialog (--dialog) alone, else the window.
    QWidget* dialog = QApplication::activeModalWidget();
    QWidget* pictured = of ? of : dialog ? dialog : &window;
    const bool saved = pictureOf(*pictured, window.viewport()).save(path);
    std::fprintf(stderr, "%s: %s%s\n", path.toLocal8Bit().constData(),
                 saved ? "saved" : "cannot be written",
                 ready ? "" : " (before the preview was ready)");
    delete clock;
    QApplication::exit(saved ? 0 : 1);
  });
  poll->start(100);
}

}  // namespace

int main(int argc, char** argv) {
  // The renderer needs OpenGL 3.3 core (llvmpipe gives 4.5 on machines without a GPU).
  QSurfaceFormat format;
  format.setVersion(3, 3);
  format.setProfile(QSurfaceFormat::CoreProfile);
  format.setDepthBufferSize(24);
  QSurfaceFormat::setDefaultFormat(format);
  QApplication app(argc, argv);
  QApplication::setOrganizationName("Aspect");
  QApplication::setApplicationName("Aspect");
  QApplication::setApplicationVersion(ASPECT_VERSION);

  QApplication::setWindowIcon(QIcon(":/icons/aspect.svg"));
  QCommandLineParser parser;
  parser.setApplicationDescription(
      "Aspect: paint and import view-dependent textures onto a model from chosen views.");
  parser.addHelpOption();
  parser.addVersionOption();
  parser.addPositionalArgument("file",
                               "A project (.aspect) to open, or a mesh (.obj) to start "
                               "a new project on");
  QCommandLineOption screenshot(
      "screenshot", "Save a picture of the window to FILE once the preview is ready, and quit",
      "FILE");
  parser.addOption(screenshot);
  QCommandLineOption view("view", "Look through the camera of view NAME", "NAME");
  parser.addOption(view);
  QCommandLineOption dialog("dialog",
                            "Open a dialog: camera, or points (the camera dialog's Solve From "
                            "Points), on the view; or export (File → Export Asset)",
                            "NAME");
  parser.addOption(dialog);
  QCommandLineOption bench("bench",
                           "Measure the editor on the project (default examples/fish/fish.aspect, "
                           "made by examples/fish/make_fish_project.sh), print JSON, and quit");
  parser.addOption(bench);
  QCommandLineOption quick("quick", "With --bench: fewer frames and dabs");
  parser.addOption(quick);
  QCommandLineOption dock("dock", "Bring a dock to the front: paint or blend", "NAME");
  QCommandLineOption screenshotDock(
      "screenshot-dock", "With --screenshot: picture only that dock (views, paint or blend)",
      "NAME");
  parser.addOption(screenshotDock);
  parser.addOption(dock);
  QCommandLineOption coverage("coverage",
                              "Show how many views saw each point instead of the blend "
                              "(View > Show Coverage)");
  parser.addOption(coverage);
  QCommandLineOption overlay("overlay",
                             "Show overlays over the surface: a comma-separated list of charts, "
                             "mesh and samples (the selected view's; View > Show ...)",
                             "LIST");
  parser.addOption(overlay);
  parser.process(app);

  aspect::editor::MainWindow window;
  window.show();
  const QStringList files = parser.positionalArguments();
  if (parser.isSet(bench)) {
    window.setProperty("quietErrors", true);
    aspect::editor::EditorBenchOptions options;
    options.project = files.isEmpty() ? "examples/fish/fish.aspect" : files.front().toStdString();
    options.quick = parser.isSet(quick);
    if (!std::filesystem::exists(options.project)) {
      std::fprintf(stderr,
                   "aspect-editor: %s: no such project (make the fish with "
                   "examples/fish/make_fish_project.sh)\n",
                   options.project.c_str());
      return 2;
    }
    int status = 0;
    QTimer::singleShot(0, &window, [&] {
      auto report = aspect::editor::runEditorBench(window, options);
      if (report) {
        std::printf("%s\n", report->dump(2).c_str());
      } else {
        std::fprintf(stderr, "aspect-editor: %s\n", report.error().message.c_str());
        status = 2;
      }
      QApplication::exit(status);
    });
    return QApplication::exec();
  }
  if (!files.isEmpty() && !window.openFile(files.front().toStdString()) && parser.isSet(screenshot))
    return 2;
  if (parser.isSet(view) && window.viewport()) {
    if (!window.document()->project().findView(parser.value(view).toStdString())) {
      std::fprintf(stderr, "aspect-editor: no view named \"%s\"\n",
                   parser.value(view).toLocal8Bit().constData());
      return 2;
    }
    window.viewport()->goToView(parser.value(view).toStdString(), false);
    window.viewsDock()->select(parser.value(view).toStdString());
    if (parser.value(dialog) == "camera" || parser.value(dialog) == "points") {
      aspect::editor::CameraDialog* camera = window.editCamera(parser.value(view).toStdString());
      // Once the preview is there: the pairs dialog shows the model as the view sees it.
      if (camera && parser.value(dialog) == "points") {
        auto* poll = new QTimer(camera);
        QObject::connect(poll, &QTimer::timeout, camera, [camera, poll, &window] {
          if (!window.previewEngine()->preview() || !window.viewport()->converged()) return;
          poll->stop();
          camera->solveFromPoints();
        });
        poll->start(100);
      }
    }
  }
  if (parser.value(dialog) == "export") window.chooseAndExport();
  if (parser.isSet(coverage) && window.viewport()) window.showCoverage(true);
  for (const QString& name : parser.value(overlay).split(',', Qt::SkipEmptyParts)) {
    using aspect::editor::SurfaceOverlay;
    const std::optional<SurfaceOverlay> which =
        name == "charts"    ? std::optional(SurfaceOverlay::ChartBoundaries)
        : name == "mesh"    ? std::optional(SurfaceOverlay::ControlMesh)
        : name == "samples" ? std::optional(SurfaceOverlay::ViewSamples)
                            : std::nullopt;
    if (!which) {
      std::fprintf(stderr, "aspect-editor: --overlay: \"%s\" is none of charts, mesh, samples\n",
                   name.toLocal8Bit().constData());
      return 2;
    }
    if (QAction* action = window.overlayAction(*which)) action->setChecked(true);
    if (window.viewport()) window.viewport()->setOverlayShown(*which, true);
  }
  if (parser.isSet(dock)) {
    auto* shown = window.findChild<QDockWidget*>(parser.value(dock) + "Dock");
    // Once the window has laid out its tabbed docks.
    if (shown) QTimer::singleShot(0, shown, [shown] { shown->raise(); });
  }
  if (parser.isSet(screenshot)) {
    window.setProperty("quietErrors", true);
    QWidget* of = nullptr;
    if (parser.isSet(screenshotDock)) {
      of = window.findChild<QDockWidget*>(parser.value(screenshotDock) + "Dock");
      if (!of) {
        std::fprintf(stderr,
                     "aspect-editor: --screenshot-dock: no dock \"%s\" (views, paint, blend)\n",
                     parser.value(screenshotDock).toLocal8Bit().constData());
        return 2;
      }
    }
    screenshotWhenReady(window, parser.value(screenshot), 120000, of);
  }
  return QApplication::exec();
}
