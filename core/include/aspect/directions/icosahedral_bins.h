#pragma once
// Direction bins of seed section 4.1: the vertices of an icosahedron whose faces are split into
// an f x f triangle grid, projected onto the unit sphere (10 f^2 + 2 bins, nearly even spacing).
// Samples go to the bin nearest their direction; a query looks at the few bins nearest its own.

#include <span>
#include <vector>

#include "aspect/util/math.h"

namespace aspect::directions {

class IcosahedralBins {
 public:
  // frequency >= 1 (checked); 10 f^2 + 2 bins. At most kMaxFrequency (bins fit in 16 bits).
  static constexpr int kMaxFrequency = 80;
  explicit IcosahedralBins(int frequency);
  // The smallest frequency with at least `targetCount` bins (the default target, 900, gives
  // f = 10 and 1002 bins... see frequencyForCount).
  static IcosahedralBins withTargetCount(int targetCount);
  static int frequencyForCount(int targetCount);

  int frequency() const { return frequency_; }
  int count() const { return static_cast<int>(centres_.size()); }
  // The bin's point on the unit sphere.
  const Vec3& centre(int bin) const { return centres_[bin]; }
  // The bins that share a grid edge with `bin` (5 or 6 of them).
  std::span<const int> neighbours(int bin) const;
  // The smallest dot product between a bin and one of its grid neighbours (the paper's 0.86 test).
  double neighbourCosine() const { return neighbourCosine_; }

  // The bin whose centre is nearest to `direction` (unit length, checked finite), in constant
  // time: the icosahedron face the direction passes through, then the grid cell inside it.
  int nearest(const Vec3& direction) const;
  // The n bins nearest to `direction`, nearest first (ties by bin index); n in [1, count()].
  // Constant time for small n: a walk over the neighbour rings around nearest().
  void nearest(const Vec3& direction, int n, std::vector<int>& out) const;

 private:
  int frequency_ = 0;
  double neighbourCosine_ = 1.0;
  std::vector<Vec3> centres_;
  std::vector<int> neighbourStart_, neighbourList_;  // CSR adjacency
  // Whatever the constant-time lookup needs (filled by the constructor).
  std::vector<int> faceGrid_;
};

}  // namespace aspect::directions
