#include "document/project_document.h"

#include <gtest/gtest.h>

#include <QCoreApplication>
#include <QSignalSpy>
#include <QThread>
#include <QUndoStack>

#include <nlohmann/json.hpp>

#include <unistd.h>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <random>
#include <span>
#include <string>

#include "aspect/camera/camera.h"
#include "aspect/camera/image_alignment.h"
#include "aspect/camera/preset_views.h"
#include "document/image_import.h"
#include "test_meshes.h"

namespace aspect::editor {
namespace {

namespace fs = std::filesystem;

camera::Camera fishCamera(const std::string& view) {
  return camera::Camera::load(test::examplePath("fish-views/" + view + ".camera.json")).value();
}
fs::path fishImage(const std::string& view) {
  return test::examplePath("fish-views/" + view + ".png");
}

class ProjectDocumentTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir = fs::temp_directory_path() /
          ("aspect-document-test-" + std::to_string(::getpid()) + "-" +
           ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir);
    fs::create_directories(dir);
    auto created = ProjectDocument::create(test::examplePath("fish.obj"));
    ASSERT_TRUE(created.ok()) << created.error().message;
    doc = std::move(*created);
  }
  void TearDown() override {
    doc.reset();
    fs::remove_all(dir);
  }

  // Imports a fish drawing into an existing view through the same calls the window makes.
  void importFish(const std::string& view) {
    auto imported = importImage(doc->workspace(), *doc->project().findView(view), fishImage(view));
    ASSERT_TRUE(imported.ok()) << imported.error().message;
    ASSERT_TRUE(doc->setViewImage(view, std::move(imported->image), "import").ok());
  }

  // What the project and the store hold, in order: equal for equal documents.
  std::string describe() const {
    std::string text;
    const project::Settings& s = doc->project().settings();
    text += "k" + std::to_string(s.samplesPerDirection) + (s.yiq ? " yiq" : "") + " bins" +
            std::to_string(s.directionBinTarget) + ";";
    for (const project::View& v : doc->project().views())
      text += v.name + "#" + std::to_string(v.source) + " w" + std::to_string(v.weight) + " " +
              std::to_string(v.samples.size()) + (v.image ? " img" : "") + ";";
    text += " store " + std::to_string(doc->store().sampleCount());
    return text;
  }

  fs::path dir;
  std::unique_ptr<ProjectDocument> doc;
};

TEST_F(ProjectDocumentTest, EveryEditUndoesAndRedoesToTheSameState) {
  const std::string empty = describe();
  ASSERT_TRUE(doc->addView("left", fishCamera("left")).ok());
  ASSERT_TRUE(doc->addView("top", fishCamera("top")).ok());
  importFish("left");
  importFish("top");
  const size_t leftSamples = doc->project().findView("left")->samples.size();
  EXPECT_GT(leftSamples, 10000u);
  EXPECT_EQ(doc->store().sampleCount(),
            leftSamples + doc->project().findView("top")->samples.size());

  std::vector<std::string> states{describe()};
  auto edit = [&](Status s) {
    ASSERT_TRUE(s.ok()) << s.error().message;
    states.push_back(describe());
  };
  edit(doc->renameView("top", "dorsal"));
  edit(doc->moveView("dorsal", 0));
  edit(doc->setViewWeight("left", 0.0f));
  edit(doc->removeView("dorsal"));
  project::Settings settings = doc->project().settings();
  settings.yiq = true;
  edit(doc->setSettings(settings));
  EXPECT_EQ(doc->project().findView("left")->weight, 0.0f);
  EXPECT_EQ(doc->store().sampleCount(), leftSamples);  // the hidden view keeps its samples

  // Back through every state, then forward again.
  QUndoStack& stack = doc->undoStack();
  for (size_t i = states.size() - 1; i > 0; --i) {
    stack.undo();
    EXPECT_EQ(describe(), states[i - 1]) << "after undoing edit " << i;
  }
  for (size_t i = 1; i < states.size(); ++i) {
    stack.redo();
    EXPECT_EQ(describe(), states[i]) << "after redoing edit " << i;
  }
  while (stack.canUndo()) stack.undo();
  EXPECT_EQ(describe(), empty);
}

