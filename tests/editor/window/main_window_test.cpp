// The editor's window under an X server (.ci/run gives it Xvfb; without a display every test
// skips itself): opening the fish, the preview against the core's CPU renderer, edits through
// the docks, import, save and reopen.
#include "window/main_window.h"

#include <gtest/gtest.h>

#include <QApplication>
#include <QComboBox>
#include <QDoubleSpinBox>
#include <QElapsedTimer>
#include <QIcon>
#include <QLabel>
#include <QListWidget>
#include <QMimeData>
#include <QMouseEvent>
#include <QProgressDialog>
#include <QPushButton>
#include <QSlider>
#include <QSurfaceFormat>
#include <QTest>
#include <QToolButton>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <functional>
#include <memory>
#include <nlohmann/json.hpp>

#include <unistd.h>

#include "aspect/asset/gltf_import.h"
#include "aspect/camera/image_alignment.h"
#include "aspect/compress/representation_cache.h"
#include "aspect/io/image_metrics.h"
#include "aspect/render/reconstruction_render.h"
#include "bench/editor_bench.h"
#include "dialogs/camera_dialog.h"
#include "dialogs/export_dialog.h"
#include "dialogs/point_pairs_dialog.h"
#include "docks/blend_dock.h"
#include "docks/direction_sphere.h"
#include "docks/paint_dock.h"
#include "docks/views_dock.h"
#include "document/image_import.h"
#include "preview/preview_engine.h"
#include "test_meshes.h"
#include "viewport/viewport.h"

namespace aspect::editor {
namespace {

namespace fs = std::filesystem;

// Runs the event loop until `done` or `seconds` pass; false on timeout.
bool waitFor(const std::function<bool()>& done, double seconds) {
  QElapsedTimer clock;
  clock.start();
  while (!done()) {
    if (clock.elapsed() > seconds * 1000.0) return false;
    QApplication::processEvents(QEventLoop::AllEvents, 50);
    ::usleep(10000);
  }
  return true;
}

class MainWindowTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    if (!qApp) return;
    dir = new fs::path(fs::temp_directory_path() /
                       ("aspect-window-test-" + std::to_string(::getpid())));
    fs::remove_all(*dir);
    fs::create_directories(*dir);
    // The fish with two of its drawings, made by the same calls the window makes.
    auto doc = ProjectDocument::create(test::examplePath("fish.obj")).value();
    for (const char* name : {"left", "top"}) {
      const fs::path views = test::examplePath("fish-views");
      auto cam = camera::Camera::load(views / (std::string(name) + ".camera.json")).value();
      ASSERT_TRUE(doc->addView(name, cam).ok());
      auto imported = importImage(doc->workspace(), *doc->project().findView(name),
                                  views / (std::string(name) + ".png"));
      ASSERT_TRUE(imported.ok()) << imported.error().message;
      ASSERT_TRUE(doc->setViewImage(name, std::move(imported->image), "import").ok());
    }
    ASSERT_TRUE(doc->saveAs(*dir / "fish.aspect").ok());
  }
  static void TearDownTestSuite() {
    if (dir) fs::remove_all(*dir);
    delete dir;
    dir = nullptr;
  }
  void SetUp() override {
    if (!qApp) GTEST_SKIP() << "no X display (run under xvfb-run)";
    window = std::make_unique<MainWindow>();
    window->setProperty("quietErrors", true);
    window->resize(1100, 700);
    window->show();
    if (!waitFor([&] { return window->isVisible(); }, 10)) GTEST_SKIP() << "no window";
  }
  void TearDown() override {
    if (window && window->document()) window->document()->undoStack().setClean();  // no prompt
    window.reset();
  }

  bool openAndConverge(const fs::path& project) {
    if (!window->openFile(project)) return false;
    return waitFor(
        [&] {
          return window->previewEngine()->upToDate() && window->previewEngine()->preview() &&
                 window->viewport()->converged();
        },
        300);
  }

  static fs::path* dir;
  std::unique_ptr<MainWindow> window;
};
fs::path* MainWindowTest::dir = nullptr;

io::ImageRGBA linearOf(const QImage& grabbed) {
  const QImage rgb = grabbed.convertToFormat(QImage::Format_RGB888);
  io::ImageRGBA image(rgb.width(), rgb.height());
  for (int y = 0; y < rgb.height(); ++y) {
    const uchar* row = rgb.constScanLine(y);
    for (int x = 0; x < rgb.width(); ++x) {
      float* p = image.at(x, y);
      for (int c = 0; c < 3; ++c) p[c] = io::srgbToLinear(row[3 * x + c] / 255.0f);
      p[3] = 1.0f;
    }
  }
  return image;
}

