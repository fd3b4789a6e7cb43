#include "aspect/directions/octahedral.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <string>
#include <vector>

namespace aspect::directions {
namespace {

// The bound the header promises.
constexpr double kMaxError = 1e-4;

double angle(const Vec3& a, const Vec3& b) {
  return std::atan2(a.cross(b).norm(), a.dot(b));
}

Vec3 randomDirection(std::mt19937_64& rng) {
  std::normal_distribution<double> N;
  for (;;) {
    const Vec3 v(N(rng), N(rng), N(rng));
    if (v.norm() > 1e-3) return v.normalized();
  }
}

// Directions the map treats specially: the axes (the octahedron's vertices, including the
// folded -z corner), tiny tilts off them, and points just either side of the seams (z = 0, where
// the lower half folds, and x = 0 or y = 0 below it, where the fold's signs change).
std::vector<Vec3> awkwardDirections(std::mt19937_64& rng) {
  std::vector<Vec3> out;
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  for (int axis = 0; axis < 3; ++axis)
    for (double sign : {-1.0, 1.0}) {
      const Vec3 a = sign * Vec3::Unit(axis);
      out.push_back(a);
      for (int e = 1; e <= 16; ++e)
        for (int s = 0; s < 50; ++s) {
          const Vec3 tilt(U(rng), U(rng), U(rng));
          out.push_back((a + std::pow(10.0, -e) * tilt).normalized());
        }
    }
  for (int s = 0; s < 20000; ++s) {
    const double eps = std::pow(10.0, -(s % 17)) * U(rng);
    Vec3 v(U(rng), U(rng), eps);  // z = 0 seam
    if (s % 3 == 1) v = Vec3(eps, U(rng), -std::abs(U(rng)));
    if (s % 3 == 2) v = Vec3(U(rng), eps, -std::abs(U(rng)));
    if (v.norm() > 1e-6) out.push_back(v.normalized());
  }
  return out;
}

TEST(Octahedral, AxesRoundTripExactly) {
  for (int axis = 0; axis < 3; ++axis)
    for (double sign : {-1.0, 1.0}) {
      const Vec3 a = sign * Vec3::Unit(axis);
      EXPECT_EQ(decodeOctahedral(encodeOctahedral(a)), a) << a.transpose();
    }
}

TEST(Octahedral, WorstAngularErrorIsBelowBound) {
  std::mt19937_64 rng(1);
  double worstRandom = 0.0, worstAwkward = 0.0, sum = 0.0;
  constexpr int kCount = 1000000;
  for (int s = 0; s < kCount; ++s) {
    const Vec3 d = randomDirection(rng);
    const double e = angle(d, decodeOctahedral(encodeOctahedral(d)));
    worstRandom = std::max(worstRandom, e);
    sum += e;
  }
  for (const Vec3& d : awkwardDirections(rng))
    worstAwkward = std::max(worstAwkward, angle(d, decodeOctahedral(encodeOctahedral(d))));
  EXPECT_LT(worstRandom, kMaxError);
  EXPECT_LT(worstAwkward, kMaxError);
  RecordProperty("worst_random_rad", std::to_string(worstRandom));
  RecordProperty("worst_awkward_rad", std::to_string(worstAwkward));
  RecordProperty("mean_rad", std::to_string(sum / kCount));
}

TEST(Octahedral, LengthDoesNotMatter) {
  std::mt19937_64 rng(2);
  for (int s = 0; s < 10000; ++s) {
    const Vec3 d = randomDirection(rng);
    for (double scale : {1e-300, 1e-8, 3.0, 1e8, 1e300})
      ASSERT_LT(angle(d, decodeOctahedral(encodeOctahedral(scale * d))), kMaxError);
  }
}

TEST(Octahedral, EncodeOfDecodeIsIdempotent) {
  std::mt19937_64 rng(3);
  for (int s = 0; s < 200000; ++s) {
    const uint32_t code = encodeOctahedral(randomDirection(rng));
    ASSERT_EQ(encodeOctahedral(decodeOctahedral(code)), code) << std::hex << code;
  }
  for (const Vec3& d : awkwardDirections(rng)) {
    const uint32_t code = encodeOctahedral(d);
    ASSERT_EQ(encodeOctahedral(decodeOctahedral(code)), code) << std::hex << code;
  }
}

// Every code decodes to a unit vector (no NaN), and codes that are not what the encoder makes
// (-32768, the mirrored halves of the folded square's edges) decode to the direction of the code
// the encoder makes for them.
TEST(Octahedral, EveryCodeDecodesToAUnitVector) {
  auto check = [](uint32_t code) {
    const Vec3 d = decodeOctahedral(code);
    ASSERT_TRUE(d.allFinite()) << std::hex << code;
    ASSERT_NEAR(d.norm(), 1.0, 1e-15) << std::hex << code;
    const uint32_t canonical = encodeOctahedral(d);
    ASSERT_EQ(encodeOctahedral(decodeOctahedral(canonical)), canonical) << std::hex << code;
    ASSERT_LT(angle(d, decodeOctahedral(canonical)), 1e-12) << std::hex << code;
  };
  // Whole rows and columns at the square's edges, its middle and its ends.
  for (uint32_t edge : {0x0000u, 0x0001u, 0xffffu, 0x7ffeu, 0x7fffu, 0x8000u, 0x8001u})
    for (uint32_t other = 0; other <= 0xffffu; ++other) {
      ASSERT_NO_FATAL_FAILURE(check(edge | other << 16));
      ASSERT_NO_FATAL_FAILURE(check(other | edge << 16));
    }
  // A stride through all 2^32 codes (the stride is odd, so low and high halves both vary).
  for (uint64_t code = 0; code <= 0xffffffffu; code += 1237)
    ASSERT_NO_FATAL_FAILURE(check(static_cast<uint32_t>(code)));
}

TEST(OctahedralDeathTest, ChecksArguments) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  EXPECT_DEATH((void)encodeOctahedral(Vec3::Zero()), "zero");
  EXPECT_DEATH((void)encodeOctahedral(Vec3(1, nan, 0)), "not finite");
  EXPECT_DEATH((void)encodeOctahedral(Vec3(inf, 0, 0)), "not finite");
}

}  // namespace
}  // namespace aspect::directions
