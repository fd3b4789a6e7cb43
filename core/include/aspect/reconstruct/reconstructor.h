#pragma once
// Reconstruction of the emitted-light function (seed section 5): the colour a surface point
// shows toward a direction, from the binned samples.
//
// In each chart containing the point:
//  1. Gather: the nine grid cells around the point; in each direction bin that holds samples
//     there (directly or by fill), the k samples nearest the point in the chart's domain (k =
//     "samples per direction"); the `directionBins` bins (at least k) that point nearest the
//     query direction.
//  2. Project: every gathered direction, and the query's, stereographically in the local frame
//     at the point (seed section 4.2), so directions become points of a plane.
//  3. Fit: locally weighted regression in that plane over the samples of the k nearest bins,
//     weighted by a tricube kernel of radius twice their mean distance from the query (the
//     seed's rule), times a fade of each bin toward the next bin's rank (below), times a tricube
//     of the sample's domain distance (radius twice the mean), evaluated at the query: degree 0
//     (the weighted mean) by default, degree 1 (the seed's linear fit) on request.
// The charts' answers are blended by the charts' weights.
//
// Choices where the seed is silent, and why:
//  * A bin's nearness is judged by its sample closest to the point, not by the bin's centre: the
//    angle (as a chord) between that sample's direction and the query's, plus `domainPenalty`
//    times its
//    squared domain distance. Ranking by bin centres lets a bin whose samples lie across the
//    nine-cell window win over the one seen at the point itself, and the choice then jumps from
//    cell to cell and chart to chart (blocky seams between views). The penalty (10 radians per
//    squared domain unit: 6 degrees at a tenth of a chart, 0.1 degree at a pixel's spacing) keeps
//    a view's own sample at the point ahead of the same view's samples elsewhere, whose
//    directions differ only by the camera's perspective; being quadratic, it does not let the
//    sub-pixel offsets between two views' samples decide between them.
//  * Bins whose closest samples point within half a bin spacing of a better bin's count as the
//    same direction and are passed over: one view's samples around a point straddle a bin
//    boundary wherever its direction crosses one, and counting them twice would make the blend
//    patchy along the bin boundaries.
//  * Only the k nearest bins enter the fit. With k = 1 the fit then sees one sample, the one
//    pointing the right way closest to the point: an imported view is reproduced exactly and
//    the switch from one drawing to the next is crisp (seed Figure 19). Each step up in k lets
//    one more direction into the kernel, so the blend between neighbouring views widens with k,
//    which is what an artist dialling "samples per direction" expects.
//  * The kernel is compact (tricube), so samples beyond twice the mean distance have no say.
//  * Each bin's weight fades as tricube(its rank cost / the cost of the bin ranked k), the first
//    bin left out: a bin has faded to nothing by the time another overtakes it, so the blend
//    changes continuously over the surface and with the eye (Buehler et al. 2001 weight their
//    cameras the same way). With the seed's kernel alone the k-th bin still carried weight when
//    it dropped out, and novel views of the synthetic sphere showed blocky steps.
//  * Within the fit, samples nearer the point on the surface count more (a tricube of twice the
//    mean domain distance of the fit's samples): a bin's k samples surround the point, and
//    weighting them by distance interpolates a texture instead of averaging a patch of it
//    (measured on the synthetic textured sphere: +2.6 dB on novel views at k = 4).
//  * Degree 0 by default. Snapshots give each view one direction per point, so the samples form
//    a few tight clusters in the plane; a linear fit through clusters interpolates linearly
//    between them whatever the kernel, and the blend between two drawings is then the same ramp
//    for every k >= 2 (measured: 30, 39 and 33 degrees of a 40 degree gap for k = 2, 3, 4). The
//    weighted mean follows the kernel, so the blend widens steadily with k (the reconstructor
//    tests measure it). The linear fit reduces bias where directions are densely sampled
//    (uniform capture) and is kept as an option.
//  * Ill-conditioned fits (fewer than three weighted samples, or samples nearly on a line) fall
//    back to the kernel-weighted mean; every result is clamped to the range of the samples that
//    carried weight, so the linear term never extrapolates past what was seen.
//  * YIQ: intensity is fitted as above; chroma is the mean chromaticity (I and Q per unit Y) of
//    the `chromaSamples` samples closest on the surface in the nine cells, whatever their
//    direction, weighted by a tricube in domain distance (radius twice their mean distance), not
//    by brightness (one highlight among them would otherwise colour the point), scaled by the
//    fitted Y. Relative chroma because the function has high dynamic range: the absolute I and Q
//    of a bright sample (a window's reflection) under a dim intensity come out far too saturated
//    (yellow blotches on the metal sphere).
//
// Thread-safe: any number of threads may query one reconstructor at once.

#include <optional>
#include <vector>

#include "aspect/samples/sample_store.h"

namespace aspect::reconstruct {

// The local model fitted in the plane of directions.
enum class FitModel : unsigned char {
  Constant,  // kernel-weighted mean (locally weighted regression of degree 0)
  Linear,    // locally weighted linear regression (the seed's), mean when ill-conditioned
};

struct ReconstructOptions {
  FitModel fit = FitModel::Constant;
  int samplesPerDirection = 1;  // k, at least 1
  int directionBins = 3;        // n, the bins gathered (seed: 3 to 5); raised to k if smaller
  bool yiq = false;
  int chromaSamples = 8;        // YIQ: the samples nearest on the surface that give the chroma
  double domainPenalty = 10.0;  // radians per squared unit of domain distance (see above)
};

// One gathered sample, for inspection (the editor's sample view, tests).
struct GatheredSample {
  uint32_t index = 0;  // in the chart's ChartBins::samples
  int binRank = 0;     // 0 for the bin nearest the query direction
  double domainDistance = 0.0;
  Vec2 projected = Vec2::Zero();  // stereographic, in the query's frame
  double weight = 0.0;            // its kernel weight in the fit (0 if outside the fit)
};

class Reconstructor {
 public:
  // The store (and its atlas) must outlive the reconstructor.
  explicit Reconstructor(const samples::SampleStore& store);

  // The colour (linear RGB) of surface point `p` seen from `outgoing` (unit, surface to eye);
  // nullopt when no chart at the point has samples near it.
  std::optional<Vec3> radiance(const subd::PtexCoord& p, const Vec3& outgoing,
                               const ReconstructOptions& options = {}) const;
  // The same in one chart at domain point st.
  std::optional<Vec3> radianceInChart(int chart, const Vec2& st, const Vec3& outgoing,
                                      const ReconstructOptions& options = {}) const;
  // The samples one chart's answer is made from, with their weights.
  std::vector<GatheredSample> gather(int chart, const Vec2& st, const Vec3& outgoing,
                                     const ReconstructOptions& options = {}) const;

  // The nearest sample's colour, without regression: the nearest bin, then the sample closest on
  // the surface (a plain lookup, for comparing LWR's cost).
  std::optional<Vec3> nearestSample(int chart, const Vec2& st, const Vec3& outgoing) const;

  const samples::SampleStore& store() const { return *store_; }

 private:
  const samples::SampleStore* store_;
};

}  // namespace aspect::reconstruct