TEST_F(ProjectDocumentTest, BadEditsAreRefusedAndPushNothing) {
  ASSERT_TRUE(doc->addView("a", fishCamera("left")).ok());
  ASSERT_TRUE(doc->addView("b", fishCamera("right")).ok());
  const int before = doc->undoStack().count();
  EXPECT_FALSE(doc->addView("a", fishCamera("top")).ok());
  EXPECT_FALSE(doc->addView("no spaces", fishCamera("top")).ok());
  EXPECT_FALSE(doc->renameView("a", "b").ok());
  EXPECT_FALSE(doc->renameView("missing", "c").ok());
  EXPECT_FALSE(doc->removeView("missing").ok());
  EXPECT_FALSE(doc->setViewWeight("a", -1.0f).ok());
  project::Settings s = doc->project().settings();
  s.samplesPerDirection = 0;
  EXPECT_FALSE(doc->setSettings(s).ok());
  // Samples of another view's source would corrupt the store: refused.
  ViewImage foreign;
  foreign.samples.resize(1);
  foreign.samples[0].source = doc->project().findView("b")->source;
  EXPECT_FALSE(doc->setViewImage("a", foreign, "x").ok());
  EXPECT_EQ(doc->undoStack().count(), before);
  EXPECT_TRUE(doc->renameView("a", "a").ok());  // no change, no step
  EXPECT_EQ(doc->undoStack().count(), before);
}

TEST_F(ProjectDocumentTest, ASliderDragIsOneUndoStepButTogglesAreNot) {
  project::Settings s = doc->project().settings();
  for (int k = 2; k <= 6; ++k) {
    s.samplesPerDirection = k;
    ASSERT_TRUE(doc->setSettings(s).ok());
  }
  EXPECT_EQ(doc->undoStack().count(), 1);
  s.yiq = true;
  ASSERT_TRUE(doc->setSettings(s).ok());
  s.yiq = false;
  ASSERT_TRUE(doc->setSettings(s).ok());
  EXPECT_EQ(doc->undoStack().count(), 3);
  doc->undoStack().undo();
  doc->undoStack().undo();
  EXPECT_EQ(doc->project().settings().samplesPerDirection, 6);
  doc->undoStack().undo();
  EXPECT_EQ(doc->project().settings().samplesPerDirection, 1);
}

TEST_F(ProjectDocumentTest, ChangingTheDirectionBinsRebinsEverySample) {
  ASSERT_TRUE(doc->addView("left", fishCamera("left")).ok());
  importFish("left");
  const size_t samples = doc->store().sampleCount();
  project::Settings s = doc->project().settings();
  s.directionBinTarget = 200;
  ASSERT_TRUE(doc->setSettings(s).ok());
  EXPECT_EQ(doc->store().options().directionBinTarget, 200);
  EXPECT_EQ(doc->store().sampleCount(), samples);
  doc->undoStack().undo();
  EXPECT_EQ(doc->store().options().directionBinTarget, 800);
  EXPECT_EQ(doc->store().sampleCount(), samples);
}

TEST_F(ProjectDocumentTest, EditsAreAnnouncedOnceEach) {
  QSignalSpy spy(doc.get(), &ProjectDocument::changed);
  ASSERT_TRUE(doc->addView("left", fishCamera("left")).ok());
  ASSERT_TRUE(doc->renameView("left", "flank").ok());
  ASSERT_EQ(spy.count(), 3);  // added, renamed, and the stack no longer clean
  std::vector<ChangeEvent::Kind> kinds;
  for (const QList<QVariant>& args : spy) kinds.push_back(args[0].value<ChangeEvent>().kind);
  EXPECT_NE(std::find(kinds.begin(), kinds.end(), ChangeEvent::Kind::ViewAdded), kinds.end());
  const auto renamed = std::find_if(spy.begin(), spy.end(), [](const QList<QVariant>& args) {
    return args[0].value<ChangeEvent>().kind == ChangeEvent::Kind::ViewRenamed;
  });
  ASSERT_NE(renamed, spy.end());
  EXPECT_EQ((*renamed)[0].value<ChangeEvent>().view, "flank");
  EXPECT_EQ((*renamed)[0].value<ChangeEvent>().previousName, "left");
}