TEST_F(MainWindowTest, ThePreviewShowsWhatTheCoreRendersFromTheSameCamera) {
  ASSERT_TRUE(openAndConverge(*dir / "fish.aspect"));
  Viewport* viewport = window->viewport();
  // Looking through the left view, then orbiting a little off it: a novel view.
  viewport->goToView(window->document()->project().findView("left")->camera, false);
  OrbitCamera orbit = viewport->orbitCamera();
  orbit.orbit(0.15, 0.1);
  viewport->setOrbitCamera(orbit);
  ASSERT_TRUE(waitFor([&] { return viewport->converged(); }, 120));
  const QImage grabbed = viewport->grabFramebuffer();
  const camera::Camera cam = viewport->camera();
  ASSERT_EQ(grabbed.width(), cam.width());
  ASSERT_EQ(grabbed.height(), cam.height());

  // The core's ray-cast render of the same representation (aspect render --method image).
  const auto& rep = *window->previewEngine()->preview()->representation;
  render::ReconstructionRenderOptions options;
  options.holeColour = Viewport::kUnpainted;
  render::ReconstructionRenderStats stats;
  const auto cpu = render::renderRadiance(
      [&](const subd::PtexCoord& p, const Vec3& d) { return rep.radiance(p, d); },
      *window->document()->workspace().scene, cam, options, {}, &stats);
  ASSERT_TRUE(cpu);
  ASSERT_GT(stats.hits, 20000);
  io::CompareOptions compare;
  compare.silhouetteMargin = 2;
  const auto result = io::compareImages(linearOf(grabbed), *cpu, compare);
  ASSERT_TRUE(result.ok()) << result.error().message;
  EXPECT_GT(result->pixels, 20000);
  EXPECT_GT(result->psnr, 35.0) << result->pixels << " pixels compared";
  std::printf("preview against the CPU render: %.2f dB over %ld pixels\n", result->psnr,
              result->pixels);
}

// File → Export Asset writes the preview's representation as glTF in the background; its
// progress dialog's Cancel stops it and writes nothing.
TEST_F(MainWindowTest, ExportWritesThePreviewAsAnAssetAndCancelWritesNothing) {
  ASSERT_TRUE(openAndConverge(*dir / "fish.aspect"));
  const auto& rep = *window->previewEngine()->preview()->representation;
  const fs::path out = *dir / "exported.glb";
  asset::ExportOptions options;
  ASSERT_TRUE(window->exportAsset(out, options));
  EXPECT_TRUE(window->exporting());
  EXPECT_FALSE(window->exportAsset(*dir / "second.glb", options));  // one at a time
  ASSERT_TRUE(waitFor([&] { return !window->exporting(); }, 300));
  EXPECT_TRUE(window->exportProblem().isEmpty()) << window->exportProblem().toStdString();
  ASSERT_NE(window->findChild<QProgressDialog*>(), nullptr);
  EXPECT_FALSE(window->findChild<QProgressDialog*>()->isVisible());  // closed when done
  auto imported = asset::importGltf(out);
  ASSERT_TRUE(imported.ok()) << imported.error().message;
  EXPECT_EQ(imported->chartCount, rep.chartCount());
  EXPECT_EQ(imported->pages.size(), size_t(rep.pageCount()));

  // The dialog's wavelet choice: its options carry the wavelet and the step, and the asset
  // written from them reads back with the preview's pages, in a smaller file.
  ExportDialog choose(*dir / "choice.glb", window.get());
  auto* pages = choose.findChild<QComboBox*>();
  auto* step = choose.findChild<QDoubleSpinBox*>();
  ASSERT_NE(pages, nullptr);
  ASSERT_NE(step, nullptr);
  EXPECT_FALSE(step->isEnabled());  // JPEG first
  EXPECT_EQ(choose.options().representation, asset::AssetRepresentation::Image);
  pages->setCurrentIndex(pages->findText("Haar", Qt::MatchContains));
  EXPECT_TRUE(step->isEnabled());
  step->setValue(0.064);
  const asset::ExportOptions waveletOptions = choose.options();
  EXPECT_EQ(waveletOptions.representation, asset::AssetRepresentation::Wavelet);
  EXPECT_EQ(waveletOptions.wavelet.wavelet, compress::Wavelet::Haar);
  EXPECT_DOUBLE_EQ(waveletOptions.wavelet.step, 0.064);
  const fs::path wavelet = *dir / "wavelet.glb";
  ASSERT_TRUE(window->exportAsset(wavelet, waveletOptions));
  ASSERT_TRUE(waitFor([&] { return !window->exporting(); }, 300));
  EXPECT_TRUE(window->exportProblem().isEmpty()) << window->exportProblem().toStdString();
  auto fromWavelet = asset::importGltf(wavelet);
  ASSERT_TRUE(fromWavelet.ok()) << fromWavelet.error().message;
  EXPECT_EQ(fromWavelet->pages.size(), size_t(rep.pageCount()));
  EXPECT_LT(fs::file_size(wavelet), fs::file_size(out));

  const fs::path cancelled = *dir / "cancelled.glb";
  ASSERT_TRUE(window->exportAsset(cancelled, options));
  auto* dialog = window->findChild<QProgressDialog*>();
  ASSERT_NE(dialog, nullptr);
  auto* cancel = dialog->findChild<QPushButton*>();
  ASSERT_NE(cancel, nullptr);
  EXPECT_EQ(cancel->text(), "Cancel");
  cancel->click();
  ASSERT_TRUE(waitFor([&] { return !window->exporting(); }, 300));
  EXPECT_TRUE(window->exportProblem().contains("cancelled"))
      << window->exportProblem().toStdString();
  EXPECT_FALSE(fs::exists(cancelled));
  EXPECT_FALSE(dialog->isVisible());
  for (const auto& entry : fs::directory_iterator(*dir))  // no temporary left behind
    EXPECT_EQ(entry.path().filename().string().find("cancelled"), std::string::npos)
        << entry.path();
}

