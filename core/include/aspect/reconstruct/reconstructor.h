#pragma once
// Reconstruction of the emitted-light function (seed section 5): the colour a surface point
// shows toward a direction, from the binned samples.
//
// In each chart containing the point:
//  1. Gather: the nine grid cells around the point; in each direction bin that holds samples
//     there (directly or by fill), the sample nearest the point in the chart's domain (the bin's
//     representative). Bins whose representatives point the same way are one direction (below);
//     of the `directionBins` directions (at least k + 1) whose representatives point nearest
//     the query direction, the k samples of each nearest the point (k = "samples per
//     direction").
//  2. Project: every gathered direction, and the query's, stereographically in the local frame
//     at the point (seed section 4.2), so directions become points of a plane.
//  3. Fit: locally weighted regression in that plane over the samples of the k nearest
//     directions, weighted by a tricube kernel of radius twice their mean distance from the
//     query (the seed's rule), times each direction's fade (below), times a tricube of the
//     sample's domain distance (radius twice the mean), evaluated at the query: degree 0 (the
//     weighted mean) by default, degree 1 (the seed's linear fit) on request.
// The charts' answers are blended by the charts' weights.
//
// Choices where the seed is silent, and why:
//  * A direction's nearness is the angle between the query and its representative, the sample
//    closest to the point, and nothing else. An earlier rule added a penalty for the
//    representative's domain distance; with snapshots seen obliquely the samples are sparse,
//    the penalty then varied from point to point by more than the angles of two views differ
//    across a whole region, and at k = 1 the switch between two views became a comb of stripes
//    10-30 pixels wide (the fish's flank and fins, views 70 degrees apart). The angle alone
//    varies smoothly over the surface, so each view's region is one patch with a clean boundary
//    (the reconstructor tests count the switches along a line across it).
//  * Bins are grouped into directions: taken best-pointing first, a bin joins the first
//    direction whose first bin's representative points within half a bin spacing of its own
//    (within 12 degrees when both come from one source), and a direction's samples are those
//    of all its bins. One view's samples around a point
//    straddle a bin boundary wherever its direction crosses one, and its perspective spreads
//    its samples over several bins across the nine cells; counted apart, the view would enter
//    the blend twice (its bins taking the k places, the blend between two views 40 degrees apart
//    was gone), and a bin holding only its samples away from the point could win over the one
//    holding the sample at the point (a shifted texture). Distinct directions of a uniform
//    capture (one source) are 17 degrees apart or more at its default density.
//  * Only the k nearest directions enter the fit. With k = 1 the fit then sees one sample, the
//    one pointing the right way closest to the point: an imported view is reproduced exactly
//    and the switch from one drawing to the next is crisp (seed Figure 19). Each step up in k
//    lets one more direction into the kernel, so the blend between neighbouring views widens
//    with k, which is what an artist dialling "samples per direction" expects.
//  * The kernel is compact (tricube), so samples beyond twice the mean distance have no say.
//  * Each direction's weight fades twice. Toward the first direction left out (rank k), as
//    tricube(angle / its angle): a direction has faded to nothing by the time another overtakes
//    it, so the blend changes continuously over the surface and with the eye (Buehler et al.
//    2001 weight their cameras the same way). And relative to the nearest direction, as
//    tricube((angle - nearest) / (0.5 (k - 1) nearest)): a view 1 + 0.5 (k - 1) times as far
//    as the nearest (2.5 times at k = 4) has no say, however few views there are. The seed's
//    kernel is relative to the mean distance, and with three views 70 degrees apart a render
//    35 degrees from the first mixed in the third, 105 degrees away, at k = 4. The ratio grows
//    with k, so the blend still widens with k, and it makes every k reproduce an imported view
//    at its own eye, where the nearest angle is 0. Measured (the reconstructor tests): the
//    blend between two views 40 degrees apart spans 0, 5.7, 10.4 and 15.2 degrees for k = 1 to
//    4 (15, 28 and 43 for k = 2 to 4 before, where the two other views, 58 degrees away, still
//    counted).
//  * Within the fit, samples nearer the point on the surface count more (a tricube of twice the
//    mean domain distance of the fit's samples): a direction's k samples surround the point,
//    and weighting them by distance interpolates a texture instead of averaging a patch of it
//    (measured on the synthetic textured sphere: +2.6 dB on novel views at k = 4). Across
//    directions this favours the view whose samples fall nearest the point, which follows each
//    view's sample grid: blending two flat drawings at k = 4 shows faint rings where the grids
//    beat. Normalising these weights per direction removes the rings, but with it the textured
//    sphere's novel views measured 42.94 dB against the previous rules' 45.33 (quick bench,
//    ULR 45.15), so they are not normalised.
//  * Degree 0 by default. Snapshots give each view one direction per point, so the samples form
//    a few tight clusters in the plane; a linear fit through clusters interpolates linearly
//    between them whatever the kernel, and the blend between two drawings is then the same ramp
//    for every k >= 2. The weighted mean follows the weights, so the blend widens steadily with
//    k (the reconstructor tests measure it). The linear fit reduces bias where directions are
//    densely sampled (uniform capture) and is kept as an option.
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
// Speed: Reconstructor keeps per-chart tables (each cell's nine-cell window with its bins merged
// once, and a cone around each bin's directions there that bounds its representative's angle
// from below), built on a chart's first query and rebuilt when the chart is re-binned. Bins are
// visited in the order of that bound, and the search stops once no bin left could change the
// chosen directions; the answers are those of ReferenceReconstructor
// (reference_reconstructor.h), the same rules written plainly, which the tests hold it to.
//
// Thread-safe: any number of threads may query one reconstructor at once. Changing a source's
// weight takes effect at once, and a chart re-binned by SampleStore::setSource gets a new table
// on its next query (the replaced one is kept until the reconstructor goes).

#include <memory>
#include <optional>
#include <vector>

#include "aspect/samples/sample_store.h"

namespace aspect::reconstruct {
namespace detail {
struct ChartTable;
struct ChartTables;
}  // namespace detail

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
  int chromaSamples = 8;  // YIQ: the samples nearest on the surface that give the chroma
};

// One gathered sample, for inspection (the editor's sample view, tests).
struct GatheredSample {
  uint32_t index = 0;  // in the chart's ChartBins::samples
  int binRank = 0;     // its direction's rank: 0 for the one nearest the query direction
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
  const detail::ChartTable& chartTable(int chart) const;

  const samples::SampleStore* store_;
  std::shared_ptr<detail::ChartTables> tables_;  // shared by copies
};

}  // namespace aspect::reconstruct
