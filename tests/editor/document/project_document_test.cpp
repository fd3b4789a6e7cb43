#include "document/project_document.h"

#include <gtest/gtest.h>

#include <QSignalSpy>
#include <QUndoStack>

#include <nlohmann/json.hpp>

#include <unistd.h>
#include <filesystem>
#include <fstream>
#include <string>

#include "aspect/camera/camera.h"
#include "aspect/camera/image_alignment.h"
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