TEST_F(MainWindowTest, EditsThroughTheDocksUndoSaveAndReopen) {
  ASSERT_TRUE(fs::copy_file(*dir / "fish.aspect", *dir / "edit.aspect"));
  fs::copy(*dir / "fish.aspect.d", *dir / "edit.aspect.d", fs::copy_options::recursive);
  fs::remove(*dir / "edit.aspect.d" / ".lock");
  ASSERT_TRUE(openAndConverge(*dir / "edit.aspect"));
  ProjectDocument& doc = *window->document();

  // The slider is the setting; one drag is one undo step.
  QSlider* slider = window->blendDock()->samplesSlider();
  for (int k = 2; k <= 4; ++k) slider->setValue(k);
  EXPECT_EQ(doc.project().settings().samplesPerDirection, 4);
  doc.undoStack().undo();
  EXPECT_EQ(doc.project().settings().samplesPerDirection, 1);
  EXPECT_EQ(slider->value(), 1);
  doc.undoStack().redo();
  EXPECT_EQ(slider->value(), 4);

  // A new view from the viewport's camera, and an image imported into it in the background.
  window->viewport()->goToView(
      camera::Camera::load(test::examplePath("fish-views/right.camera.json")).value(), false);
  window->addViewFromViewport("right");
  ASSERT_NE(doc.project().findView("right"), nullptr);
  EXPECT_EQ(window->viewsDock()->selectedView(), "right");
  // The viewport's camera has the viewport's aspect; the drawing's own camera replaces it.
  ASSERT_TRUE(doc.removeView("right").ok());
  ASSERT_TRUE(
      doc.addView("right",
                  camera::Camera::load(test::examplePath("fish-views/right.camera.json")).value())
          .ok());
  window->importImage("right", test::examplePath("fish-views/right.png"));
  ASSERT_TRUE(waitFor([&] { return !window->importing(); }, 60));
  ASSERT_NE(doc.project().findView("right"), nullptr);
  ASSERT_GT(doc.project().findView("right")->samples.size(), 10000u);
  EXPECT_EQ(window->viewsDock()->list()->count(), 3);

  // The preview follows: it bakes the changed charts again and converges.
  ASSERT_TRUE(waitFor(
      [&] { return window->previewEngine()->upToDate() && window->viewport()->converged(); }, 300));

  ASSERT_TRUE(window->save());
  // The preview's bake goes into the project, so the next open does not bake again.
  EXPECT_TRUE(window->previewEngine()->storingBake());
  ASSERT_TRUE(waitFor([&] { return !window->previewEngine()->storingBake(); }, 120));
  const std::string views = [&] {
    std::string s;
    for (const project::View& v : doc.project().views())
      s += v.name + ":" + std::to_string(v.samples.size()) + ";";
    return s;
  }();
  window.reset();
  auto reopened = ProjectDocument::open(*dir / "edit.aspect");
  ASSERT_TRUE(reopened.ok()) << reopened.error().message;
  std::string again;
  for (const project::View& v : (*reopened)->project().views())
    again += v.name + ":" + std::to_string(v.samples.size()) + ";";
  EXPECT_EQ(again, views);
  EXPECT_EQ((*reopened)->project().settings().samplesPerDirection, 4);
  const workspace::Workspace& w = (*reopened)->workspace();
  const compress::CacheLookup cached = compress::lookUpCachedRepresentation(
      *dir / "edit.aspect",
      compress::bakeKey(w.project, workspace::bakeOptions(w.project.settings())), *w.surface.atlas);
  EXPECT_TRUE(cached.representation.has_value()) << cached.reason;
}

// The widget point that shows a view pixel while the viewport looks through the view.
void sendMouse(Viewport& viewport, QEvent::Type type, const QPointF& at, Qt::MouseButtons held) {
  QMouseEvent event(type, at, viewport.mapToGlobal(at),
                    type == QEvent::MouseMove ? Qt::NoButton : Qt::LeftButton, held,
                    Qt::NoModifier);
  QApplication::sendEvent(&viewport, &event);
}

bool redOnScreen(Viewport& viewport, const QPointF& at) {
  const QImage picture = viewport.grabFramebuffer();
  const double dpr = viewport.devicePixelRatioF();
  const QColor c = picture.pixelColor(int(at.x() * dpr), int(at.y() * dpr));
  return c.red() > 200 && c.green() < 60 && c.blue() < 60;
}

