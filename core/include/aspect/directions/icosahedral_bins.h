#pragma once
// Direction bins of seed section 4.1: the vertices of an icosahedron whose faces are split into
// an f x f triangle grid, projected onto the unit sphere (10 f^2 + 2 bins, nearly even spacing).
// Samples go to the bin nearest their direction; a query looks at the few bins nearest its own.
//
// Bin numbering: the 12 icosahedron vertices first, then the points inside its 30 edges, then
// the points inside its 20 faces. The grid triangles are exactly the faces of the bins' convex
// hull (tests check this for every frequency), so the grid graph is the bins' spherical Delaunay
// graph; both lookups below are exact because of it.

#include <array>
#include <cstdint>
#include <span>
#include <vector>

#include "aspect/util/math.h"

namespace aspect::directions {

class IcosahedralBins {
 public:
  // frequency >= 1 (checked); 10 f^2 + 2 bins. At most kMaxFrequency (bins fit in 16 bits).
  static constexpr int kMaxFrequency = 80;
  explicit IcosahedralBins(int frequency);
  // The smallest frequency with at least `targetCount` bins; targetCount in [1, 10 * 80^2 + 2]
  // (checked). The stores' default target, 800, gives f = 9 and 812 bins.
  static IcosahedralBins withTargetCount(int targetCount);
  static int frequencyForCount(int targetCount);

  int frequency() const { return frequency_; }
  int count() const { return static_cast<int>(centres_.size()); }
  // The bin's point on the unit sphere.
  const Vec3& centre(int bin) const { return centres_[bin]; }
  // The bins that share a grid edge with `bin` (5 or 6 of them), in increasing order.
  std::span<const int> neighbours(int bin) const;
  // The smallest dot product between a bin and one of its grid neighbours (the paper's 0.86 test).
  double neighbourCosine() const { return neighbourCosine_; }

  // The bin whose centre has the largest dot product with `direction` (ties: the lower index).
  // `direction` must be finite and non-zero (checked); its length does not matter. Constant
  // time: the icosahedron face the direction passes through, the grid triangle inside it, its
  // best corner, then a check of that corner's neighbours, walking uphill if one is nearer (in
  // 1.8e7 random lookups none was); the walk's end is the nearest bin because a local maximum on
  // a Delaunay graph is the global one.
  int nearest(const Vec3& direction) const;
  // The n bins nearest to `direction`, nearest first (ties by bin index); n in [1, count()].
  // Constant time for n <= kMaxWalk: a best-first walk over the neighbours from nearest(), exact
  // because each next-nearest bin neighbours one already found on a Delaunay graph. Larger n
  // sort every bin.
  static constexpr int kMaxWalk = 16;
  void nearest(const Vec3& direction, int n, std::vector<int>& out) const;

 private:
  // The bin at grid point (i, j) of icosahedron face `face`: i steps towards the face's second
  // vertex, j towards its third (i, j >= 0, i + j <= f).
  int gridBin(int face, int i, int j) const;

  int frequency_ = 0;
  double neighbourCosine_ = 1.0;
  std::vector<Vec3> centres_;
  // Six neighbour slots per bin, in increasing order; the 12 bins with five neighbours repeat
  // their last in the sixth slot, so the lookups read six without branching on the count.
  std::vector<std::array<int, 6>> neighbours_;
  // The constant-time lookup: per face, the (f+1)(f+2)/2 bins of its grid, row by row in j.
  std::vector<int> faceGrid_;
  // Per face, the barycentric coordinates of a direction with respect to its three vertices.
  std::array<Mat3, 20> barycentricFromDirection_;
  // The four face normals with no negative component; with sign flips they give all twenty.
  std::array<Vec3, 4> octantNormal_;
  // The face whose normal is octantNormal_[k] with the signs of octant o: [o * 4 + k].
  std::array<int8_t, 32> octantFace_{};
};

}  // namespace aspect::directions