TEST_F(ProjectDocumentTest, SaveAndReopenKeepEverythingAndHoldTheLock) {
  ASSERT_TRUE(doc->addView("left", fishCamera("left")).ok());
  ASSERT_TRUE(doc->addView("top", fishCamera("top")).ok());
  importFish("left");
  ASSERT_TRUE(doc->setViewWeight("top", 0.0f).ok());
  project::Settings s = doc->project().settings();
  s.samplesPerDirection = 4;
  ASSERT_TRUE(doc->setSettings(s).ok());
  EXPECT_FALSE(doc->save().ok());  // never saved: it needs a path
  EXPECT_TRUE(doc->isModified());
  const fs::path manifest = dir / "fish.aspect";
  ASSERT_TRUE(doc->saveAs(manifest).ok());
  EXPECT_FALSE(doc->isModified());
  EXPECT_EQ(doc->path(), manifest);
  const std::string saved = describe();

  // While this document is open, nobody else may write the project.
  auto other = ProjectDocument::open(manifest, std::chrono::milliseconds(0));
  ASSERT_FALSE(other.ok());
  EXPECT_NE(other.error().message.find("aspect-editor"), std::string::npos)
      << other.error().message;

  doc.reset();
  auto reopened = ProjectDocument::open(manifest);
  ASSERT_TRUE(reopened.ok()) << reopened.error().message;
  doc = std::move(*reopened);
  EXPECT_EQ(describe(), saved);
  EXPECT_FALSE(doc->isModified());
  EXPECT_FALSE(doc->undoStack().canUndo());
}

TEST_F(ProjectDocumentTest, ImportRefusesAnImageOfTheWrongSizeByName) {
  ASSERT_TRUE(doc->addView("left", fishCamera("left").resized(320, 240)).ok());
  auto imported =
      importImage(doc->workspace(), *doc->project().findView("left"), fishImage("left"));
  ASSERT_FALSE(imported.ok());
  EXPECT_NE(imported.error().message.find("left.png"), std::string::npos)
      << imported.error().message;
  auto missing =
      importImage(doc->workspace(), *doc->project().findView("left"), dir / "missing.png");
  ASSERT_FALSE(missing.ok());
  EXPECT_NE(missing.error().message.find("missing.png"), std::string::npos);
}

TEST_F(ProjectDocumentTest, OpenRefusesABrokenProjectByName) {
  const fs::path manifest = dir / "broken.aspect";
  { std::ofstream(manifest) << "{\"format\": \"aspect-project\", \"version\": 1"; }
  auto opened = ProjectDocument::open(manifest);
  ASSERT_FALSE(opened.ok());
  EXPECT_NE(opened.error().message.find("broken.aspect"), std::string::npos)
      << opened.error().message;
  auto mesh = ProjectDocument::create(dir / "none.obj");
  ASSERT_FALSE(mesh.ok());
  EXPECT_NE(mesh.error().message.find("none.obj"), std::string::npos);
}

}  // namespace
}  // namespace aspect::editor