TEST_F(MainWindowTest, AStrokeShowsAtOnceBecomesThePreviewAndUndoes) {
  fs::copy_file(*dir / "fish.aspect", *dir / "paint.aspect", fs::copy_options::overwrite_existing);
  fs::copy(*dir / "fish.aspect.d", *dir / "paint.aspect.d",
           fs::copy_options::recursive | fs::copy_options::overwrite_existing);
  fs::remove(*dir / "paint.aspect.d" / ".lock");
  ASSERT_TRUE(openAndConverge(*dir / "paint.aspect"));
  ProjectDocument& doc = *window->document();
  Viewport& viewport = *window->viewport();
  viewport.goToView("left", false);
  ASSERT_EQ(viewport.paintView(), "left");
  ASSERT_TRUE(waitFor([&] { return viewport.converged(); }, 120));

  window->paintDock()->setColour(QColor(255, 0, 0));
  window->paintDock()->setTool(Tool::Brush);
  EXPECT_EQ(viewport.tool(), Tool::Brush);

  const camera::Camera& cam = doc.project().findView("left")->camera;
  const QPointF from = viewport.widgetPointOf(cam, Vec2(260, 250));
  const QPointF to = viewport.widgetPointOf(cam, Vec2(380, 250));
  const QPointF middle = viewport.widgetPointOf(cam, Vec2(320, 250));
  EXPECT_FALSE(redOnScreen(viewport, middle));
  const int steps = doc.undoStack().count();
  sendMouse(viewport, QEvent::MouseButtonPress, from, Qt::LeftButton);
  sendMouse(viewport, QEvent::MouseMove, middle, Qt::LeftButton);
  sendMouse(viewport, QEvent::MouseMove, to, Qt::LeftButton);
  // Before the stroke ends and before any bake: the dabs are on screen.
  EXPECT_TRUE(redOnScreen(viewport, middle));
  sendMouse(viewport, QEvent::MouseButtonRelease, to, Qt::NoButton);
  EXPECT_EQ(doc.undoStack().count(), steps + 1);
  EXPECT_TRUE(redOnScreen(viewport, middle));

  // The bake catches up: the preview itself has the stroke (the overlay is gone then).
  ASSERT_TRUE(
      waitFor([&] { return window->previewEngine()->upToDate() && viewport.converged(); }, 300));
  EXPECT_TRUE(redOnScreen(viewport, middle));
  // From a little off the view, the stroke is on the surface.
  OrbitCamera off = viewport.orbitCamera();
  off.orbit(0.05, 0.0);
  viewport.setOrbitCamera(off);
  ASSERT_TRUE(waitFor([&] { return viewport.converged(); }, 120));

  doc.undoStack().undo();
  ASSERT_TRUE(
      waitFor([&] { return window->previewEngine()->upToDate() && viewport.converged(); }, 300));
  viewport.goToView("left", false);
  ASSERT_TRUE(waitFor([&] { return viewport.converged(); }, 120));
  EXPECT_FALSE(redOnScreen(viewport, middle));
}

}  // namespace
}  // namespace aspect::editor

int main(int argc, char** argv) {
  ::testing::InitGoogleTest(&argc, argv);
  QSurfaceFormat format;
  format.setVersion(3, 3);
  format.setProfile(QSurfaceFormat::CoreProfile);
  format.setDepthBufferSize(24);
  QSurfaceFormat::setDefaultFormat(format);
  // Without an X display QApplication would abort: the tests then skip themselves.
  std::unique_ptr<QApplication> app;
  if (std::getenv("DISPLAY")) {
    ::setenv("QT_QPA_PLATFORM", "xcb", 0);
    app = std::make_unique<QApplication>(argc, argv);
    QApplication::setOrganizationName("AspectTests");
    QApplication::setApplicationName("AspectTests");
  }
  return RUN_ALL_TESTS();
}

