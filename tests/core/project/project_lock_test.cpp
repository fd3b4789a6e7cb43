#include "aspect/project/project_lock.h"

#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <csignal>
#include <fstream>
#include <future>
#include <sstream>
#include <string>
#include <thread>

#include "aspect/project/project.h"

namespace aspect::project {
namespace {

namespace fs = std::filesystem;
using std::chrono::milliseconds;
using Mode = ProjectLock::Mode;

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

class ProjectLockTest : public ::testing::Test {
 protected:
  fs::path dir, manifest, sidecars;

  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir = fs::temp_directory_path() /
          ("aspect_project_lock_" + std::to_string(::getpid()) + "_" + info->name());
    fs::remove_all(dir);
    fs::create_directories(dir);
    manifest = dir / "p.aspect";
    sidecars = dir / "p.aspect.d";
  }
  void TearDown() override { fs::remove_all(dir); }

  // A project on disk as far as the lock cares: a manifest beside its folder.
  void makeProject() {
    fs::create_directory(sidecars);
    std::ofstream(manifest) << "{}";
  }
  Expected<ProjectLock> take(Mode mode, milliseconds wait = milliseconds(0),
                             const std::string& holder = "test") {
    return ProjectLock::acquire(manifest, mode, wait, holder);
  }
};

TEST_F(ProjectLockTest, OneWriterAtATimeAndTheRefusalNamesIt) {
  makeProject();
  auto first = take(Mode::Exclusive, milliseconds(0), "aspect add-view");
  ASSERT_TRUE(first.ok()) << first.error().message;
  EXPECT_TRUE(first->held());
  EXPECT_EQ(lockFilePath(manifest), sidecars / ".lock");
  EXPECT_EQ(slurp(sidecars / ".lock"), std::to_string(::getpid()) + " aspect add-view\n");

  auto second = take(Mode::Exclusive);
  ASSERT_FALSE(second.ok());
  EXPECT_EQ(second.error().message, manifest.string() + ": in use by process " +
                                        std::to_string(::getpid()) + " (aspect add-view)");
  auto waited = take(Mode::Exclusive, milliseconds(30));
  ASSERT_FALSE(waited.ok());
  EXPECT_NE(waited.error().message.find("; gave up after 0.03 s"), std::string::npos)
      << waited.error().message;
  auto reader = take(Mode::Shared);
  EXPECT_FALSE(reader.ok());  // a save may be removing files the reader needs
}

TEST_F(ProjectLockTest, ReleasingEmptiesTheHolderLineAndFreesTheLock) {
  makeProject();
  {
    auto writer = take(Mode::Exclusive);
    ASSERT_TRUE(writer.ok()) << writer.error().message;
  }
  EXPECT_EQ(slurp(sidecars / ".lock"), "");
  auto again = take(Mode::Exclusive);
  EXPECT_TRUE(again.ok()) << again.error().message;
}

TEST_F(ProjectLockTest, ReadersShareAndKeepWritersOut) {
  makeProject();
  auto a = take(Mode::Shared);
  auto b = take(Mode::Shared);
  ASSERT_TRUE(a.ok()) << a.error().message;
  ASSERT_TRUE(b.ok()) << b.error().message;
  EXPECT_TRUE(a->held() && b->held());
  auto writer = take(Mode::Exclusive);
  ASSERT_FALSE(writer.ok());
  EXPECT_EQ(writer.error().message, manifest.string() + ": in use by another program");
}

TEST_F(ProjectLockTest, AWaitingWriterGetsTheLockWhenTheHolderLetsGo) {
  makeProject();
  auto holder = take(Mode::Exclusive);
  ASSERT_TRUE(holder.ok());
  auto waiter =
      std::async(std::launch::async, [&] { return take(Mode::Exclusive, milliseconds(60000)); });
  std::this_thread::sleep_for(milliseconds(100));
  { ProjectLock released = std::move(holder).value(); }
  auto got = waiter.get();
  EXPECT_TRUE(got.ok()) << got.error().message;
}

TEST_F(ProjectLockTest, AKilledHolderLeavesNoStaleLock) {
  makeProject();
  int ready[2];
  ASSERT_EQ(::pipe(ready), 0);
  const pid_t child = ::fork();
  ASSERT_GE(child, 0);
  if (child == 0) {  // takes the lock, says so, and waits to be killed
    auto lock = take(Mode::Exclusive, milliseconds(0), "child");
    const char byte = lock.ok() ? 'y' : 'n';
    (void)!::write(ready[1], &byte, 1);
    if (!lock.ok()) ::_exit(1);
    ::pause();
    ::_exit(0);
  }
  char byte = 0;
  ASSERT_EQ(::read(ready[0], &byte, 1), 1);
  ::close(ready[0]);
  ::close(ready[1]);
  ASSERT_EQ(byte, 'y');
  auto busy = take(Mode::Exclusive);
  ASSERT_FALSE(busy.ok());
  EXPECT_NE(busy.error().message.find("process " + std::to_string(child) + " (child)"),
            std::string::npos)
      << busy.error().message;

  ::kill(child, SIGKILL);
  int status = 0;
  ASSERT_EQ(::waitpid(child, &status, 0), child);
  auto free = take(Mode::Exclusive);
  EXPECT_TRUE(free.ok()) << free.error().message;
  // The killed holder's line is left; a refusal would not name a dead process.
}

TEST_F(ProjectLockTest, ADeadHoldersLineIsNotTakenForTheHolder) {
  makeProject();
  auto reader = take(Mode::Shared);
  ASSERT_TRUE(reader.ok());
  // What a writer killed mid-save leaves: its line, with a process id no process has.
  std::ofstream(sidecars / ".lock") << "2147483646 aspect add-view\n";
  auto writer = take(Mode::Exclusive);
  ASSERT_FALSE(writer.ok());
  EXPECT_EQ(writer.error().message, manifest.string() + ": in use by another program");
}

TEST_F(ProjectLockTest, AWriterOfANewProjectMakesTheFolderAndRemovesItIfNothingWasSaved) {
  {
    auto lock = take(Mode::Exclusive);
    ASSERT_TRUE(lock.ok()) << lock.error().message;
    EXPECT_TRUE(fs::is_regular_file(sidecars / ".lock"));
  }
  EXPECT_FALSE(fs::exists(sidecars));  // a failed `new` leaves nothing
  {
    auto lock = take(Mode::Exclusive);
    ASSERT_TRUE(lock.ok());
    std::ofstream(manifest) << "{}";  // this time the save happened
  }
  EXPECT_TRUE(fs::is_regular_file(sidecars / ".lock"));
}

TEST_F(ProjectLockTest, AWaiterWhoseLockFileWasRemovedLocksTheNewOne) {
  // The first writer of a new project fails and removes the folder while a second waits on the
  // file it opened; the second must end up holding the lock of the file now at the path.
  auto first = take(Mode::Exclusive);
  ASSERT_TRUE(first.ok());
  auto second =
      std::async(std::launch::async, [&] { return take(Mode::Exclusive, milliseconds(60000)); });
  std::this_thread::sleep_for(milliseconds(100));
  { ProjectLock released = std::move(first).value(); }
  auto got = second.get();
  ASSERT_TRUE(got.ok()) << got.error().message;
  EXPECT_TRUE(fs::is_regular_file(sidecars / ".lock"));
  EXPECT_FALSE(take(Mode::Exclusive).ok());  // held: the file at the path is the locked one
}

TEST_F(ProjectLockTest, ASymlinkedManifestIsLockedAsItsTarget) {
  fs::create_directory(dir / "real");
  const fs::path target = dir / "real" / "p.aspect";
  std::ofstream(target) << "{}";
  fs::create_directory(dir / "real" / "p.aspect.d");
  fs::create_symlink(target, manifest);
  EXPECT_EQ(lockFilePath(manifest), dir / "real" / "p.aspect.d" / ".lock");
  auto viaLink = take(Mode::Exclusive);
  ASSERT_TRUE(viaLink.ok()) << viaLink.error().message;
  EXPECT_FALSE(ProjectLock::acquire(target, Mode::Shared, milliseconds(0)).ok());
  EXPECT_FALSE(fs::exists(sidecars));
}

TEST_F(ProjectLockTest, AReaderWithoutAFolderGoesOnUnlockedAndCreatesNothing) {
  auto reader = take(Mode::Shared);
  ASSERT_TRUE(reader.ok()) << reader.error().message;
  EXPECT_FALSE(reader->held());
  EXPECT_FALSE(fs::exists(sidecars));
}

TEST_F(ProjectLockTest, AWriterRefusesAFolderThatIsAFileOrCannotBeMade) {
  std::ofstream(sidecars) << "not a folder";
  auto lock = take(Mode::Exclusive);
  ASSERT_FALSE(lock.ok());
  EXPECT_EQ(lock.error().message, manifest.string() + ": cannot lock the project: " +
                                      sidecars.string() + ": exists and is not a folder");
  const fs::path nowhere = dir / "missing" / "p.aspect";
  auto missing = ProjectLock::acquire(nowhere, Mode::Exclusive, milliseconds(0));
  ASSERT_FALSE(missing.ok());
  EXPECT_EQ(missing.error().message.rfind(nowhere.string() + ": cannot lock the project: " +
                                              nowhere.string() + ".d: cannot create the folder",
                                          0),
            0u)
      << missing.error().message;
}

}  // namespace
}  // namespace aspect::project