namespace aspect::editor {
namespace {

// Red pixels in the layer's rectangle around (x, y).
bool layerIsRedAt(ProjectDocument& doc, const std::string& view, int x, int y) {
  const io::ImageRGBA* layer = doc.paintLayer(view);
  return layer && layer->at(x, y)[3] > 0.9f && layer->at(x, y)[0] > 0.9f &&
         layer->at(x, y)[1] < 0.1f;
}

class PaintingTest : public ProjectDocumentTest {};

TEST_F(PaintingTest, AStrokeIsOneUndoStepAndBecomesTheViewsSamples) {
  ASSERT_TRUE(doc->addView("left", fishCamera("left")).ok());
  importFish("left");
  const std::vector<samples::Sample> before = doc->project().findView("left")->samples;
  const int steps = doc->undoStack().count();

  paint::Brush brush{Vec3(1, 0, 0), 10.0, 1.0, 1.0, false};
  ASSERT_TRUE(doc->beginStroke("left", brush).ok());
  EXPECT_FALSE(doc->beginStroke("left", brush).ok());  // one at a time
  QSignalSpy painted(doc.get(), &ProjectDocument::paintChanged);
  for (int x = 250; x <= 400; x += 30) doc->strokeTo({Vec2(x, 250), 1.0});
  EXPECT_GE(painted.count(), 5);  // every dab is shown as it comes
  EXPECT_TRUE(layerIsRedAt(*doc, "left", 320, 250));
  ASSERT_TRUE(doc->endStroke().ok());
  EXPECT_EQ(doc->undoStack().count(), steps + 1);
  EXPECT_EQ(doc->undoStack().text(steps), "Paint in view \u201cleft\u201d");

  // The samples are the drawing with the stroke over it: the same pixels, some now red.
  const project::View& v = *doc->project().findView("left");
  ASSERT_TRUE(v.paint);
  ASSERT_EQ(v.samples.size(), before.size());
  size_t red = 0;
  for (const samples::Sample& s : v.samples) red += s.rgb[0] > 0.9f && s.rgb[1] < 0.1f;
  EXPECT_GT(red, 1000u);

  doc->undoStack().undo();
  EXPECT_FALSE(layerIsRedAt(*doc, "left", 320, 250));
  EXPECT_FALSE(doc->project().findView("left")->paint);  // the first stroke undone: no paint
  size_t redAfterUndo = 0;
  for (const samples::Sample& s : doc->project().findView("left")->samples)
    redAfterUndo += s.rgb[0] > 0.9f && s.rgb[1] < 0.1f;
  EXPECT_LT(redAfterUndo, red / 10);
  doc->undoStack().redo();
  EXPECT_TRUE(layerIsRedAt(*doc, "left", 320, 250));

  // Saved and reopened, the paint is the project's.
  ASSERT_TRUE(doc->saveAs(dir / "painted.aspect").ok());
  doc.reset();
  doc = ProjectDocument::open(dir / "painted.aspect").value();
  EXPECT_TRUE(layerIsRedAt(*doc, "left", 320, 250));
  EXPECT_EQ(doc->project().findView("left")->samples.size(), before.size());
}

// Samples in a canonical order, to compare two captures as sets.
std::vector<samples::Sample> sorted(std::vector<samples::Sample> samples) {
  auto key = [](const samples::Sample& a) {
    return std::tie(a.chart, a.s, a.t, a.direction, a.rgb[0], a.rgb[1], a.rgb[2], a.source);
  };
  std::sort(samples.begin(), samples.end(),
            [&](const samples::Sample& a, const samples::Sample& b) { return key(a) < key(b); });
  return samples;
}

bool sameSamples(const std::vector<samples::Sample>& a, const std::vector<samples::Sample>& b) {
  const auto x = sorted(a), y = sorted(b);
  return x.size() == y.size() &&
         std::equal(x.begin(), x.end(), y.begin(), [](const auto& p, const auto& q) {
           return std::memcmp(&p, &q, sizeof(samples::Sample)) == 0;
         });
}

// A stroke becomes samples as it goes: each flush of its latest dabs leaves the view's samples
// exactly what capturing the whole view would give, and the store holds them; the stroke's end
// changes nothing more.
TEST_F(PaintingTest, AStrokeBecomesSamplesAsItGoes) {
  ASSERT_TRUE(doc->addView("left", fishCamera("left")).ok());
  importFish("left");
  auto view = [&] { return doc->project().findView("left"); };
  auto red = [](std::span<const samples::Sample> samples) {
    size_t n = 0;
    for (const samples::Sample& s : samples) n += s.rgb[0] > 0.9f && s.rgb[1] < 0.1f;
    return n;
  };
  auto redInStore = [&] {
    size_t n = 0;
    for (int c = 0; c < doc->store().atlas().chartCount(); ++c)
      for (const samples::BinnedSample& s : doc->store().chart(c).samples)
        n += s.source == view()->source && s.rgb[0] > 0.9f && s.rgb[1] < 0.1f;
    return n;
  };
  auto wholeCapture = [&] {
    return workspace::captureView(*doc->workspace().surface.atlas, *doc->workspace().scene, *view(),
                                  doc->paintLayer("left"))
        .value();
  };
  const size_t samplesBefore = view()->samples.size();

  ASSERT_TRUE(doc->beginStroke("left", paint::Brush{Vec3(1, 0, 0), 10.0, 1.0, 1.0, false}).ok());
  for (int x = 250; x <= 320; x += 10) doc->strokeTo({Vec2(x, 250), 1.0});
  const uint64_t revision = doc->samplesRevision();
  doc->flushStroke();
  EXPECT_GT(doc->samplesRevision(), revision);
  const size_t first = red(view()->samples);
  EXPECT_GT(first, 300u);
  EXPECT_EQ(redInStore(), first);
  EXPECT_TRUE(sameSamples(view()->samples, wholeCapture()));
  EXPECT_EQ(view()->samples.size(), samplesBefore);  // the same pixels, recoloured

  // The next dabs come in on their own, a moment later.
  for (int x = 330; x <= 400; x += 10) doc->strokeTo({Vec2(x, 262), 1.0});
  for (int i = 0; i < 100 && red(view()->samples) == first; ++i) {
    QCoreApplication::processEvents(QEventLoop::AllEvents, 20);
    QThread::msleep(10);
  }
  const size_t second = red(view()->samples);
  EXPECT_GT(second, first + 300);
  EXPECT_EQ(redInStore(), second);
  EXPECT_TRUE(sameSamples(view()->samples, wholeCapture()));

  ASSERT_TRUE(doc->endStroke().ok());
  EXPECT_EQ(red(view()->samples), second);
  EXPECT_EQ(redInStore(), second);

  // Painting from nothing (a view without an image): the dabs alone become its samples.
  ASSERT_TRUE(doc->addView("top", fishCamera("top")).ok());
  ASSERT_TRUE(doc->beginStroke("top", paint::Brush{Vec3(0, 0, 1), 14.0, 1.0, 1.0, false}).ok());
  for (int x = 250; x <= 400; x += 10) doc->strokeTo({Vec2(x, 240), 1.0});
  doc->flushStroke();
  const project::View& top = *doc->project().findView("top");
  EXPECT_GT(top.samples.size(), 1000u);
  EXPECT_TRUE(sameSamples(
      top.samples, workspace::captureView(*doc->workspace().surface.atlas, *doc->workspace().scene,
                                          top, doc->paintLayer("top"))
                       .value()));
  ASSERT_TRUE(doc->endStroke().ok());
}

// The layer's file keeps 8 bits; a deleted view's undo brings back the layer as it was painted
// (the random replay below found it coming back from its file, rounded).
TEST_F(PaintingTest, DeletingAPaintedViewAndUndoingBringsItsPaintBackExactly) {
  ASSERT_TRUE(doc->addView("left", fishCamera("left")).ok());
  ASSERT_TRUE(
      doc->beginStroke("left", paint::Brush{Vec3(0.3, 0.6, 0.9), 12.0, 0.3, 0.37, false}).ok());
  for (int x = 250; x <= 400; x += 20) doc->strokeTo({Vec2(x, 250), 0.8});
  ASSERT_TRUE(doc->endStroke().ok());
  const std::vector<float> painted = doc->paintLayer("left")->pixels;
  ASSERT_TRUE(doc->removeView("left").ok());
  doc->undoStack().undo();
  ASSERT_TRUE(doc->paintLayer("left"));
  EXPECT_TRUE(doc->paintLayer("left")->pixels == painted);
}

TEST_F(PaintingTest, LayersHideShowAndClearWithoutTouchingEachOther) {
  ASSERT_TRUE(doc->addView("left", fishCamera("left")).ok());
  importFish("left");
  ASSERT_TRUE(doc->beginStroke("left", paint::Brush{Vec3(1, 0, 0), 12.0, 1.0, 1.0, false}).ok());
  doc->strokeTo({Vec2(300, 250), 1.0});
  ASSERT_TRUE(doc->endStroke().ok());
  const size_t all = doc->project().findView("left")->samples.size();

  // The image hidden: only the stroke's pixels are samples.
  ASSERT_TRUE(doc->setLayerVisible("left", false, false).ok());
  const size_t paintOnly = doc->project().findView("left")->samples.size();
  EXPECT_GT(paintOnly, 100u);
  EXPECT_LT(paintOnly, all / 20);
  EXPECT_TRUE(layerIsRedAt(*doc, "left", 300, 250));  // the layer is untouched
  // Both hidden: no samples, and nothing lost.
  ASSERT_TRUE(doc->setLayerVisible("left", true, false).ok());
  EXPECT_TRUE(doc->project().findView("left")->samples.empty());
  EXPECT_EQ(doc->store().sampleCount(), 0u);
  doc->undoStack().undo();
  doc->undoStack().undo();
  EXPECT_EQ(doc->project().findView("left")->samples.size(), all);

  ASSERT_TRUE(doc->clearPaint("left").ok());
  EXPECT_FALSE(doc->project().findView("left")->paint);
  EXPECT_FALSE(layerIsRedAt(*doc, "left", 300, 250));
  EXPECT_TRUE(doc->project().findView("left")->image);  // the image stays
  doc->undoStack().undo();
  EXPECT_TRUE(layerIsRedAt(*doc, "left", 300, 250));
  EXPECT_EQ(doc->project().findView("left")->samples.size(), all);
}

}  // namespace
}  // namespace aspect::editor

