#pragma once
// The rules of reconstructor.h that Reconstructor (per-chart tables) and ReferenceReconstructor
// (everything looked at plainly) share, so that both give the same answers bit for bit.
//
// A query at a chart point has two halves. The first does not depend on the direction: the bins
// of the nine cells around the point, each with its visible samples closest to the point and its
// sample density there (PointBins). The two reconstructors build it differently (the reference
// scans every sample, the fast one prunes by cell and reads precomputed densities) but must
// build the same records. The second half, answer(), ranks and fits toward one direction; both
// call the same code, and a batch of directions at one point shares the first half.

#include <functional>
#include <optional>
#include <span>
#include <vector>

#include "aspect/reconstruct/reconstructor.h"

namespace aspect::reconstruct::detail {

// Below this many stereographic units (about 0.01 degrees) two directions are the same: the
// kernel radius never shrinks under it, so a query that lands on a sample is not singular.
constexpr double kMinKernelRadius = 1e-4;
// A fit whose normal matrix is this badly conditioned falls back to the weighted mean.
constexpr double kMinPivotRatio = 1e-3;
// One source's samples within this many degrees of each other are one direction (one view's
// perspective across the nine cells); distinct uniform directions are 17 degrees apart or more.
constexpr double kSameViewDegrees = 12.0;
// A direction fades out kFarRatioPerK (k - 1) max(nearest, kFarFloorDegrees) beyond the
// nearest direction's angle.
constexpr double kFarRatioPerK = 0.5;
constexpr double kFarFloorDegrees = 30.0;
// Within a direction, a sample's domain weight is a tricube of radius this many times the mean
// domain distance of that direction's samples.
constexpr double kDomainRadiusFactor = 1.5;
// A direction's weight scales as (its density / the densest direction's) to this power.
constexpr double kDensityPower = 2.0;
// Weights are never quite 0, so a lone direction or sample still answers.
constexpr double kMinWeight = 1e-9;

inline double tricube(double x) {
  if (x >= 1.0) return 0.0;
  const double a = 1.0 - x * x * x;
  return a * a * a;
}

// The squared domain distance of a sample from st, as every rule measures it.
inline double domainDistance2(const samples::ChartBins& cb, const samples::BinnedSample& s,
                              const Vec2& st) {
  return (cb.st(s) - st).squaredNorm();
}

// A sample by its squared domain distance; nearer first, ties by index (a total order, so every
// way of finding the k nearest finds the same ones).
struct Near {
  double d2;
  uint32_t index;
};
inline bool operator<(const Near& a, const Near& b) {
  return a.d2 < b.d2 || (a.d2 == b.d2 && a.index < b.index);
}

// One direction bin of the nine cells around a point, as the point sees it. Its samples are the
// visible ones of that bin held directly by the nine cells, and those its filled pairs there
// reference outside the nine cells (each once).
struct BinRecord {
  uint16_t bin = 0;
  samples::SourceId repSource = 0;
  Vec3 repDirection = Vec3::Zero();     // the direction of its sample closest to the point
  double density = 0.0;                 // binDensity() at the point
  uint32_t nearBegin = 0, nearEnd = 0;  // into PointBins::nears: up to k, closest first
};

// When a bin's sample counts as the direction of an earlier (better-pointing) one: within half
// a bin spacing of that direction's first sample, or, from the same source, within
// kSameViewDegrees (reconstructor.h).
struct SameDirection {
  double anyCosine = 1.0, viewCosine = 1.0;
  static SameDirection of(const directions::IcosahedralBins& bins);
};

// The direction-independent half of a query at one chart point.
struct PointBins {
  int k = 1;
  SameDirection same;
  std::vector<BinRecord> bins;  // any order
  std::vector<Near> nears;
  // YIQ's chromaticity at the point (NaN when nothing gives one), computed on first use.
  bool chromaDone = false;
  Vec2 chroma = Vec2::Zero();

