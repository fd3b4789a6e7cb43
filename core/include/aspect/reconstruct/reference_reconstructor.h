#pragma once
// The rules of reconstructor.h written plainly: every bin of the nine cells around the point is
// looked at, and nothing is kept between queries. Reconstructor gives the same answers faster;
// the tests hold it to this one.

#include "aspect/reconstruct/reconstructor.h"

namespace aspect::reconstruct {

class ReferenceReconstructor {
 public:
  // The store (and its atlas) must outlive the reconstructor.
  explicit ReferenceReconstructor(const samples::SampleStore& store) : store_(&store) {}

  std::optional<Vec3> radiance(const subd::PtexCoord& p, const Vec3& outgoing,
                               const ReconstructOptions& options = {}) const;
  std::optional<Vec3> radianceInChart(int chart, const Vec2& st, const Vec3& outgoing,
                                      const ReconstructOptions& options = {}) const;
  std::vector<GatheredSample> gather(int chart, const Vec2& st, const Vec3& outgoing,
                                     const ReconstructOptions& options = {}) const;

 private:
  const samples::SampleStore* store_;
};

}  // namespace aspect::reconstruct