namespace aspect::editor {
namespace {

TEST_F(ProjectDocumentTest, TheNineFishViewsAreOneUndoStepAndKeepNamesFree) {
  ASSERT_TRUE(doc->addView("top", fishCamera("top")).ok());
  const int before = doc->undoStack().count();
  ASSERT_TRUE(doc->addPresetViews({}, 320, 240).ok());
  EXPECT_EQ(doc->undoStack().count(), before + 1);
  ASSERT_EQ(doc->project().views().size(), 10u);
  EXPECT_TRUE(doc->project().findView("top-2"));  // "top" was taken
  EXPECT_TRUE(doc->project().findView("right-down"));
  EXPECT_EQ(doc->project().findView("left-up")->camera.width(), 320);
  doc->undoStack().undo();
  EXPECT_EQ(doc->project().views().size(), 1u);
  ASSERT_TRUE(doc->addPresetViews({"back"}, 320, 240).ok());
  EXPECT_EQ(doc->project().views().back().name, "back");
  EXPECT_FALSE(doc->addPresetViews({"sideways"}, 320, 240).ok());
  EXPECT_EQ(doc->project().views().size(), 2u);
}

TEST_F(ProjectDocumentTest, ANewCameraCapturesTheViewAgainAndOneDialogsChangesMerge) {
  ASSERT_TRUE(doc->addView("left", fishCamera("left")).ok());
  importFish("left");
  const camera::Camera original = doc->project().findView("left")->camera;
  const std::vector<samples::Sample> originalSamples = doc->project().findView("left")->samples;
  const int before = doc->undoStack().count();
  for (double x : {4.0, 8.0, 12.0}) {
    camera::ImageAlignment alignment;
    alignment.offset = Vec2(x, 0.0);
    ASSERT_TRUE(
        doc->setViewCamera("left", camera::aligned(original, alignment).value(), "align", 7).ok());
  }
  EXPECT_EQ(doc->undoStack().count(), before + 1);  // one step for the three
  const project::View& moved = *doc->project().findView("left");
  EXPECT_NE(moved.camera.toJson(), original.toJson());
  ASSERT_FALSE(moved.samples.empty());
  // The samples were captured again: the same image seen by another camera lands elsewhere.
  EXPECT_FALSE(moved.samples.size() == originalSamples.size() &&
               std::equal(moved.samples.begin(), moved.samples.end(), originalSamples.begin(),
                          [](const samples::Sample& a, const samples::Sample& b) {
                            return a.chart == b.chart && a.s == b.s && a.t == b.t;
                          }));
  EXPECT_EQ(doc->store().sampleCount(), moved.samples.size());
  doc->undoStack().undo();
  EXPECT_EQ(doc->project().findView("left")->camera.toJson(), original.toJson());
  EXPECT_EQ(doc->project().findView("left")->samples.size(), originalSamples.size());
  // Another key is another step; a camera of another size than the image is refused.
  doc->undoStack().redo();
  ASSERT_TRUE(doc->setViewCamera("left", original, "back", 8).ok());
  EXPECT_EQ(doc->undoStack().count(), before + 2);
  auto refused = doc->setViewCamera("left", original.resized(320, 240), "small");
  ASSERT_FALSE(refused.ok());
  EXPECT_NE(refused.error().message.find("640x480"), std::string::npos);
  EXPECT_EQ(doc->undoStack().count(), before + 2);
}

}  // namespace
}  // namespace aspect::editor