  void clear(int samplesPerDirection, const directions::IcosahedralBins& directionBins) {
    k = samplesPerDirection;
    same = SameDirection::of(directionBins);
    bins.clear();
    nears.clear();
    chromaDone = false;
  }
};

// The sample density of one bin at a grid corner (X, Y) in [0, N]^2: the sum over its visible
// samples held directly by the (up to) four cells sharing the corner of (1 - r^2)^2, r the
// sample's distance from the corner in cells (r < 1; the unit ellipse is the four cells' inscribed
// one). Summed cell by cell (row-major) in sample order, in double, and rounded to float (the
// tables keep it so).
float cornerDensity(const samples::SampleStore& store, const samples::ChartBins& cb, uint16_t bin,
                    int X, int Y, bool skipHidden);
// The four corner densities of st's cell (lower left, lower right, upper left, upper right)
// interpolated bilinearly at st: smooth across cells, and over a view's sample grid it does not
// beat the way a distance to the nearest samples does.
// (fx, fy): st's place in its cell, each in [0, 1] (cellFraction).
Vec2 cellFraction(const samples::ChartBins& cb, const Vec2& st);
inline double interpolateDensity(const Vec2& f, const float corner[4]) {
  return (1.0 - f.y()) * ((1.0 - f.x()) * corner[0] + f.x() * corner[1]) +
         f.y() * ((1.0 - f.x()) * corner[2] + f.x() * corner[3]);
}

// YIQ's chromaticity near st (see reconstructor.h); NaN when there is none.
Vec2 chromaNearPoint(const samples::SampleStore& store, const samples::ChartBins& cb,
                     const Vec2& st, int count);

struct Direction {
  Vec3 seed;                     // the direction of its first (best-pointing) bin's sample
  samples::SourceId seedSource;  // that sample's source
  uint16_t seedBin;
  uint32_t rep;  // its member bin whose sample is closest to the point (into PointBins::bins)
  double chord, angle;  // of that sample's direction from the query's
  double density;
  uint32_t members;  // how many bins
  uint32_t first;    // its first member (into PointBins::bins)
  uint32_t next;     // scratch: where its members go in AnswerScratch::members
  double weight;     // its weight in the fit: fades times density
};

struct Candidate {
  uint32_t index;
  int rank;  // its direction's
  double domainDistance2;
  Vec2 projected;
  Vec3 colour;
  double weight;
};

// Per-thread scratch of answer(), so a warm thread allocates nothing.
struct AnswerScratch {
  std::vector<std::pair<double, uint32_t>> order;  // (chord, bin record)
  std::vector<Direction> directions;
  std::vector<uint32_t> members, homes;
  std::vector<Near> merged;
  std::vector<Candidate> candidates;
  std::vector<Vec2> x;
  std::vector<double> w, domainRadius, domainSum;
  std::vector<int> count;
  std::vector<Vec3> values;
};
AnswerScratch& answerScratch();

// The reconstruction toward `outgoing` (unit) from a point's bins: directions, ranking, fit.
// With `gathered`, also lists the samples of every gathered direction with their weights.
std::optional<Vec3> answer(const samples::SampleStore& store, const samples::ChartBins& cb,
                           PointBins& point, const manifold::Frame& frame, const Vec2& st,
                           const Vec3& outgoing, const ReconstructOptions& options,
                           std::vector<GatheredSample>* gathered = nullptr);

// The frame at a chart point: from the surface's normal there when the caller knows it (every
// chart at a surface point shares it, so it is evaluated once), else from the chart.
std::optional<manifold::Frame> chartFrame(const manifold::Atlas& atlas, int chart, const Vec2& st,
                                          const Vec3* normal);

// A query at a surface point: the charts' answers blended by the charts' weights (those with
// weight 0 only when no other answers). `inChart(chart, st, normal, out)` answers every
// direction of `outgoing` in one chart (normal: the surface's at p, or null when degenerate);
// out[i] for direction i.
using InChart = std::function<void(int, const Vec2&, const Vec3*, std::span<std::optional<Vec3>>)>;
void blendCharts(const manifold::Atlas& atlas, const subd::PtexCoord& p,
                 std::span<const Vec3> outgoing, std::span<std::optional<Vec3>> out,
                 const InChart& inChart);

}  // namespace aspect::reconstruct::detail
