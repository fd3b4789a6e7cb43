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

#include <optional>
#include <span>
#include <vector>

#include "aspect/reconstruct/reconstructor.h"

namespace aspect::reconstruct::detail {

// Below this chord (about 0.006 degrees) two directions are the same: the kernel radius never
// shrinks under it, so a query that lands on a sample is not singular.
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
// Weights are never quite 0, so a lone direction or sample still answers.
constexpr double kMinWeight = 1e-9;

inline double tricube(double x) {
  if (x >= 1.0) return 0.0;
  const double a = 1.0 - x * x * x;
  return a * a * a;
}

// Domain distances as every rule measures them: in steps of the samples' 16-bit quantisation
// of the chart's domain box along s (BinnedSample::s, t), in single precision. Exact integers
// for the samples, so both reconstructors (and any vector width) compute the same values; the
// ratios the rules use do not depend on the unit.
struct DomainMetric {
  float qs = 0.0f, qt = 0.0f;  // the point, in steps
  float aspect = 1.0f;         // a step along t in steps along s
  double unit = 1.0;           // a step along s in domain units

  static DomainMetric at(const samples::ChartBins& cb, const Vec2& st) {
    const samples::DomainQuantizer& q = cb.quantizer;
    DomainMetric m;
    m.qs = float((st.x() - q.lo.x()) / q.size.x() * 65535.0);
    m.qt = float((st.y() - q.lo.y()) / q.size.y() * 65535.0);
    m.aspect = float(q.size.y() / q.size.x());
    m.unit = q.size.x() / 65535.0;
    return m;
  }
  float d2(uint16_t s, uint16_t t) const {
    const float u = float(s) - qs;
    const float v = (float(t) - qt) * aspect;
    return u * u + v * v;
  }
};

// A sample by its squared domain distance; nearer first, ties by index (a total order, so every
// way of finding the k nearest finds the same ones).
struct Near {
  float d2;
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
  double density = 0.0;                 // at the point (cornerDensity, interpolateDensity)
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
  DomainMetric metric;
  std::vector<BinRecord> bins;  // any order
  std::vector<Near> nears;
  // YIQ's chromaticity at the point (NaN when nothing gives one), computed on first use.
  bool chromaDone = false;
  Vec2 chroma = Vec2::Zero();

  void clear(int samplesPerDirection, const samples::SampleStore& store,
             const samples::ChartBins& cb, const Vec2& st) {
    k = samplesPerDirection;
    same = SameDirection::of(store.bins());
    metric = DomainMetric::at(cb, st);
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
// (fx, fy): st's place in its cell, each in [0, 1].
Vec2 cellFraction(const samples::ChartBins& cb, const Vec2& st);
// The four corner densities of st's cell (lower left, lower right, upper left, upper right)
// interpolated bilinearly at st: smooth across cells, and over a view's sample grid it does not
// beat the way a distance to the nearest samples does.
inline double interpolateDensity(const Vec2& f, const float corner[4]) {
  return (1.0 - f.y()) * ((1.0 - f.x()) * corner[0] + f.x() * corner[1]) +
         f.y() * ((1.0 - f.x()) * corner[2] + f.x() * corner[3]);
}

// YIQ's chromaticity near st (see reconstructor.h); NaN when there is none.
Vec2 chromaNearPoint(const samples::SampleStore& store, const samples::ChartBins& cb,
                     const DomainMetric& metric, const Vec2& st, int count);

// Whether answer() needs the local frame: for the linear fit's plane, and to report where the
// gathered samples project.
inline bool needsFrame(const ReconstructOptions& options, bool gathering) {
  return gathering || options.fit == FitModel::Linear;
}

// The reconstruction toward `outgoing` (unit) from a point's bins: directions, ranking, fit.
// `frame` may be null unless needsFrame(). With `gathered`, also lists the samples of every
// gathered direction with their weights.
std::optional<Vec3> answer(const samples::SampleStore& store, const samples::ChartBins& cb,
                           PointBins& point, const manifold::Frame* frame, const Vec2& st,
                           const Vec3& outgoing, const ReconstructOptions& options,
                           std::vector<GatheredSample>* gathered = nullptr);

// The frame at a chart point: from the surface's normal there when the caller knows it (every
// chart at a surface point shares it, so it is evaluated once), else from the chart.
std::optional<manifold::Frame> chartFrame(const manifold::Atlas& atlas, int chart, const Vec2& st,
                                          const Vec3* normal);

// Whether st lies in the chart's domain (a query elsewhere has no answer). Queries at a surface
// point come with their charts' coordinates and need not ask.
inline bool inDomain(const manifold::Atlas& atlas, int chart, const Vec2& st) {
  return atlas.cornerFromChart(chart, st).has_value();
}

// Charts whose blend weight at a point is at most this are left out of the point's answer, and
// the others' weights are lowered by it, so the blend stays continuous (reconstructor.h).
constexpr double kMinChartWeight = 0.02;

// A query at a surface point: the charts' answers blended by the charts' weights less
// kMinChartWeight (the others only when none of those answers). `inChart(chart, st, normal, out)`
// answers every direction of `outgoing` in one chart (normal: the surface's at p when `withNormal`
// and it is not degenerate, else null); out[i] for direction i.
template <class InChart>
void blendCharts(const manifold::Atlas& atlas, const subd::PtexCoord& p,
                 std::span<const Vec3> outgoing, std::span<std::optional<Vec3>> out,
                 bool withNormal, InChart&& inChart) {
  const size_t n = outgoing.size();
  const manifold::ChartPoints charts = atlas.chartsAt(manifold::cornerFromPtex(atlas.mesh(), p));
  // Every chart at the point shares the surface's normal there: one evaluation for all.
  Vec3 normal = Vec3::Zero();
  if (withNormal) normal = atlas.surface().evaluate(p).normal();
  const Vec3* known = normal.isZero() ? nullptr : &normal;
  thread_local std::vector<std::optional<Vec3>> one;
  thread_local std::vector<Vec3> sum;
  thread_local std::vector<double> weight;
  one.resize(n);
  sum.assign(n, Vec3::Zero());
  weight.assign(n, 0.0);
  for (const manifold::ChartPoint& cp : charts) {
    const double w = cp.weight - kMinChartWeight;
    if (w <= 0.0) continue;
    inChart(cp.chart, cp.st, known, std::span<std::optional<Vec3>>(one));
    for (size_t i = 0; i < n; ++i)
      if (one[i]) {
        sum[i] += w * *one[i];
        weight[i] += w;
      }
  }
  size_t missing = 0;
  for (size_t i = 0; i < n; ++i) {
    out[i].reset();
    if (weight[i] > 0.0)
      out[i] = Vec3(sum[i] / weight[i]);
    else
      ++missing;
  }
  // The charts that carry the point have nothing near it; one that barely reaches it might.
  for (const manifold::ChartPoint& cp : charts) {
    if (missing == 0) break;
    if (cp.weight - kMinChartWeight > 0.0) continue;
    inChart(cp.chart, cp.st, known, std::span<std::optional<Vec3>>(one));
    for (size_t i = 0; i < n; ++i)
      if (!out[i] && one[i]) {
        out[i] = one[i];
        --missing;
      }
  }
}

}  // namespace aspect::reconstruct::detail