namespace aspect::editor {
namespace {

// One edit as the random session made it, to be made again on a fresh document.
struct RecordedEdit {
  enum class Kind { Add, Import, Paint, Remove } kind;
  std::string view;
  int preset = 0;      // Add: which of the nine
  int image = 0;       // Import: which test image
  paint::Brush brush;  // Paint
  std::vector<paint::StrokePoint> points;
};

class EditReplayTest : public ProjectDocumentTest {
 protected:
  static constexpr int kWidth = 64, kHeight = 48;

  void makeImages() {
    std::mt19937 rng(11);
    std::uniform_real_distribution<float> u(0.0f, 1.0f);
    for (int i = 0; i < 3; ++i) {
      io::ImageRGBA image(kWidth, kHeight);
      for (size_t p = 0; p < image.pixels.size(); ++p) image.pixels[p] = p % 4 == 3 ? 1.0f : u(rng);
      images.push_back(dir / ("image" + std::to_string(i) + ".png"));
      ASSERT_TRUE(io::writeImage(image, images.back()).ok());
    }
    presets = camera::presetViews(doc->workspace().scene->tessellation().vertices(),
                                  doc->workspace().scene->tessellation().frame(), kWidth, kHeight);
    ASSERT_EQ(presets.size(), 9u);
  }

