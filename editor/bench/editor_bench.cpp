#include "bench/editor_bench.h"

#include <QApplication>
#include <QElapsedTimer>
#include <QMouseEvent>

#include <algorithm>
#include <chrono>
#include <functional>
#include <numeric>
#include <thread>

#include "aspect/bench/bench_report.h"
#include "aspect/paint/brush.h"
#include "aspect/workspace/workspace.h"
#include "docks/paint_dock.h"
#include "preview/preview_engine.h"
#include "viewport/viewport.h"
#include "window/main_window.h"

namespace aspect::editor {
namespace {

using Clock = std::chrono::steady_clock;

double msSince(Clock::time_point start) {
  return 1000.0 * bench::secondsSince(start);
}

// Runs the event loop until `done`; false after `seconds`.
bool waitFor(const std::function<bool()>& done, double seconds) {
  const auto start = Clock::now();
  while (!done()) {
    if (bench::secondsSince(start) > seconds) return false;
    QApplication::processEvents(QEventLoop::AllEvents, 5);
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  return true;
}

// Asks for a frame and runs the event loop until the viewport has drawn one: Qt may put off a
// repaint (while the last frame is still being put on screen), so a repaint() returning says
// nothing. False after 10 s.
bool drawFrame(Viewport& viewport) {
  const uint64_t before = viewport.framesDrawn();
  viewport.requestFrame();
  return waitFor([&] { return viewport.framesDrawn() > before; }, 10.0);
}

double median(std::vector<double> values) {
  std::sort(values.begin(), values.end());
  return values.empty() ? 0.0 : values[values.size() / 2];
}

// A press, move or release of `button` at `at`, as the window system delivers it.
void sendMouse(Viewport& viewport, QEvent::Type type, const QPointF& at,
               Qt::MouseButton button = Qt::LeftButton) {
  QMouseEvent event(
      type, at, viewport.mapToGlobal(at), type == QEvent::MouseMove ? Qt::NoButton : button,
      type == QEvent::MouseButtonRelease ? Qt::NoButton : Qt::MouseButtons(button), Qt::NoModifier);
  QApplication::sendEvent(&viewport, &event);
}

}  // namespace

Expected<nlohmann::json> runEditorBench(MainWindow& window, const EditorBenchOptions& options) {
  const std::string name = options.project.string();
  nlohmann::json figures;

  // ---- Open: the window against the core's own open of the same project ----
  const auto coreStart = Clock::now();
  {
    auto core = workspace::Workspace::open(options.project);
    if (!core) return core.error();
  }
  figures["open_core_workspace_seconds"] = bench::secondsSince(coreStart);
  const auto openStart = Clock::now();
  if (!window.openFile(options.project)) return Error{name + ": the editor cannot open it"};
  Viewport* viewport = window.viewport();
  PreviewEngine* engine = window.previewEngine();
  auto ready = [&] { return engine->upToDate() && engine->preview() && viewport->converged(); };
  if (!waitFor(ready, 600)) return Error{name + ": the preview did not converge in 10 minutes"};
  figures["open_fish_seconds"] = bench::secondsSince(openStart);
  figures["preview_from_project_bake"] = engine->preview()->fromProjectBake;
  ProjectDocument& document = *window.document();
  const project::View* view = document.project().findView(options.view);
  if (!view || !view->image)
    return Error{name + ": the benchmark paints on a view named \"" + options.view +
                 "\" with an image, and there is none"};

  // ---- Orbit at 1280 x 800 ----
  const QSize before = viewport->size();
  viewport->setFixedSize(1280, 800);
  QApplication::processEvents();
  const camera::Camera shown = viewport->camera();
  viewport->goToView(options.view, false);
  if (!waitFor([&] { return viewport->converged(); }, 120))
    return Error{name + ": the viewport did not converge"};
  const int frames = options.quick ? 15 : 90;
  // Baseline: drawing the same picture again, with nothing to refill.
  viewport->setMeasuringFrames(true);
  std::vector<double> still, stillGl;
  for (int i = 0; i < frames / 3; ++i) {
    const auto start = Clock::now();
    if (!drawFrame(*viewport)) return Error{"the viewport stopped drawing"};
    still.push_back(msSince(start));
    stillGl.push_back(viewport->lastFrame().drawMs);
  }
  figures["draw_still_ms_1280x800"] = median(still);
  figures["draw_still_gl_only_ms_1280x800"] = median(stillGl);  // without Qt's compositing
  // A middle-button drag, as an artist orbits: three pixels right and one down a frame. First
  // with each frame's GL waited for and timed, then (for the rate) as the artist has it, with
  // nothing waited for: a glFinish a frame would keep the rasteriser's threads from running
  // ahead of the event loop.
  QPointF mouse(viewport->width() / 2.0, viewport->height() / 2.0);
  auto orbit = [&](int count, std::vector<double>* uploadMs, std::vector<double>* drawMs) {
    sendMouse(*viewport, QEvent::MouseButtonPress, mouse, Qt::MiddleButton);
    for (int i = 0; i < count; ++i) {
      mouse += QPointF(3.0, 1.0);
      sendMouse(*viewport, QEvent::MouseMove, mouse, Qt::MiddleButton);
      if (!drawFrame(*viewport)) return false;
      if (uploadMs) uploadMs->push_back(viewport->lastFrame().uploadMs);
      if (drawMs) drawMs->push_back(viewport->lastFrame().drawMs);
      QApplication::processEvents();
    }
    return true;
  };
  std::vector<double> orbitUpload, orbitDraw;
  if (!orbit(std::max(5, frames / 3), &orbitUpload, &orbitDraw))
    return Error{"the viewport stopped drawing"};
  sendMouse(*viewport, QEvent::MouseButtonRelease, mouse, Qt::MiddleButton);
  figures["orbit_upload_ms"] = median(orbitUpload);
  figures["orbit_draw_gl_ms"] = median(orbitDraw);
  viewport->setMeasuringFrames(false);
  if (!waitFor([&] { return viewport->converged(); }, 120))
    return Error{name + ": the viewport did not converge after orbiting"};
  const auto orbitStart = Clock::now();
  if (!orbit(frames, nullptr, nullptr)) return Error{"the viewport stopped drawing"};
  figures["orbit_fps_1280x800"] = frames / bench::secondsSince(orbitStart);
  sendMouse(*viewport, QEvent::MouseButtonRelease, mouse, Qt::MiddleButton);
  const auto stopped = Clock::now();
  if (!waitFor([&] { return viewport->converged(); }, 120))
    return Error{name + ": the viewport did not converge after orbiting"};
  figures["converged_after_stop_ms"] = msSince(stopped);
  // Baseline: refilling every chart of the slice for this eye on one thread.
  {
    drawable::EyeSlice slice(*engine->preview()->representation);
    const auto start = Clock::now();
    slice.update(drawable::Eye::of(viewport->camera()), 0.0);
    figures["slice_refill_all_charts_ms"] = msSince(start);
  }

  // ---- A brush stroke through the view: event to pixels ----
  // (Each frame waited for: the pixels are in the framebuffer when drawFrame returns.)
  viewport->setMeasuringFrames(true);
  viewport->goToView(options.view, false);
  if (!waitFor([&] { return viewport->converged(); }, 120))
    return Error{name + ": the viewport did not converge at the view"};
  // The artist's brush colour (kept in the settings) comes back at the end.
  const Vec3 brushColour = viewport->brush().colour;
  window.paintDock()->setColour(QColor(255, 0, 0));
  window.paintDock()->setTool(Tool::Brush);
  const camera::Camera& cam = document.project().findView(options.view)->camera;
  const Vec2 centre = cam.project(viewport->bounds().center())
                          .value_or(Vec2(0.5 * cam.width(), 0.5 * cam.height()));
  const int dabs = options.quick ? 8 : 40;
  std::vector<double> dabMs, dabDraw, dabOverlay;
  for (int i = 0; i <= dabs; ++i) {
    const QPointF at = viewport->widgetPointOf(cam, centre + Vec2(2.0 * (i - dabs / 2), 0.0));
    const auto start = Clock::now();
    sendMouse(*viewport, i == 0 ? QEvent::MouseButtonPress : QEvent::MouseMove, at);
    if (!drawFrame(*viewport)) return Error{"the viewport stopped drawing"};
    dabMs.push_back(msSince(start));
    dabDraw.push_back(viewport->lastFrame().drawMs);
    dabOverlay.push_back(viewport->lastFrame().overlayMs);
  }
  figures["dab_frame_draw_gl_ms"] = median(dabDraw);
  figures["dab_frame_overlay_ms"] = median(dabOverlay);
  const QPointF middle = viewport->widgetPointOf(cam, centre);
  const double dpr = viewport->devicePixelRatioF();
  const QColor painted =
      viewport->grabFramebuffer().pixelColor(int(middle.x() * dpr), int(middle.y() * dpr));
  if (painted.red() < 200 || painted.green() > 60)
    return Error{"the brush's dabs did not reach the screen (the benchmark measured nothing): " +
                 painted.name().toStdString() + " at " + std::to_string(middle.x()) + "," +
                 std::to_string(middle.y())};
  figures["dab_to_pixel_ms"] = median(dabMs);
  figures["dab_to_pixel_worst_ms"] = *std::max_element(dabMs.begin(), dabMs.end());
  // Samples as the stroke goes: the latest dabs captured and spliced into the view's samples
  // and the store (what the document's timer does every kStrokeFlushMs while stroking).
  document.flushStroke();
  sendMouse(*viewport, QEvent::MouseMove,
            viewport->widgetPointOf(cam, centre + Vec2(2.0 * (dabs / 2 + 3), 0.0)));
  const uint64_t revision = document.samplesRevision();
  const auto flushStart = Clock::now();
  document.flushStroke();
  figures["stroke_flush_ms"] = msSince(flushStart);
  if (document.samplesRevision() == revision)
    return Error{
        "the stroke's latest dabs did not become samples (the benchmark measured nothing)"};
  const auto release = Clock::now();
  sendMouse(*viewport, QEvent::MouseButtonRelease, viewport->widgetPointOf(cam, centre));
  figures["stroke_end_capture_ms"] = msSince(release);
  if (!waitFor(ready, 600)) return Error{name + ": the preview did not catch up with the stroke"};
  figures["stroke_to_preview_seconds"] = bench::secondsSince(release);
  // Baseline: the core's brush alone, the same dabs on a layer of the view's size.
  {
    io::ImageRGBA layer(cam.width(), cam.height());
    paint::StrokePainter painter(layer, viewport->brush());
    const auto start = Clock::now();
    for (int i = 0; i <= dabs; ++i)
      painter.addPoint({centre + Vec2(2.0 * (i - dabs / 2), 0.0), 1.0});
    figures["core_dab_ms"] = msSince(start) / (dabs + 1);
  }

  // ---- Undo the stroke: to the pixels restored on screen ----
  const auto undoStart = Clock::now();
  document.undoStack().undo();
  if (!drawFrame(*viewport)) return Error{"the viewport stopped drawing"};
  figures["undo_stroke_ms"] = msSince(undoStart);
  if (!waitFor(ready, 600)) return Error{name + ": the preview did not catch up with the undo"};
  figures["undo_to_preview_seconds"] = bench::secondsSince(undoStart);

  viewport->setMeasuringFrames(false);
  window.paintDock()->setTool(Tool::Navigate);
  auto code = [](double linear) {
    return int(std::lround(255.0 * io::linearToSrgb(float(linear))));
  };
  window.paintDock()->setColour(
      QColor(code(brushColour.x()), code(brushColour.y()), code(brushColour.z())));
  viewport->setMinimumSize(0, 0);
  viewport->setMaximumSize(QWIDGETSIZE_MAX, QWIDGETSIZE_MAX);
  viewport->resize(before);
  document.undoStack().setClean();  // nothing to save: the project is as it was

  nlohmann::json inputs = {{"project", name},
                           {"view", options.view},
                           {"views", document.project().views().size()},
                           {"samples", document.store().sampleCount()},
                           {"viewport", {shown.width(), shown.height()}},
                           {"triangles", engine->preview()->mesh.triangleCount()},
                           {"orbit_frames", frames},
                           {"orbit_drag_pixels_per_frame", {3, 1}},
                           {"dabs", dabs + 1},
                           {"brush_radius", viewport->brush().radius},
                           {"quick", options.quick}};
  return nlohmann::json{{"benchmark", "editor"},
                        {"machine", bench::machineDescription()},
                        {"inputs", inputs},
                        {"figures", figures}};
}

}  // namespace aspect::editor
