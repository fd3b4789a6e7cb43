#include "aspect/directions/icosahedral_bins.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <functional>
#include <limits>
#include <random>
#include <vector>

namespace aspect::directions {
namespace {

// Frequencies the lookups are checked at: the smallest, the stores' default (9, 812 bins), the
// paper's upper end (10, 1002 bins), and the largest.
constexpr std::array kFrequencies = {1, 2, 3, 9, 10, 25, 80};
// Dot products closer than this count as ties: rounding may order them either way.
constexpr double kTie = 1e-12;

Vec3 randomDirection(std::mt19937_64& rng) {
  std::normal_distribution<double> N;
  for (;;) {
    const Vec3 v(N(rng), N(rng), N(rng));
    if (v.norm() > 1e-3) return v.normalized();
  }
}

// Brute force over every bin.
class BruteForce {
 public:
  explicit BruteForce(const IcosahedralBins& bins) : bins_(bins) {}
  // The largest dot, the lowest index among equals.
  int nearest(const Vec3& d) const {
    int best = 0;
    double bestDot = bins_.centre(0).dot(d);
    for (int b = 1; b < bins_.count(); ++b) {
      const double t = bins_.centre(b).dot(d);
      if (t > bestDot) bestDot = t, best = b;
    }
    return best;
  }
  // The n largest dots, larger first, then lower index.
  std::vector<int> nearest(const Vec3& d, int n) const {
    std::vector<std::pair<double, int>> top;  // (-dot, bin), sorted
    for (int b = 0; b < bins_.count(); ++b) {
      const std::pair<double, int> e{-bins_.centre(b).dot(d), b};
      if (static_cast<int>(top.size()) == n && !(e < top.back())) continue;
      top.insert(std::upper_bound(top.begin(), top.end(), e), e);
      if (static_cast<int>(top.size()) > n) top.pop_back();
    }
    std::vector<int> out;
    for (const auto& e : top) out.push_back(e.second);
    return out;
  }

