// Tests for core/src/util/memory.cpp.
#include "aspect/util/memory.h"

#include <gtest/gtest.h>
#include <sys/resource.h>
#include <unistd.h>

#include <fstream>

namespace aspect {
namespace {

TEST(Memory, FormatsBytesInDecimalUnits) {
  EXPECT_EQ(formatBytes(512), "512 bytes");
  EXPECT_EQ(formatBytes(1.3e9), "1.3 GB");
  EXPECT_EQ(formatBytes(496e6), "496 MB");
  EXPECT_EQ(formatBytes(135e9), "135 GB");
  EXPECT_EQ(formatBytes(64e9), "64 GB");
  EXPECT_EQ(formatBytes(999.7e6), "1.0 GB");
  EXPECT_EQ(formatBytes(9.97e6), "10 MB");
}

size_t mappedBytes() {
  std::ifstream statm("/proc/self/statm");
  size_t pages = 0;
  statm >> pages;
  return pages * size_t(::sysconf(_SC_PAGESIZE));
}

// An address-space limit caps what the process can still allocate, below what the system has.
TEST(Memory, AllocatableBytesFollowTheAddressSpaceLimit) {
  EXPECT_GT(allocatableBytes(), size_t(0));
  rlimit saved{};
  ASSERT_EQ(::getrlimit(RLIMIT_AS, &saved), 0);
  if (saved.rlim_cur != RLIM_INFINITY) GTEST_SKIP() << "already limited";
  constexpr size_t kRoom = size_t(256) << 20;
  if (allocatableBytes() < kRoom) GTEST_SKIP() << "less than the room asked for is free";
  rlimit tight = saved;
  tight.rlim_cur = rlim_t(mappedBytes() + kRoom);
  ASSERT_EQ(::setrlimit(RLIMIT_AS, &tight), 0);
  const size_t capped = allocatableBytes();
  ASSERT_EQ(::setrlimit(RLIMIT_AS, &saved), 0);
  EXPECT_LE(capped, kRoom);
  EXPECT_GT(capped, kRoom / 2);
}

}  // namespace
}  // namespace aspect