  // Makes the edit through the document's calls; true if it became one undo step.
  bool apply(ProjectDocument& d, const RecordedEdit& e) {
    const int before = d.undoStack().index();
    switch (e.kind) {
      case RecordedEdit::Kind::Add:
        (void)d.addView(e.view, presets[size_t(e.preset)].camera);
        break;
      case RecordedEdit::Kind::Import: {
        auto imported = importImage(d.workspace(), *d.project().findView(e.view),
                                    images[size_t(e.image)], d.paintLayer(e.view));
        if (imported) (void)d.setViewImage(e.view, std::move(imported->image), "import");
        break;
      }
      case RecordedEdit::Kind::Paint:
        if (!d.beginStroke(e.view, e.brush).ok()) break;
        for (const paint::StrokePoint& p : e.points) d.strokeTo(p);
        (void)d.endStroke();
        break;
      case RecordedEdit::Kind::Remove:
        (void)d.removeView(e.view);
        break;
    }
    return d.undoStack().index() == before + 1;
  }

  // Everything an edit can change, by view name: order, camera, image, paint and samples.
  static std::string state(ProjectDocument& d) {
    std::string text;
    for (const project::View& v : d.project().views()) {
      text += v.name + " " + v.camera.toJson().dump() + (v.image ? v.image->string() : "-");
      const io::ImageRGBA* layer = v.paint ? d.paintLayer(v.name) : nullptr;
      size_t paintHash = 0;
      if (layer)
        for (float x : layer->pixels) paintHash = paintHash * 1000003u ^ std::hash<float>()(x);
      size_t sampleHash = v.samples.size();
      for (const samples::Sample& s : v.samples)  // not the source id: the replay numbers anew
        sampleHash = sampleHash * 1000003u ^ std::hash<float>()(s.s) ^ std::hash<float>()(s.t) ^
                     s.chart ^ std::hash<float>()(s.rgb[0] + 3 * s.rgb[1] + 7 * s.rgb[2]);
      text +=
          " paint " + std::to_string(paintHash) + " samples " + std::to_string(sampleHash) + ";\n";
    }
    return text + "store " + std::to_string(d.store().sampleCount());
  }