namespace aspect::editor {
namespace {

// Lining an image up: the dialog moves the image over the model (the camera changes, the
// viewport looks through the new one at once), Cancel takes it all back, OK keeps one step.
TEST_F(MainWindowTest, TheCameraDialogLinesTheImageUpAndCancelTakesItBack) {
  ASSERT_TRUE(fs::copy_file(*dir / "fish.aspect", *dir / "camera.aspect"));
  fs::copy(*dir / "fish.aspect.d", *dir / "camera.aspect.d", fs::copy_options::recursive);
  fs::remove(*dir / "camera.aspect.d" / ".lock");
  ASSERT_TRUE(openAndConverge(*dir / "camera.aspect"));
  ProjectDocument& doc = *window->document();
  Viewport* viewport = window->viewport();
  const std::string original = doc.project().findView("left")->camera.toJson().dump();
  const int undoIndex = doc.undoStack().index();

  window->editCamera("left");
  auto* dialog = window->findChild<CameraDialog*>();
  ASSERT_TRUE(dialog);
  ASSERT_TRUE(waitFor([&] { return dialog->isVisible(); }, 10));
  EXPECT_EQ(viewport->paintView(), "left");
  EXPECT_GE(viewport->imageOverlayOpacity(), 0.5);  // the image shows over the model
  const Vec3 centre = viewport->bounds().center();
  const Vec2 before = viewport->camera().project(centre).value();
  auto* offsetX = dialog->findChild<QDoubleSpinBox*>("offsetX");
  ASSERT_TRUE(offsetX);
  offsetX->setValue(10.0);
  // The model moves 10 image pixels left under the image (the image moved right over it), and
  // the viewport looks through the new camera at once.
  const camera::Camera& view = doc.project().findView("left")->camera;
  const double scale = std::min(double(viewport->camera().width()) / view.width(),
                                double(viewport->camera().height()) / view.height());
  const Vec2 after = viewport->camera().project(centre).value();
  EXPECT_NEAR(after.x() - before.x(), -10.0 * scale, 0.05 * scale);
  EXPECT_NEAR(after.y(), before.y(), 0.05 * scale);
  EXPECT_NE(doc.project().findView("left")->camera.toJson().dump(), original);
  dialog->reject();
  EXPECT_EQ(doc.project().findView("left")->camera.toJson().dump(), original);
  EXPECT_EQ(doc.undoStack().index(), undoIndex);
  EXPECT_EQ(viewport->imageOverlayOpacity(), 0.0);

  window->editCamera("left");
  ASSERT_TRUE(waitFor([&] { return window->findChild<CameraDialog*>() != nullptr; }, 10));
  dialog = window->findChild<CameraDialog*>();
  auto* rotation = dialog->findChild<QDoubleSpinBox*>("rotation");
  rotation->setValue(1.0);
  rotation->setValue(2.0);
  dialog->accept();
  EXPECT_EQ(doc.undoStack().index(), undoIndex + 1);  // the two turns are one step
  EXPECT_NE(doc.project().findView("left")->camera.toJson().dump(), original);
  doc.undoStack().undo();
  EXPECT_EQ(doc.project().findView("left")->camera.toJson().dump(), original);
}

}  // namespace
}  // namespace aspect::editor

namespace aspect::editor {
namespace {

// aspect-editor --bench --quick on the test's fish: every figure the issue names, as a number,
// with its baselines beside it (the speeds themselves are the benchmark's, not a test's).
TEST_F(MainWindowTest, TheBenchmarkPrintsEveryFigureItNames) {
  ASSERT_TRUE(fs::copy_file(*dir / "fish.aspect", *dir / "bench.aspect"));
  fs::copy(*dir / "fish.aspect.d", *dir / "bench.aspect.d", fs::copy_options::recursive);
  fs::remove(*dir / "bench.aspect.d" / ".lock");
  EditorBenchOptions options;
  options.project = *dir / "bench.aspect";
  options.quick = true;
  auto report = runEditorBench(*window, options);
  ASSERT_TRUE(report.ok()) << report.error().message;
  EXPECT_EQ((*report)["benchmark"], "editor");
  const nlohmann::json& figures = (*report)["figures"];
  for (const char* name : {"open_fish_seconds", "orbit_fps_1280x800", "converged_after_stop_ms",
                           "dab_to_pixel_ms", "undo_stroke_ms", "open_core_workspace_seconds",
                           "draw_still_ms_1280x800", "slice_refill_all_charts_ms", "core_dab_ms"}) {
    ASSERT_TRUE(figures.contains(name)) << name;
    EXPECT_TRUE(figures[name].is_number()) << name;
    EXPECT_GT(figures[name].get<double>(), 0.0) << name;
  }
  EXPECT_EQ((*report)["inputs"]["viewport"], nlohmann::json::array({1280, 800}));
  // Every edit it made is undone: the project is as it was.
  EXPECT_FALSE(window->document()->isModified());
  EXPECT_TRUE(window->document()->project().findView("left")->paint == std::nullopt);
}

}  // namespace
}  // namespace aspect::editor