 private:
  const IcosahedralBins& bins_;
};

// `got` equals `want`, or is a different bin exactly as near (to rounding).
::testing::AssertionResult sameBin(const IcosahedralBins& bins, const Vec3& d, int got, int want) {
  if (got == want) return ::testing::AssertionSuccess();
  const double gap = bins.centre(want).dot(d) - bins.centre(got).dot(d);
  if (std::abs(gap) < kTie) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure()
         << "f = " << bins.frequency() << ", d = (" << d.transpose() << "): got bin " << got
         << ", brute force " << want << ", dot gap " << gap;
}

::testing::AssertionResult sameBins(const IcosahedralBins& bins, const Vec3& d,
                                    const std::vector<int>& got, const std::vector<int>& want) {
  if (got.size() != want.size())
    return ::testing::AssertionFailure() << got.size() << " bins, want " << want.size();
  for (size_t r = 0; r < got.size(); ++r) {
    // A tie may swap two places, so compare the dots place by place; no bin may come twice.
    const double gap = bins.centre(want[r]).dot(d) - bins.centre(got[r]).dot(d);
    if (got[r] != want[r] && std::abs(gap) >= kTie)
      return ::testing::AssertionFailure()
             << "f = " << bins.frequency() << ", n = " << got.size() << ", place " << r
             << ": got bin " << got[r] << ", brute force " << want[r] << ", dot gap " << gap;
  }
  std::vector<int> sorted = got;
  std::sort(sorted.begin(), sorted.end());
  if (std::adjacent_find(sorted.begin(), sorted.end()) != sorted.end())
    return ::testing::AssertionFailure() << "a bin appears twice";
  return ::testing::AssertionSuccess();
}

// The grid triangles: mutually neighbouring triples (the grid has no separating triangles),
// oriented counter-clockwise from outside.
std::vector<std::array<int, 3>> gridTriangles(const IcosahedralBins& bins) {
  std::vector<std::array<int, 3>> out;
  auto adjacent = [&](int p, int q) {
    auto nb = bins.neighbours(p);
    return std::binary_search(nb.begin(), nb.end(), q);
  };
  for (int a = 0; a < bins.count(); ++a)
    for (int b : bins.neighbours(a))
      for (int c : bins.neighbours(a))
        if (a < b && b < c && adjacent(b, c)) {
          const Vec3 &A = bins.centre(a), &B = bins.centre(b), &C = bins.centre(c);
          const bool outward = (B - A).cross(C - A).dot(A) > 0.0;
          out.push_back(outward ? std::array{a, b, c} : std::array{a, c, b});
        }
  return out;
}

TEST(IcosahedralBins, CountsCentresAndNeighbours) {
  double previousCos = 0.0;
  for (int f = 1; f <= IcosahedralBins::kMaxFrequency; ++f) {
    SCOPED_TRACE(f);
    const IcosahedralBins bins(f);
    ASSERT_EQ(bins.frequency(), f);
    ASSERT_EQ(bins.count(), 10 * f * f + 2);
    double minCos = 1.0;
    for (int b = 0; b < bins.count(); ++b) {
      ASSERT_NEAR(bins.centre(b).norm(), 1.0, 1e-15);
      ASSERT_EQ(bins.nearest(bins.centre(b)), b);  // so no two bins coincide
      const auto nb = bins.neighbours(b);
      ASSERT_EQ(nb.size(), b < 12 ? 5u : 6u) << "bin " << b;
      ASSERT_TRUE(std::adjacent_find(nb.begin(), nb.end(), std::greater_equal<>()) == nb.end());
      for (int q : nb) {
        ASSERT_NE(q, b);
        const auto back = bins.neighbours(q);
        ASSERT_TRUE(std::binary_search(back.begin(), back.end(), b)) << b << " - " << q;
        minCos = std::min(minCos, bins.centre(b).dot(bins.centre(q)));
      }
    }
    EXPECT_EQ(bins.neighbourCosine(), minCos);
    EXPECT_GT(minCos, previousCos);
    previousCos = minCos;
  }
}

TEST(IcosahedralBins, IcosahedronVerticesComeFirst) {
  const IcosahedralBins ico(1), bins(9);
  for (int b = 0; b < 12; ++b) EXPECT_EQ(bins.centre(b), ico.centre(b));
  // Neighbouring icosahedron vertices are at cos = 1 / sqrt(5).
  EXPECT_NEAR(ico.neighbourCosine(), 1.0 / std::sqrt(5.0), 1e-15);
}

TEST(IcosahedralBins, NeighbourCosine) {
  // The paper's 0.86 (bins within ~30 degrees of their neighbours) is met from f = 3 on.
  EXPECT_LT(IcosahedralBins(2).neighbourCosine(), 0.86);
  EXPECT_GT(IcosahedralBins(3).neighbourCosine(), 0.86);
  EXPECT_GT(IcosahedralBins(9).neighbourCosine(), 0.98);
}

TEST(IcosahedralBins, FrequencyForCount) {
  EXPECT_EQ(IcosahedralBins::frequencyForCount(1), 1);
  EXPECT_EQ(IcosahedralBins::frequencyForCount(12), 1);
  EXPECT_EQ(IcosahedralBins::frequencyForCount(13), 2);
  EXPECT_EQ(IcosahedralBins::frequencyForCount(800), 9);
  EXPECT_EQ(IcosahedralBins::frequencyForCount(812), 9);
  EXPECT_EQ(IcosahedralBins::frequencyForCount(813), 10);
  EXPECT_EQ(IcosahedralBins::frequencyForCount(1000), 10);
  EXPECT_EQ(IcosahedralBins::frequencyForCount(64002), 80);
  for (int target = 1; target <= 64002; target += 97) {
    const int f = IcosahedralBins::frequencyForCount(target);
    EXPECT_GE(10 * f * f + 2, target);
    if (f > 1) {
      EXPECT_LT(10 * (f - 1) * (f - 1) + 2, target);
    }
  }
  const IcosahedralBins bins = IcosahedralBins::withTargetCount(800);
  EXPECT_EQ(bins.frequency(), 9);
  EXPECT_EQ(bins.count(), 812);
}

// Both lookups are exact only because the grid triangles are the faces of the bins' convex hull
// (their spherical Delaunay triangulation). Strict local convexity at every edge of a closed
// star-shaped surface makes it convex; for small frequencies the global property is checked too.
TEST(IcosahedralBins, GridIsTheConvexHull) {
  double worst = std::numeric_limits<double>::infinity();
  for (int f = 1; f <= IcosahedralBins::kMaxFrequency; ++f) {
    SCOPED_TRACE(f);
    const IcosahedralBins bins(f);
    const auto triangles = gridTriangles(bins);
    ASSERT_EQ(static_cast<int>(triangles.size()), 20 * f * f);  // Euler: F = 2 V - 4
    for (const auto& t : triangles) {
      const Vec3 &A = bins.centre(t[0]), &B = bins.centre(t[1]), &C = bins.centre(t[2]);
      const Vec3 n = (B - A).cross(C - A).normalized();
      const double edge2 =
          std::max({(B - A).squaredNorm(), (C - B).squaredNorm(), (A - C).squaredNorm()});
      auto below = [&](int q) {
        if (q == t[0] || q == t[1] || q == t[2]) return true;
        // Depth under the plane, relative to the depth of a neighbour (~ edge^2 / 2).
        const double depth = n.dot(A - bins.centre(q)) / edge2;
        worst = std::min(worst, depth);
        return depth > 1e-3;
      };
      for (int v : t)
        for (int q : bins.neighbours(v)) ASSERT_TRUE(below(q)) << "bin " << q;
      if (f <= 10) {
        for (int q = 0; q < bins.count(); ++q) ASSERT_TRUE(below(q)) << "bin " << q;
      }
    }
  }
  RecordProperty("worst_relative_depth", std::to_string(worst));
}

// The lookups against brute force, one test per frequency (so they run in parallel under ctest).
class IcosahedralBinsAt : public ::testing::TestWithParam<int> {
 protected:
  const IcosahedralBins bins{GetParam()};
  const BruteForce brute{bins};
  std::mt19937_64 rng{static_cast<uint64_t>(GetParam())};
};

INSTANTIATE_TEST_SUITE_P(Frequencies, IcosahedralBinsAt, ::testing::ValuesIn(kFrequencies));

TEST_P(IcosahedralBinsAt, NearestMatchesBruteForceAtRandomDirections) {
  for (int s = 0; s < 100000; ++s) {
    const Vec3 d = randomDirection(rng);
    ASSERT_TRUE(sameBin(bins, d, bins.nearest(d), brute.nearest(d)));
  }
}

// Directions where rounding or the projection's distortion would show: bin centres, the
// icosahedron's vertices and edges, grid edge midpoints (ties between two bins), grid triangle
// circumcentres (farthest from every bin, ties between three), the coordinate axes and planes
// (the face lookup's sign folds), and tiny and huge vectors.
TEST_P(IcosahedralBinsAt, NearestMatchesBruteForceAtSpecialDirections) {
  std::uniform_real_distribution<double> U(0.0, 1.0);
  auto check = [&](const Vec3& d) { return sameBin(bins, d, bins.nearest(d), brute.nearest(d)); };
  for (int b = 0; b < bins.count(); ++b) ASSERT_EQ(bins.nearest(bins.centre(b)), b);
  for (int b = 0; b < 12; ++b) {
    ASSERT_TRUE(check(bins.centre(b)));
    ASSERT_TRUE(check(-bins.centre(b)));
    for (int q = 0; q < 12; ++q) {
      const Vec3 &A = bins.centre(b), &B = bins.centre(q);
      if (q <= b || A.dot(B) < 0.4) continue;  // neighbouring vertices only
      for (int k = 0; k <= 200; ++k) ASSERT_TRUE(check(((200 - k) * A + k * B).normalized()));
      for (int k = 0; k < 100; ++k) {
        const Vec3 onEdge = (A + U(rng) * (B - A)).normalized();
        const Vec3 off = A.cross(B).normalized() * std::ldexp(U(rng) - 0.5, -20 - k % 30);
        ASSERT_TRUE(check((onEdge + off).normalized()));
      }
    }
  }
  // Grid triangles are sampled on large frequencies only in part (brute force is O(count)). The
  // n nearest are checked here too: these are the directions with the most ties.
  const auto triangles = gridTriangles(bins);
  const size_t step = std::max<size_t>(1, triangles.size() / 2000);
  std::vector<int> got;
  for (size_t i = 0; i < triangles.size(); i += step) {
    const auto& t = triangles[i];
    const Vec3 &A = bins.centre(t[0]), &B = bins.centre(t[1]), &C = bins.centre(t[2]);
    for (const Vec3& d : {(B - A).cross(C - A).normalized(), (A + B).normalized(),
                          (B + C).normalized(), (C + A).normalized(), (A + B + C).normalized()}) {
      ASSERT_TRUE(check(d));
      const std::vector<int> all = brute.nearest(d, 7);
      for (int n = 2; n <= 7; ++n) {
        bins.nearest(d, n, got);
        ASSERT_TRUE(sameBins(bins, d, got, std::vector<int>(all.begin(), all.begin() + n)));
      }
    }
  }
  for (int axis = 0; axis < 3; ++axis)
    for (double sign : {-1.0, 1.0}) ASSERT_TRUE(check(sign * Vec3::Unit(axis)));
  for (int s = 0; s < 2000; ++s) {
    Vec3 d = randomDirection(rng);
    d[s % 3] = s % 2 ? 0.0 : -0.0;
    ASSERT_TRUE(check(d.normalized()));
  }
  for (int s = 0; s < 200; ++s) {
    const Vec3 d = randomDirection(rng);
    for (double scale : {1e-300, 1e-120, 1e120, 1e300})
      ASSERT_TRUE(sameBin(bins, d, bins.nearest(scale * d), brute.nearest(d)));
  }
}

TEST_P(IcosahedralBinsAt, NNearestMatchesBruteForce) {
  std::vector<int> got;
  const int most = std::min(bins.count(), IcosahedralBins::kMaxWalk + 1);
  for (int s = 0; s < 10000; ++s) {
    const Vec3 d = randomDirection(rng);
    const std::vector<int> all = brute.nearest(d, most);
    // n = 1 .. 7 at every direction; up to the walk's limit and just past it at some.
    const int last = s % 5 == 0 ? most : std::min(7, most);
    for (int n = 1; n <= last; ++n) {
      bins.nearest(d, n, got);
      ASSERT_TRUE(sameBins(bins, d, got, std::vector<int>(all.begin(), all.begin() + n)));
    }
  }
}

TEST(IcosahedralBins, NNearestCanReturnEveryBin) {
  const IcosahedralBins bins(2);
  const BruteForce brute(bins);
  std::mt19937_64 rng(4);
  std::vector<int> got;
  for (int s = 0; s < 100; ++s) {
    const Vec3 d = randomDirection(rng);
    for (int n : {IcosahedralBins::kMaxWalk, bins.count()}) {
      bins.nearest(d, n, got);
      ASSERT_TRUE(sameBins(bins, d, got, brute.nearest(d, n)));
    }
  }
  // At a bin's centre the first is the bin itself and the next are its neighbours.
  bins.nearest(bins.centre(20), 7, got);
  EXPECT_EQ(got[0], 20);
  std::vector<int> ring(got.begin() + 1, got.end());
  std::sort(ring.begin(), ring.end());
  EXPECT_EQ(ring, std::vector<int>(bins.neighbours(20).begin(), bins.neighbours(20).end()));
}

TEST(IcosahedralBinsDeathTest, ChecksArguments) {
  EXPECT_DEATH(IcosahedralBins(0), "frequency");
  EXPECT_DEATH(IcosahedralBins(IcosahedralBins::kMaxFrequency + 1), "frequency");
  EXPECT_DEATH((void)IcosahedralBins::frequencyForCount(0), "targetCount");
  EXPECT_DEATH((void)IcosahedralBins::frequencyForCount(64003), "targetCount");
  const IcosahedralBins bins(3);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  EXPECT_DEATH((void)bins.nearest(Vec3::Zero()), "zero");
  EXPECT_DEATH((void)bins.nearest(Vec3(nan, 0, 1)), "not finite");
  EXPECT_DEATH((void)bins.nearest(Vec3(0, inf, 1)), "not finite");
  std::vector<int> out;
  EXPECT_DEATH(bins.nearest(Vec3::UnitX(), 0, out), "n");
  EXPECT_DEATH(bins.nearest(Vec3::UnitX(), bins.count() + 1, out), "n");
  EXPECT_DEATH(bins.nearest(Vec3::Zero(), 3, out), "zero");
}

}  // namespace
}  // namespace aspect::directions