  std::vector<fs::path> images;
  std::vector<camera::PresetView> presets;
};

// Thousands of random edits, undos and redos end where making only the edits that survived,
// from scratch, ends.
TEST_F(EditReplayTest, ARandomSessionEndsAsItsSurvivingEditsReplayedFromScratch) {
  makeImages();
  const int edits =
      std::getenv("ASPECT_REPLAY_EDITS") ? std::atoi(std::getenv("ASPECT_REPLAY_EDITS")) : 10000;
  std::mt19937 rng(2026);
  auto pick = [&](int n) { return std::uniform_int_distribution<int>(0, n - 1)(rng); };
  std::vector<RecordedEdit> done, undone;
  int added = 0, counts[6] = {};
  for (int step = 0; step < edits; ++step) {
    const auto& views = doc->project().views();
    int op = pick(100);
    if (views.empty() && op >= 35) op = 40;  // nothing to import, paint or remove: add one
    if (op < 20) {                           // undo
      if (!doc->undoStack().canUndo()) continue;
      doc->undoStack().undo();
      undone.push_back(done.back());
      done.pop_back();
      ++counts[0];
      continue;
    }
    if (op < 35) {  // redo
      if (!doc->undoStack().canRedo()) continue;
      doc->undoStack().redo();
      done.push_back(undone.back());
      undone.pop_back();
      ++counts[1];
      continue;
    }
    RecordedEdit e;
    if (op < 45 && views.size() < 6) {
      e.kind = RecordedEdit::Kind::Add;
      e.view = "v" + std::to_string(added++);
      e.preset = pick(9);
    } else if (views.empty()) {
      continue;
    } else {
      e.view = views[size_t(pick(int(views.size())))].name;
      if (op < 60) {
        e.kind = RecordedEdit::Kind::Import;
        e.image = pick(3);
      } else if (op < 92) {
        e.kind = RecordedEdit::Kind::Paint;
        e.brush = {Vec3(pick(2), pick(2), pick(2)), 1.0 + pick(6), 0.25 * pick(5),
                   0.25 + 0.25 * pick(4), pick(5) == 0};
        for (int n = 1 + pick(4); n > 0; --n)
          e.points.push_back({Vec2(pick(kWidth), pick(kHeight)), 0.25 + 0.25 * pick(4)});
      } else {
        e.kind = RecordedEdit::Kind::Remove;
      }
    }
    if (apply(*doc, e)) {
      done.push_back(e);
      undone.clear();
      ++counts[2 + int(e.kind)];
    }
  }
  std::printf(
      "%d steps: %d undos, %d redos, %d adds, %d imports, %d strokes, %d deletes; %zu "
      "edits survive\n",
      edits, counts[0], counts[1], counts[2], counts[3], counts[4], counts[5], done.size());
  EXPECT_GT(counts[4], edits / 10);  // the session really painted, imported and undid
  EXPECT_GT(counts[3], edits / 50);
  EXPECT_GT(counts[0], edits / 10);

  auto fresh = ProjectDocument::create(test::examplePath("fish.obj")).value();
  for (const RecordedEdit& e : done) ASSERT_TRUE(apply(*fresh, e)) << "a surviving edit failed";
  EXPECT_EQ(state(*doc), state(*fresh));
  EXPECT_EQ(doc->undoStack().index(), int(done.size()));
}

}  // namespace
}  // namespace aspect::editor