namespace aspect::editor {
namespace {

// A photograph's camera from picked pairs: features clicked on the model as a rough camera shows
// it, and the same features on the image (here, where the true camera puts them).
TEST_F(MainWindowTest, PickedPairsSolveAPhotographsCamera) {
  auto doc = ProjectDocument::create(test::examplePath("fish.obj")).value();
  const camera::Camera truth =
      camera::Camera::load(test::examplePath("fish-views") / "left.camera.json").value();
  camera::ImageAlignment off;
  off.offset = Vec2(14, -9);
  off.scale = 1.06;
  off.rotationDegrees = 3.0;
  const camera::Camera rough = camera::aligned(truth, off).value();
  QImage blank(truth.width(), truth.height(), QImage::Format_ARGB32);
  blank.fill(Qt::gray);
  PointPairsDialog dialog(*doc->workspace().scene, rough, blank, blank);
  // Six features spread over the body: points of a grid that the rough camera sees on the fish.
  int picked = 0;
  for (int y = 190; y <= 310 && picked < 6; y += 60)
    for (int x = 170; x <= 470 && picked < 6; x += 75) {
      const camera::CameraRay ray = rough.ray(x, y);
      raycast::Ray r;
      r.origin = ray.origin;
      r.direction = ray.direction;
      const auto hit = doc->workspace().scene->intersect(r);
      if (!hit) continue;
      Q_EMIT dialog.modelCanvas()->clicked(Vec2(x, y));
      Q_EMIT dialog.imageCanvas()->clicked(truth.project(hit->position).value());
      ASSERT_EQ(dialog.pairs().size(), size_t(++picked));
    }
  ASSERT_EQ(picked, 6);
  EXPECT_FALSE(dialog.solved());
  QPushButton* solve = nullptr;
  for (QPushButton* b : dialog.findChildren<QPushButton*>())
    if (b->text() == "Solve") solve = b;
  ASSERT_TRUE(solve && solve->isEnabled());
  solve->click();
  ASSERT_TRUE(dialog.solved());
  EXPECT_LT(dialog.solved()->rmsErrorPixels, 0.05);
  EXPECT_LT((dialog.solved()->camera.position() - truth.position()).norm(), 0.02);
  // A click on the image before one on the model is refused, saying so.
  Q_EMIT dialog.imageCanvas()->clicked(Vec2(10, 10));
  EXPECT_EQ(dialog.pairs().size(), 6u);
  EXPECT_NE(dialog.findChild<QLabel*>("pointPairsStatus")->text().indexOf("model first"), -1);
}

}  // namespace
}  // namespace aspect::editor

namespace aspect::editor {
namespace {

// The blend dock's scrubber moves the camera from one view to another: each view's own camera at
// the ends, a turn between them in the middle.
TEST_F(MainWindowTest, TheScrubberMovesTheCameraFromOneViewToAnother) {
  ASSERT_TRUE(openAndConverge(*dir / "fish.aspect"));
  BlendDock& blend = *window->findChild<BlendDock*>();
  Viewport& viewport = *window->viewport();
  const ProjectDocument& doc = *window->document();
  blend.fromView()->setCurrentIndex(blend.fromView()->findText("left"));
  blend.toView()->setCurrentIndex(blend.toView()->findText("top"));
  blend.scrubber()->setValue(0);
  blend.scrubber()->setValue(100);
  EXPECT_EQ(viewport.paintView(), "top");
  const Vec3 top = doc.project().findView("top")->camera.forward();
  const Vec3 left = doc.project().findView("left")->camera.forward();
  EXPECT_GT(viewport.camera().forward().dot(top), 1.0 - 1e-9);
  blend.scrubber()->setValue(50);
  EXPECT_EQ(viewport.paintView(), "");  // between views there is no view to paint on
  const Vec3 middle = viewport.camera().forward();
  const double half = 0.5 * std::acos(std::clamp(left.dot(top), -1.0, 1.0));
  EXPECT_NEAR(std::acos(std::clamp(middle.dot(left), -1.0, 1.0)), half, 0.1);
  EXPECT_NEAR(std::acos(std::clamp(middle.dot(top), -1.0, 1.0)), half, 0.1);
  blend.scrubber()->setValue(0);
  EXPECT_EQ(viewport.paintView(), "left");
  EXPECT_GT(viewport.camera().forward().dot(left), 1.0 - 1e-9);
}

}  // namespace
}  // namespace aspect::editor

namespace aspect::editor {
namespace {

// View → Show Coverage: instead of the blend, how many views saw each point, and the blend again
// when it is off. The test fish has two views, left and top: the middle of the left flank is seen
// by one or both.
TEST_F(MainWindowTest, TheCoverageHeatMapShowsHowManyViewsSawEachPoint) {
  ASSERT_TRUE(openAndConverge(*dir / "fish.aspect"));
  Viewport& viewport = *window->viewport();
  viewport.goToView("left", false);
  ASSERT_TRUE(waitFor([&] { return viewport.converged(); }, 120));
  const camera::Camera& cam = window->document()->project().findView("left")->camera;
  const QPointF middle = viewport.widgetPointOf(cam, Vec2(300, 250));
  const double dpr = viewport.devicePixelRatioF();
  auto colourAt = [&] {
    return viewport.grabFramebuffer().pixelColor(int(middle.x() * dpr), int(middle.y() * dpr));
  };
  auto isCoverage = [](const QColor& c, int views) {
    const QColor want = Viewport::coverageColour(views);
    return std::abs(c.red() - want.red()) <= 3 && std::abs(c.green() - want.green()) <= 3 &&
           std::abs(c.blue() - want.blue()) <= 3;
  };
  const QColor blend = colourAt();
  EXPECT_FALSE(isCoverage(blend, 1) || isCoverage(blend, 2));
  window->showCoverage(true);
  ASSERT_TRUE(waitFor([&] { return viewport.converged(); }, 120));
  const QColor heat = colourAt();
  EXPECT_TRUE(isCoverage(heat, 1) || isCoverage(heat, 2)) << heat.name().toStdString();
  // Hiding the left view, which saw this point, takes one view off its count.
  ASSERT_TRUE(window->document()->setViewWeight("left", 0.0f).ok());
  ASSERT_TRUE(waitFor([&] { return viewport.converged(); }, 300));
  const QColor hidden = colourAt();
  EXPECT_NE(hidden, heat) << hidden.name().toStdString();
  if (isCoverage(heat, 2)) {
    EXPECT_TRUE(isCoverage(hidden, 1)) << hidden.name().toStdString();
  }
  window->document()->undoStack().undo();
  window->showCoverage(false);
  ASSERT_TRUE(waitFor([&] { return viewport.converged(); }, 300));
  EXPECT_FALSE(isCoverage(colourAt(), 1) || isCoverage(colourAt(), 2));
}

}  // namespace
}  // namespace aspect::editor

