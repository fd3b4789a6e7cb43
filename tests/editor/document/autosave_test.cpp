#include "document/autosave.h"

#include <gtest/gtest.h>

#include <csignal>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <sys/wait.h>
#include <unistd.h>

#include "document/image_import.h"
#include "test_meshes.h"

namespace aspect::editor {
namespace {

namespace fs = std::filesystem;

camera::Camera fishCamera(const std::string& view) {
  return camera::Camera::load(test::examplePath("fish-views/" + view + ".camera.json")).value();
}

// What the project holds, in order: equal for equal projects.
std::string describe(const project::Project& p) {
  std::string text = "k" + std::to_string(p.settings().samplesPerDirection) + ";";
  for (const project::View& v : p.views())
    text += v.name + "#" + std::to_string(v.source) + " " + std::to_string(v.samples.size()) + ";";
  return text;
}

// The edits both the killed child and the expectation make: a saved project, then two views and
// an import that no save holds.
void unsavedEdits(ProjectDocument& doc) {
  ASSERT_TRUE(doc.addView("left", fishCamera("left")).ok());
  auto imported = importImage(doc.workspace(), *doc.project().findView("left"),
                              test::examplePath("fish-views/left.png"));
  ASSERT_TRUE(imported.ok()) << imported.error().message;
  ASSERT_TRUE(doc.setViewImage("left", std::move(imported->image), "import").ok());
  ASSERT_TRUE(doc.addView("top", fishCamera("top")).ok());
  project::Settings s = doc.project().settings();
  s.samplesPerDirection = 5;
  ASSERT_TRUE(doc.setSettings(s).ok());
}

class AutosaveTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir = fs::temp_directory_path() /
          ("aspect-autosave-test-" + std::to_string(::getpid()) + "-" +
           ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir);
    fs::create_directories(dir / "autosave");
    auto doc = ProjectDocument::create(test::examplePath("fish.obj")).value();
    ASSERT_TRUE(doc->saveAs(dir / "fish.aspect").ok());
  }
  void TearDown() override { fs::remove_all(dir); }
  fs::path dir;
};

// The child of KilledEditorsChangesAreRecovered: edits, autosaves, and is killed with SIGKILL.
TEST(AutosaveChild, EditsAutosavesAndIsKilled) {
  const char* folder = std::getenv("ASPECT_AUTOSAVE_CHILD_DIR");
  if (!folder) GTEST_SKIP() << "run by AutosaveTest.KilledEditorsChangesAreRecovered";
  const fs::path dir = folder;
  auto doc = ProjectDocument::open(dir / "fish.aspect").value();
  Autosaver autosaver(*doc, dir / "autosave", 3600);
  unsavedEdits(*doc);
  ASSERT_TRUE(autosaver.saveNow().ok());
  // An edit after the autosave: lost, as anything newer than the interval may be.
  ASSERT_TRUE(doc->addView("right", fishCamera("right")).ok());
  ::kill(::getpid(), SIGKILL);
}

TEST_F(AutosaveTest, KilledEditorsChangesAreRecovered) {
  const pid_t child = ::fork();
  if (child == 0) {
    ::setenv("ASPECT_AUTOSAVE_CHILD_DIR", dir.c_str(), 1);
    const std::string filter = "--gtest_filter=AutosaveChild.EditsAutosavesAndIsKilled";
    ::execl("/proc/self/exe", "autosave-child", filter.c_str(), static_cast<char*>(nullptr));
    ::_exit(127);
  }
  int status = 0;
  ASSERT_EQ(::waitpid(child, &status, 0), child);
  ASSERT_TRUE(WIFSIGNALED(status) && WTERMSIG(status) == SIGKILL) << "status " << status;

  // The project on disk is as saved: no views.
  EXPECT_TRUE(project::Project::load(dir / "fish.aspect").value().views().empty());
  std::vector<OrphanedAutosave> orphans = findOrphanedAutosaves(dir / "autosave");
  ASSERT_EQ(orphans.size(), 1u);
  EXPECT_EQ(orphans[0].autosave.original, fs::absolute(dir / "fish.aspect"));
  // Locked while this process holds it: a second editor does not offer it too.
  EXPECT_TRUE(findOrphanedAutosaves(dir / "autosave").empty());

  auto expected = ProjectDocument::create(test::examplePath("fish.obj")).value();
  unsavedEdits(*expected);
  auto recovered =
      ProjectDocument::recover(orphans[0].autosave.manifest, orphans[0].autosave.original);
  ASSERT_TRUE(recovered.ok()) << recovered.error().message;
  EXPECT_EQ(describe((*recovered)->project()), describe(expected->project()));
  EXPECT_TRUE((*recovered)->isModified());
  EXPECT_EQ((*recovered)->path(), fs::absolute(dir / "fish.aspect"));

  // Saved, the recovered changes are the project's and the old autosave goes.
  {
    Autosaver autosaver(**recovered, dir / "autosave", 3600);
    const fs::path old = orphans[0].autosave.folder;
    autosaver.adopt(std::move(orphans[0]));
    ASSERT_TRUE((*recovered)->save().ok());
    EXPECT_FALSE((*recovered)->isModified());
    EXPECT_FALSE(fs::exists(old));
  }
  recovered->reset();
  EXPECT_EQ(describe(project::Project::load(dir / "fish.aspect").value()),
            describe(expected->project()));
  EXPECT_TRUE(findOrphanedAutosaves(dir / "autosave").empty());
}

TEST_F(AutosaveTest, NothingIsAutosavedWithoutChangesAndACleanCloseLeavesNothing) {
  auto doc = ProjectDocument::open(dir / "fish.aspect").value();
  fs::path folder;
  {
    Autosaver autosaver(*doc, dir / "autosave", 3600);
    folder = autosaver.folder();
    ASSERT_TRUE(autosaver.saveNow().ok());
    EXPECT_FALSE(fs::exists(folder / "autosave.aspect"));  // nothing to save
    ASSERT_TRUE(doc->addView("left", fishCamera("left")).ok());
    ASSERT_TRUE(autosaver.saveNow().ok());
    EXPECT_TRUE(fs::exists(folder / "autosave.aspect"));
    // A save empties it: the project holds everything.
    ASSERT_TRUE(doc->save().ok());
    EXPECT_FALSE(fs::exists(folder / "autosave.aspect"));
    ASSERT_TRUE(doc->addView("top", fishCamera("top")).ok());
    ASSERT_TRUE(autosaver.saveNow().ok());
    EXPECT_TRUE(fs::exists(folder / "autosave.aspect"));
  }
  // Closed normally (the window asked about the changes): the folder is gone.
  EXPECT_FALSE(fs::exists(folder));
  EXPECT_TRUE(findOrphanedAutosaves(dir / "autosave").empty());
}

TEST_F(AutosaveTest, ALiveSessionsAutosaveIsNotOfferedAndANewProjectHasNoOriginal) {
  auto doc = ProjectDocument::create(test::examplePath("fish.obj")).value();
  Autosaver autosaver(*doc, dir / "autosave", 3600);
  ASSERT_TRUE(doc->addView("left", fishCamera("left")).ok());
  ASSERT_TRUE(autosaver.saveNow().ok());
  // Its lock is held (a second lock in this process is refused as another's would be).
  EXPECT_TRUE(findOrphanedAutosaves(dir / "autosave").empty());
  std::ifstream note(autosaver.folder() / "autosave.json");
  std::stringstream text;
  text << note.rdbuf();
  EXPECT_NE(text.str().find("\"original\": \"\""), std::string::npos) << text.str();
}

}  // namespace
}  // namespace aspect::editor
