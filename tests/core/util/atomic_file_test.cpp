#include "aspect/util/atomic_file.h"

#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

namespace aspect {
namespace {

namespace fs = std::filesystem;

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

size_t entriesIn(const fs::path& dir) {
  return size_t(std::distance(fs::directory_iterator(dir), fs::directory_iterator()));
}

struct AtomicFile : ::testing::Test {
  fs::path dir = fs::temp_directory_path() / ("aspect_atomic_" + std::to_string(::getpid()));
  void SetUp() override { fs::create_directories(dir); }
  void TearDown() override { fs::remove_all(dir); }
};

TEST_F(AtomicFile, WritesAndReplaces) {
  fs::path p = dir / "a.txt";
  ASSERT_TRUE(writeFileAtomically(p, "first").ok());
  EXPECT_EQ(slurp(p), "first");
  ASSERT_TRUE(writeFileAtomically(p, "second, longer").ok());
  EXPECT_EQ(slurp(p), "second, longer");
  EXPECT_EQ(entriesIn(dir), 1u);  // no temporaries left behind
}

TEST_F(AtomicFile, FailedWriteKeepsOldContentAndLeavesNoTemporary) {
  fs::path p = dir / "keep.txt";
  ASSERT_TRUE(writeFileAtomically(p, "precious").ok());
  Status s = replaceFileAtomically(p, [](const fs::path& temp) -> Status {
    std::ofstream(temp) << "half";
    return Error{"disk on fire"};
  });
  EXPECT_FALSE(s.ok());
  EXPECT_EQ(s.error().message, "disk on fire");
  EXPECT_EQ(slurp(p), "precious");
  EXPECT_EQ(entriesIn(dir), 1u);
}

TEST_F(AtomicFile, MissingDirectoryIsAnError) {
  Status s = writeFileAtomically(dir / "no" / "such" / "x.txt", "data");
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.error().message.find("x.txt"), std::string::npos);
}

// A folder in the file's place is named as such (it used to be "cannot write: Success"), and
// nothing is written beside or into it.
TEST_F(AtomicFile, FolderInPlaceOfTheFileIsRefusedSayingSo) {
  const fs::path folder = dir / "out.png";
  fs::create_directories(folder);
  bool called = false;
  Status s = replaceFileAtomically(folder, [&](const fs::path& temp) -> Status {
    called = true;
    std::ofstream(temp) << "data";
    return {};
  });
  ASSERT_FALSE(s.ok());
  EXPECT_EQ(s.error().message,
            folder.string() + ": cannot write: it is a folder (give a file name)");
  EXPECT_FALSE(called);
  EXPECT_EQ(entriesIn(dir), 1u);
  EXPECT_EQ(entriesIn(folder), 0u);
  EXPECT_FALSE(writeFileAtomically(folder, "data").ok());
}

}  // namespace
}  // namespace aspect