namespace aspect::editor {
namespace {

// The blend dock's direction sphere: the directions the two test views saw are "seen", the eye
// follows the camera.
TEST_F(MainWindowTest, TheDirectionSphereShowsTheSeenDirectionsAndTheEye) {
  ASSERT_TRUE(openAndConverge(*dir / "fish.aspect"));
  const DirectionSphere& sphere = *window->findChild<BlendDock*>()->directionSphere();
  const int seen = sphere.count(samples::DirectionState::Seen);
  EXPECT_GT(seen, 0);
  EXPECT_GT(sphere.count(samples::DirectionState::Empty), seen);  // two views, many directions
  window->viewport()->goToView("top", false);
  const Vec3 up = sphere.eye();
  EXPECT_GT(up.y(), 0.95);  // the top view looks down: the eye is above
  window->viewport()->goToView("left", false);
  EXPECT_LT(sphere.eye().z(), -0.95);  // the fish's left side faces -z
  // Hiding both views leaves nothing seen.
  ASSERT_TRUE(window->document()->setViewWeight("left", 0.0f).ok());
  ASSERT_TRUE(window->document()->setViewWeight("top", 0.0f).ok());
  EXPECT_EQ(sphere.count(samples::DirectionState::Seen), 0);
}

}  // namespace
}  // namespace aspect::editor

namespace aspect::editor {
namespace {

// View → Show Chart Boundaries, Show Control Mesh and Show the Selected View's Samples each draw
// over the picture and leave it as it was when turned off; the samples follow the selected view.
TEST_F(MainWindowTest, OverlaysDrawOverThePictureAndTheSamplesFollowTheSelectedView) {
  ASSERT_TRUE(openAndConverge(*dir / "fish.aspect"));
  Viewport& viewport = *window->viewport();
  viewport.goToView("left", false);
  ASSERT_TRUE(waitFor([&] { return viewport.converged(); }, 120));
  const QImage plain = viewport.grabFramebuffer();
  auto changedPixels = [&](const QImage& a, const QImage& b) {
    long n = 0;
    for (int y = 0; y < a.height(); ++y)
      for (int x = 0; x < a.width(); ++x) {
        const QColor p = a.pixelColor(x, y), q = b.pixelColor(x, y);
        n += std::max({std::abs(p.red() - q.red()), std::abs(p.green() - q.green()),
                       std::abs(p.blue() - q.blue())}) > 24;
      }
    return n;
  };
  window->viewsDock()->select("left");
  for (SurfaceOverlay overlay : {SurfaceOverlay::ChartBoundaries, SurfaceOverlay::ControlMesh,
                                 SurfaceOverlay::ViewSamples}) {
    QAction* action = window->overlayAction(overlay);
    ASSERT_TRUE(action && action->isCheckable());
    action->trigger();
    EXPECT_TRUE(viewport.overlayShown(overlay));
    EXPECT_GT(changedPixels(plain, viewport.grabFramebuffer()), 500) << int(overlay);
    action->trigger();
    EXPECT_FALSE(viewport.overlayShown(overlay));
    EXPECT_LT(changedPixels(plain, viewport.grabFramebuffer()), 10) << int(overlay);
  }
  // The left view's samples cover the flank it looks at; the top view saw less of it.
  window->overlayAction(SurfaceOverlay::ViewSamples)->trigger();
  const long left = changedPixels(plain, viewport.grabFramebuffer());
  window->viewsDock()->select("top");
  EXPECT_EQ(viewport.sampleSitesView(), "top");
  const long top = changedPixels(plain, viewport.grabFramebuffer());
  EXPECT_GT(top, 0);
  EXPECT_LT(top, left / 2);
  // A renamed view keeps its dots.
  ASSERT_TRUE(window->document()->renameView("top", "dorsal").ok());
  EXPECT_EQ(viewport.sampleSitesView(), "dorsal");
  EXPECT_EQ(changedPixels(plain, viewport.grabFramebuffer()), top);
}

}  // namespace
}  // namespace aspect::editor

