#pragma once
// Reconstruction of the emitted-light function (seed section 5): the colour a surface point
// shows toward a direction, from the binned samples.
//
// In each chart containing the point:
//  1. Gather: the nine grid cells around the point; in each direction bin that holds samples
//     there (directly or by fill), the samples nearest the point in the chart's domain. Bins
//     whose closest samples point the same way are one direction (below); of the
//     `directionBins` directions (at least k + 1) whose closest samples point nearest the query
//     direction, the k samples of each nearest the point (k = "samples per direction"), and
//     each direction's sample density at the point.
//  2. Project: every gathered direction, and the query's, stereographically in the local frame
//     at the point (seed section 4.2), so directions become points of a plane.
//  3. Fit: locally weighted regression in that plane over the samples of the k nearest
//     directions: each sample weighted by a tricube kernel of radius twice the mean distance of
//     them all from the query (the seed's rule), times its direction's weight (two fades and its
//     density, below), times its share of its direction's domain weights (below); evaluated at
//     the query: degree 0 (the weighted mean) by default, degree 1 (the seed's linear fit) on
//     request.
// The charts' answers are blended by the charts' weights.
//
// Choices where the seed is silent, and why:
//  * A direction's nearness is the angle between the query and its sample closest to the point,
//    and nothing else. An earlier rule added a penalty for that sample's domain distance; with
//    snapshots seen obliquely the samples are sparse, the penalty then varied from point to
//    point by more than the angles of two views differ across a whole region, and at k = 1 the
//    switch between two views became a comb of stripes 10-30 pixels wide (the fish's flank and
//    fins, views 70 degrees apart). The angle alone varies smoothly over the surface, so each
//    view's region is one patch with a clean boundary (the reconstructor tests count the
//    switches along a line across it: 75 over 73 rows, where a clean line makes 73). How near
//    the samples lie on the surface counts in the weights instead (below).
//  * Bins are grouped into directions: taken best-pointing first, a bin joins the first
//    direction whose first bin's closest sample points within half a bin spacing of its own
//    (within 12 degrees when both come from one source), and a direction's samples are those
//    of all its bins. One view's samples around a point straddle a bin boundary wherever its
//    direction crosses one, and its perspective spreads its samples over several bins across
//    the nine cells; counted apart, the view would enter the blend twice (its bins taking the k
//    places, the blend between two views 40 degrees apart was gone), and a bin holding only its
//    samples away from the point could win over the one holding the sample at the point (a
//    shifted texture). Distinct directions of a uniform capture (one source) are 17 degrees
//    apart or more at its default density.
//  * Only the k nearest directions enter the fit. With k = 1 the fit then sees one sample, the
//    one pointing the right way closest to the point: an imported view is reproduced exactly
//    and the switch from one drawing to the next is crisp (seed Figure 19). Each step up in k
//    lets one more direction into the kernel, so the blend between neighbouring views widens
//    with k, which is what an artist dialling "samples per direction" expects.
//  * The kernel is compact (tricube), so samples beyond twice the mean distance have no say.
//  * A direction's weight fades twice. Toward the first direction left out (rank k), as
//    tricube(angle / its angle): a direction has faded to nothing by the time another overtakes
//    it, so the blend changes continuously over the surface and with the eye (Buehler et al.
//    2001 weight their cameras the same way). And relative to the nearest direction, as
//    tricube((angle - nearest) / span) with span = 0.5 (k - 1) max(nearest, 30 degrees): a view
//    that much further than the nearest has no say, however few views there are. With three
//    views 70 degrees apart and the eye halfway between two, the third (105 degrees away, 3
//    times the nearest) has no say at k = 4, where the seed's kernel, relative to the mean
//    distance, mixed its stripes in. The floor keeps views near the eye in the blend when the
//    nearest is very near: without it (span 0.5 (k - 1) nearest) the textured synthetic sphere,
//    28 views 12 to 21 degrees from its novel views, kept about two views at k = 4 and lost 1.3
//    dB. Every k still reproduces an imported view at its own eye, where the nearest angle is 0
//    and the other views have faded toward rank k. Measured (the reconstructor tests): the blend
//    between two views 40 degrees apart spans 0, 7.6, 15.6 and 27.3 degrees for k = 1 to 4.
//  * A direction's weight is also (its density / the densest's)^2: the density is the sum over
//    its samples held directly by the four cells around each corner of the point's cell of
//    (1 - r^2)^2, r the distance from the corner in cells, interpolated bilinearly between the
//    corners. A view that saw the point obliquely or from far away has sparser samples there
//    and a blurrier picture of it; one whose samples end near the point (a silhouette, the edge
//    of what it saw) fades out toward that edge instead of answering from samples beside the
//    point. A kernel density over a cell's width does not beat with a view's pixel grid the way
//    a distance to its nearest samples does, and interpolating between corners keeps it smooth
//    from cell to cell. Squared: measured on the synthetic sphere's six novel views against a
//    power of 1, +0.8 dB textured, +0.3 plastic, +0.25 metal.
//  * Within a direction, samples nearer the point on the surface count more: each gets
//    tricube(its domain distance / (1.5 x the mean of its direction's)), and a direction's
//    domain weights are normalised to sum to one. A direction's k samples surround the point,
//    and weighting them by distance interpolates a texture instead of averaging a patch of it.
//    Normalised, they only interpolate within the direction and leave the blend between
//    directions to the direction weights: unnormalised, the view whose samples happen to fall
//    nearest the point won, which follows each view's pixel grid, and blending two flat
//    drawings at k = 4 showed rings where the grids beat (the reconstructor tests measure the
//    blend's roughness: 0.0245 before, 0.0085 now). The radius: 1.5 gave +1.1 dB on the
//    textured sphere over 2 (the seed's factor for the direction kernel), 1.3 and 1.7 less.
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
// Measured on the synthetic sphere (aspect bench synthetic's setup, six novel views, k = 4):
// textured 48.44 dB (ULR 43.99; the earlier rules 45.13), plastic 21.85 (21.02; 21.39), metal
// 14.94 (14.37; 14.56).
//
// Speed: Reconstructor keeps per-chart tables (each cell's nine-cell window with its bins merged
// once: which cells hold each bin, its filled references outside the window, its densities at
// the cell's corners), built on a chart's first query and rebuilt when the chart is re-binned.
// A bin's nearest samples are found by visiting the nine cells nearest first and stopping once a
// cell cannot hold anything nearer. ReferenceReconstructor (reference_reconstructor.h) applies
// the same rules plainly; the two share everything after the gather (lwr_rules.h), and the
// tests hold them to the same answers bit for bit. A batch of directions at one point shares
// the gather.
//
// Thread-safe: any number of threads may query one reconstructor at once. Changing a source's
// weight takes effect at once, and a chart re-binned by SampleStore::setSource gets a new table
// on its next query (the replaced one is kept until the reconstructor goes).

#include <memory>
#include <optional>
#include <span>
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
  // Many directions at one point, sharing everything that does not depend on the direction
  // (charts, frames, the samples near the point): out[i] is what radiance(p, outgoing[i]) or
  // radianceInChart(chart, st, outgoing[i]) gives, bit for bit. out.size() == outgoing.size().
  void radiance(const subd::PtexCoord& p, std::span<const Vec3> outgoing,
                std::span<std::optional<Vec3>> out, const ReconstructOptions& options = {}) const;
  void radianceInChart(int chart, const Vec2& st, std::span<const Vec3> outgoing,
                       std::span<std::optional<Vec3>> out,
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
