#include "aspect/util/input_file.h"

#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <fstream>

namespace aspect {
namespace {

namespace fs = std::filesystem;

struct InputFile : ::testing::Test {
  fs::path dir = fs::temp_directory_path() / ("aspect_input_" + std::to_string(::getpid()));
  void SetUp() override { fs::create_directories(dir); }
  void TearDown() override { fs::remove_all(dir); }
  fs::path write(const std::string& name, const std::string& bytes) {
    const fs::path p = dir / name;
    std::ofstream(p, std::ios::binary) << bytes;
    return p;
  }
};

constexpr InputLimit kTiny{10, "a test file"};

TEST_F(InputFile, ReadsRegularFilesWithinTheLimit) {
  const fs::path p = write("ten", "0123456789");
  auto text = readInputFile(p, kTiny);
  ASSERT_TRUE(text.ok()) << text.error().message;
  EXPECT_EQ(*text, "0123456789");
  auto size = checkInputFile(p, kTiny);
  ASSERT_TRUE(size.ok());
  EXPECT_EQ(*size, 10u);
  auto empty = readInputFile(write("empty", ""), kTiny);
  ASSERT_TRUE(empty.ok());
  EXPECT_EQ(*empty, "");
}

TEST_F(InputFile, RefusesFilesPastTheLimitNamingIt) {
  const fs::path p = write("eleven", "0123456789a");
  const std::string expected =
      p.string() + ": too large (11 bytes); a test file may have at most 10 bytes";
  auto text = readInputFile(p, kTiny);
  ASSERT_FALSE(text.ok());
  EXPECT_EQ(text.error().message, expected);
  auto size = checkInputFile(p, kTiny);
  ASSERT_FALSE(size.ok());
  EXPECT_EQ(size.error().message, expected);
}

// Files in /proc say they are empty; the limit still holds while they are read.
TEST_F(InputFile, FilesThatUnderstateTheirSizeStopAtTheLimit) {
  auto text = readInputFile("/proc/self/maps", kTiny);
  ASSERT_FALSE(text.ok());
  EXPECT_EQ(text.error().message,
            "/proc/self/maps: too large (more than 10 bytes); a test file "
            "may have at most 10 bytes");
  auto whole = readInputFile("/proc/self/maps", kCameraFileLimit);
  ASSERT_TRUE(whole.ok()) << whole.error().message;
  EXPECT_GT(whole->size(), 10u);
}

// /dev/zero never ends and a FIFO without a writer would block: both are refused at once.
TEST_F(InputFile, RefusesDevicesFifosAndDirectories) {
  auto zero = readInputFile("/dev/zero", kMeshFileLimit);
  ASSERT_FALSE(zero.ok());
  EXPECT_EQ(zero.error().message, "/dev/zero: is a device, not a mesh file");
  const fs::path fifo = dir / "fifo";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  auto pipe = readInputFile(fifo, kCameraFileLimit);
  ASSERT_FALSE(pipe.ok());
  EXPECT_EQ(pipe.error().message, fifo.string() + ": is a FIFO (pipe), not a camera file");
  auto folder = checkInputFile(dir, kImageFileLimit);
  ASSERT_FALSE(folder.ok());
  EXPECT_EQ(folder.error().message, dir.string() + ": is a directory, not an image file");
  auto missing = readInputFile(dir / "none", kTiny);
  ASSERT_FALSE(missing.ok());
  EXPECT_EQ(missing.error().message,
            (dir / "none").string() + ": cannot open the file (No such file or directory)");
}

TEST(ByteSizeText, NamesSizesInBinaryUnits) {
  EXPECT_EQ(byteSizeText(1), "1 byte");
  EXPECT_EQ(byteSizeText(1023), "1023 bytes");
  EXPECT_EQ(byteSizeText(kMiB), "1 MiB");
  EXPECT_EQ(byteSizeText(3 * kMiB / 2), "1.5 MiB");
  EXPECT_EQ(byteSizeText(2 * kGiB), "2 GiB");
}

}  // namespace
}  // namespace aspect