namespace aspect::editor {
namespace {

// Every tool and every button of the views dock shows its icon from resources/icons (drawn by
// Qt's SVG icon engine), and the application has its own.
// Input as the window system delivers it: to the viewport's own native window first, from which
// it must reach the viewport (a drag orbits, a stroke paints) and the main window's shortcuts.
TEST_F(MainWindowTest, InputOnTheViewportsWindowReachesTheViewportAndTheShortcuts) {
  fs::copy_file(*dir / "fish.aspect", *dir / "input.aspect", fs::copy_options::overwrite_existing);
  fs::copy(*dir / "fish.aspect.d", *dir / "input.aspect.d",
           fs::copy_options::recursive | fs::copy_options::overwrite_existing);
  fs::remove(*dir / "input.aspect.d" / ".lock");
  ASSERT_TRUE(openAndConverge(*dir / "input.aspect"));
  ASSERT_TRUE(waitFor([&] { return window->viewport()->surfaceWindow()->isExposed(); }, 10));
  const QPoint centre(window->viewport()->width() / 2, window->viewport()->height() / 2);
  {
    QWindow* surface = window->viewport()->surfaceWindow();
    // A project dropped on the picture opens.
    QMimeData dropped;
    dropped.setUrls({QUrl::fromLocalFile(QString::fromStdString((*dir / "fish.aspect").string()))});
    QDragEnterEvent enter(centre, Qt::CopyAction, &dropped, Qt::NoButton, Qt::NoModifier);
    QApplication::sendEvent(surface, &enter);
    EXPECT_TRUE(enter.isAccepted());
    QDropEvent drop(QPointF(centre), Qt::CopyAction, &dropped, Qt::NoButton, Qt::NoModifier);
    QApplication::sendEvent(surface, &drop);
    ASSERT_TRUE(window->document());
    EXPECT_EQ(window->document()->path(), *dir / "fish.aspect");
    ASSERT_TRUE(openAndConverge(*dir / "input.aspect"));
  }
  Viewport& viewport = *window->viewport();
  QWindow* surface = viewport.surfaceWindow();
  ASSERT_TRUE(waitFor([&] { return surface->isExposed(); }, 10));

  // A middle-button drag turns the camera.
  const Mat3 before = viewport.camera().cameraFromWorldRotation();
  QTest::mousePress(surface, Qt::MiddleButton, {}, centre);
  QTest::mouseMove(surface, centre + QPoint(60, 20));
  QTest::mouseRelease(surface, Qt::MiddleButton, {}, centre + QPoint(60, 20));
  EXPECT_GT((viewport.camera().cameraFromWorldRotation() - before).norm(), 0.1);

  // The brush's shortcut, typed with the picture focused, reaches the main window's action.
  surface->requestActivate();
  ASSERT_TRUE(waitFor([&] { return QGuiApplication::focusWindow() == surface; }, 10));
  QTest::keyClick(surface, Qt::Key_B);
  EXPECT_EQ(viewport.tool(), Tool::Brush);

  // A stroke through the window paints on the view looked through: one undo step.
  viewport.goToView("left", false);
  ASSERT_TRUE(waitFor([&] { return viewport.converged(); }, 120));
  ProjectDocument& doc = *window->document();
  const camera::Camera& cam = doc.project().findView("left")->camera;
  window->paintDock()->setColour(QColor(255, 0, 0));
  const int steps = doc.undoStack().count();
  const QPoint from = viewport.widgetPointOf(cam, Vec2(260, 250)).toPoint();
  const QPoint to = viewport.widgetPointOf(cam, Vec2(380, 250)).toPoint();
  QTest::mousePress(surface, Qt::LeftButton, {}, from);
  QTest::mouseMove(surface, (from + to) / 2);
  QTest::mouseMove(surface, to);
  QTest::mouseRelease(surface, Qt::LeftButton, {}, to);
  EXPECT_EQ(doc.undoStack().count(), steps + 1);
  EXPECT_TRUE(redOnScreen(viewport, viewport.widgetPointOf(cam, Vec2(320, 250))));
}

TEST_F(MainWindowTest, ToolsAndViewButtonsShowTheirIcons) {
  ASSERT_TRUE(openAndConverge(*dir / "fish.aspect"));
  auto draws = [](const QIcon& icon) {
    const QImage image = icon.pixmap(24, 24).toImage();
    if (image.isNull()) return false;
    for (int y = 0; y < image.height(); ++y)
      for (int x = 0; x < image.width(); ++x)
        if (qAlpha(image.pixel(x, y)) > 128) return true;
    return false;
  };
  int buttons = 0;
  for (QWidget* dock :
       {static_cast<QWidget*>(window->viewsDock()), static_cast<QWidget*>(window->paintDock())})
    for (QToolButton* b : dock->findChildren<QToolButton*>()) {
      if (b->text().isEmpty() || b->text() == "..." || b->parent() == nullptr) continue;
      if (b->objectName().startsWith("qt_")) continue;  // the dock's own float and close buttons
      ++buttons;
      EXPECT_TRUE(draws(b->icon())) << b->text().toStdString();
    }
  EXPECT_GE(buttons, 10);  // six in Views, four tools
  EXPECT_TRUE(draws(QApplication::windowIcon()) || draws(QIcon(":/icons/aspect.svg")));
}

}  // namespace
}  // namespace aspect::editor
