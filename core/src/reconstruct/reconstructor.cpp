#include "aspect/reconstruct/reconstructor.h"

#include <Eigen/Cholesky>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <memory>
#include <mutex>

#include "aspect/reconstruct/reference_reconstructor.h"
#include "aspect/reconstruct/yiq.h"

namespace aspect::reconstruct::detail {

// The fast gather (Reconstructor): the same choices as gatherReference, from per-chart tables.
//
// Per cell, the table lists the bins of its nine-cell window once, merged at build time: the
// ranges of direct samples, the filled references that point outside the window (deduplicated),
// and a cone around their directions. The cone's axis bounds a bin's representative chord from
// below, so bins are looked at in the order of that bound, and the search stops as soon as no
// bin left can change the chosen directions (the argument is at the stopping test below).
struct WindowBin {
  Vec3 axis;                      // unit; every sample's direction lies within coneChord of it
  double coneChord;               // as a chord, with a margin for rounding
  uint32_t rangeBegin, rangeEnd;  // into ChartTable::ranges
  uint32_t fillBegin, fillEnd;    // into ChartTable::fill
  uint16_t bin;
};

struct ChartTable {
  // What the table was built from; a re-binned chart has new arrays (see chartTable).
  const samples::BinnedSample* samplesData = nullptr;
  size_t sampleCount = 0, entryCount = 0, fillCount = 0;
  std::vector<uint32_t> cellStart;  // N * N + 1 offsets into windowBins
  std::vector<WindowBin> windowBins;
  std::vector<std::pair<uint32_t, uint32_t>> ranges;  // [first, end) in ChartBins::samples
  std::vector<uint32_t> fill;                         // indices into ChartBins::samples
  std::vector<samples::SourceId> sources;             // the distinct sources of the chart

  bool builtFrom(const samples::ChartBins& cb) const {
    return samplesData == cb.samples.data() && sampleCount == cb.samples.size() &&
           entryCount == cb.entries.size() && fillCount == cb.fillRefs.size();
  }
};

struct ChartTables {
  explicit ChartTables(int charts) : slots(size_t(charts)) {}
  std::vector<std::atomic<const ChartTable*>> slots;
  std::mutex mutex;
  std::vector<std::unique_ptr<ChartTable>> owned;  // replaced tables stay until the end
};

}  // namespace aspect::reconstruct::detail

namespace aspect::reconstruct {
namespace {

using detail::ChartTable;
using detail::WindowBin;

// Below this many stereographic units (about 0.01 degrees) two directions are the same: the
// kernel radius never shrinks under it, so a query that lands on a sample is not singular.
constexpr double kMinKernelRadius = 1e-4;
// A fit whose normal matrix is this badly conditioned falls back to the weighted mean.
constexpr double kMinPivotRatio = 1e-3;
// A direction fades out at 1 + kFarRatioPerK (k - 1) times the nearest direction's angle.
// One source's samples within this many degrees of each other are one direction (one view's
// perspective across the nine cells); distinct uniform directions are 17 degrees apart or more.
constexpr double kSameViewDegrees = 12.0;
constexpr double kFarRatioPerK = 0.5;

double tricube(double x) {
  if (x >= 1.0) return 0.0;
  const double a = 1.0 - x * x * x;
  return a * a * a;
}

struct Candidate {
  uint32_t index;
  int binRank;
  double binCost;  // the angle of its direction from the query's (see gatherInto)
  double domainDistance2;
  Vec2 projected;
  double weight;
  Vec3 colour;
};

struct BinRef {
  uint16_t bin;
  const samples::BinEntry* entry;
};

struct BinGroup {
  uint16_t bin;
  uint32_t begin, end;      // into the BinRef list (the fast gather: into Scratch::nearest)
  uint32_t representative;  // its sample closest to the point
  double domainDistance2;   // the representative's
  double chord;             // between the representative's direction and the query's
  Vec3 direction;           // the representative's
};

// Bins whose representatives point the same way: one direction the point was seen from.
struct Cluster {
  Vec3 seed;                     // the direction of its first (best-pointing) bin
  uint32_t representative;       // its members' sample closest to the point
  double domainDistance2;        // the representative's
  double chord;                  // between the representative's direction and the query's
  double angle;                  // the same as an angle
  samples::SourceId seedSource;  // its representative's
  uint16_t seedBin;
  std::vector<uint32_t> members;  // into Scratch::groups
};

struct Near {
  double d2;
  uint32_t index;
};

// Per-thread scratch, so concurrent queries never share buffers and none allocates once warm.
struct Scratch {
  std::vector<BinRef> refs, sortedRefs;
  std::vector<BinGroup> groups;
  std::vector<int> groupOf;  // per bin: its group, or -1
  std::vector<Cluster> clusters;
  size_t clusterCount = 0;  // the used part of `clusters` (kept, so members keep their memory)
  std::vector<uint32_t> order;
  std::vector<Candidate> binCandidates;
  std::vector<uint32_t> fillIndices;
  std::vector<Candidate> candidates;
  std::vector<double> angles;  // of the gathered directions, nearest first
  // The fast gather's.
  std::vector<char> hidden;  // per source
  std::vector<double> bounds;
  std::vector<uint32_t> sortedGroups;
  std::vector<Near> nearest, merged;
};

Scratch& scratch() {
  thread_local Scratch s;
  return s;
}

bool closerOnSurface(double d2a, uint32_t ia, double d2b, uint32_t ib) {
  return d2a < d2b || (d2a == d2b && ia < ib);
}

// When a bin's representative counts as the direction of a cluster (see clusterBins).
struct SameDirection {
  double anyCosine;   // any two samples within half a bin spacing
  double viewCosine;  // two samples of one source within kSameViewDegrees
  explicit SameDirection(const directions::IcosahedralBins& bins)
      : anyCosine(std::cos(0.5 * std::acos(bins.neighbourCosine()))),
        viewCosine(std::min(anyCosine, std::cos(kSameViewDegrees * kPi / 180.0))) {}
  bool operator()(const Cluster& c, samples::SourceId source, const Vec3& direction) const {
    const double cosine = c.seed.dot(direction);
    return cosine > anyCosine || (source == c.seedSource && cosine > viewCosine);
  }
  // The widest join, as a chord.
  double chord() const { return std::sqrt(std::max(0.0, 2.0 - 2.0 * viewCosine)); }
};

// Directions, not bins: a view's samples around a point share a direction, but where it crosses
// a bin boundary (or its perspective spreads it over the nine cells) they fall into several bins.
// Taken best-pointing first, a bin joins the first direction whose seed its representative points
// within half a bin spacing of (within kSameViewDegrees when both come from one source: a view's
// perspective spreads its samples over several bins across the nine cells), else it starts a new
// one. A direction is as near as its sample
// closest to the point: the sample seen at (or next to) the point itself, not one of the same
// view's samples elsewhere in the nine cells, whose directions differ only by the camera's
// perspective. Sorts s.clusters[0, clusterCount) nearest first (by chord: the angle's order
// without its rounding). `groups` lists the bins to cluster, into s.groups.
void clusterBins(const samples::ChartBins& cb, const Vec3& outgoing,
                 const SameDirection& sameDirection, std::vector<uint32_t>& groups, Scratch& s) {
  std::sort(groups.begin(), groups.end(), [&](uint32_t a, uint32_t b) {
    const BinGroup &ga = s.groups[a], &gb = s.groups[b];
    return ga.chord < gb.chord || (ga.chord == gb.chord && ga.bin < gb.bin);
  });
  s.clusterCount = 0;
  for (uint32_t gi : groups) {
    const BinGroup& g = s.groups[gi];
    Cluster* home = nullptr;
    for (size_t c = 0; c < s.clusterCount && !home; ++c)
      if (sameDirection(s.clusters[c], cb.samples[g.representative].source, g.direction))
        home = &s.clusters[c];
    if (!home) {
      if (s.clusterCount == s.clusters.size()) s.clusters.emplace_back();
      home = &s.clusters[s.clusterCount++];
      home->seed = g.direction;
      home->seedSource = cb.samples[g.representative].source;
      home->seedBin = g.bin;
      home->representative = g.representative;
      home->domainDistance2 = std::numeric_limits<double>::infinity();
      home->members.clear();
    }
    home->members.push_back(gi);
    if (closerOnSurface(g.domainDistance2, g.representative, home->domainDistance2,
                        home->representative)) {
      home->domainDistance2 = g.domainDistance2;
      home->representative = g.representative;
    }
  }
  for (size_t c = 0; c < s.clusterCount; ++c) {
    Cluster& cl = s.clusters[c];
    const Vec3 d = directions::decodeOctahedral(cb.samples[cl.representative].direction);
    cl.chord = (d - outgoing).norm();
    cl.angle = 2.0 * std::asin(std::min(1.0, 0.5 * cl.chord));
  }
  std::sort(s.clusters.begin(), s.clusters.begin() + s.clusterCount,
            [](const Cluster& a, const Cluster& b) {
              return a.chord < b.chord || (a.chord == b.chord && a.seedBin < b.seedBin);
            });
}

// Steps 1 and 2 of the header, as plainly as possible (ReferenceReconstructor): fills
// s.candidates with the gathered samples, projected into `frame`, and s.angles with their
// directions' angles. Returns the number of directions gathered.
int gatherReference(const samples::SampleStore& store, int chart, const Vec2& st,
                    const Vec3& outgoing, const manifold::Frame& frame, int k, int directionsWanted,
                    Scratch& s) {
  s.candidates.clear();
  const samples::ChartBins& cb = store.chart(chart);
  if (cb.gridSize == 0) return 0;
  const int cx = cb.cellX(st.x()), cy = cb.cellY(st.y());
  s.refs.clear();
  for (int y = std::max(0, cy - 1); y <= std::min(cb.gridSize - 1, cy + 1); ++y)
    for (int x = std::max(0, cx - 1); x <= std::min(cb.gridSize - 1, cx + 1); ++x)
      for (const samples::BinEntry& e : cb.cell(x, y)) s.refs.push_back({e.bin, &e});
  if (s.refs.empty()) return 0;
  // Group the entries by bin: a counting pass over a per-thread table of the bins, so no sort
  // of the (with dense data, thousands of) entries.
  const directions::IcosahedralBins& bins = store.bins();
  auto& groupOf = s.groupOf;
  if (groupOf.size() != size_t(bins.count())) groupOf.assign(size_t(bins.count()), -1);
  s.groups.clear();
  for (const BinRef& r : s.refs) {
    int& g = groupOf[r.bin];
    if (g < 0) {
      g = int(s.groups.size());
      s.groups.push_back({r.bin, 0, 0, 0, 0.0, 0.0, Vec3::Zero()});
    }
    ++s.groups[g].end;  // the count, for now
  }
  uint32_t offset = 0;
  for (BinGroup& g : s.groups) {
    g.begin = offset;
    offset += g.end;
    g.end = g.begin;
  }
  s.sortedRefs.resize(s.refs.size());
  for (const BinRef& r : s.refs) s.sortedRefs[s.groups[groupOf[r.bin]].end++] = r;
  for (const BinGroup& g : s.groups) groupOf[g.bin] = -1;

  // Every bin's representative: its visible sample closest to the point.
  s.order.clear();
  for (uint32_t gi = 0; gi < s.groups.size(); ++gi) {
    BinGroup& g = s.groups[gi];
    double best = std::numeric_limits<double>::infinity();
    uint32_t bestIndex = 0;
    for (uint32_t r = g.begin; r < g.end; ++r)
      cb.forEachSample(*s.sortedRefs[r].entry, [&](uint32_t index) {
        const samples::BinnedSample& bs = cb.samples[index];
        const double d2 = (cb.st(bs) - st).squaredNorm();
        if (closerOnSurface(d2, index, best, bestIndex) && store.sourceWeight(bs.source) > 0.0f) {
          best = d2;
          bestIndex = index;
        }
      });
    if (!std::isfinite(best)) continue;  // only hidden sources here
    g.representative = bestIndex;
    g.domainDistance2 = best;
    g.direction = directions::decodeOctahedral(cb.samples[bestIndex].direction);
    g.chord = (g.direction - outgoing).norm();
    s.order.push_back(gi);
  }
  if (s.order.empty()) return 0;

  clusterBins(cb, outgoing, SameDirection(bins), s.order, s);

  s.angles.clear();
  int rank = 0;
  for (size_t c = 0; c < s.clusterCount && rank < directionsWanted; ++c, ++rank) {
    const Cluster& cl = s.clusters[c];
    s.angles.push_back(cl.angle);
    // The direction's k samples closest to the point, from all its bins. A filled pair may
    // reference a sample that one of the nine cells holds directly, and filled pairs of
    // neighbouring cells often reference the same samples; each sample counts once.
    s.binCandidates.clear();
    s.fillIndices.clear();
    auto add = [&](uint32_t index) {
      const samples::BinnedSample& bs = cb.samples[index];
      if (store.sourceWeight(bs.source) <= 0.0f) return;
      s.binCandidates.push_back(
          {index, rank, cl.angle, (cb.st(bs) - st).squaredNorm(), Vec2::Zero(), 0.0, Vec3::Zero()});
    };
    for (uint32_t gi : cl.members) {
      const BinGroup& g = s.groups[gi];
      for (uint32_t r = g.begin; r < g.end; ++r) {
        const samples::BinEntry& e = *s.sortedRefs[r].entry;
        if (!e.filled) {
          for (uint32_t i = e.first; i < e.first + e.count; ++i) add(i);
          continue;
        }
        for (uint32_t i = 0; i < e.count; ++i) {
          const uint32_t index = cb.fillRefs[e.first + i];
          const Vec2 p = cb.st(cb.samples[index]);
          if (std::abs(cb.cellX(p.x()) - cx) > 1 || std::abs(cb.cellY(p.y()) - cy) > 1)
            s.fillIndices.push_back(index);
        }
      }
    }
    std::sort(s.fillIndices.begin(), s.fillIndices.end());
    s.fillIndices.erase(std::unique(s.fillIndices.begin(), s.fillIndices.end()),
                        s.fillIndices.end());
    for (uint32_t index : s.fillIndices) add(index);
    auto closer = [](const Candidate& a, const Candidate& b) {
      return closerOnSurface(a.domainDistance2, a.index, b.domainDistance2, b.index);
    };
    const size_t keep = std::min(s.binCandidates.size(), size_t(k));
    std::partial_sort(s.binCandidates.begin(), s.binCandidates.begin() + keep,
                      s.binCandidates.end(), closer);
    for (size_t i = 0; i < keep; ++i) {
      Candidate cand = s.binCandidates[i];
      const samples::BinnedSample& bs = cb.samples[cand.index];
      const Vec3 local = frame.toLocal(directions::decodeOctahedral(bs.direction));
      // Directions at the far pole of the projection (straight into the surface) cannot be
      // placed in the plane; they carry no information about an outward view anyway.
      if (1.0 + local.y() < 1e-3) continue;
      cand.projected = Vec2(local.x(), local.z()) / (1.0 + local.y());
      cand.colour = Vec3(bs.rgb[0], bs.rgb[1], bs.rgb[2]);
      s.candidates.push_back(cand);
    }
  }
  return rank;
}

// Weighted linear regression at the origin of `x` (already centred on the query and scaled by
// the kernel radius); weighted mean when the fit is ill-conditioned. Clamped to the weighted
// samples' range.
Vec3 fitAtQuery(std::span<const Candidate> candidates, std::span<const Vec2> x,
                std::span<const double> w, std::span<const Vec3> values, bool linear) {
  Eigen::Matrix3d A = Eigen::Matrix3d::Zero();
  Eigen::Matrix3d B = Eigen::Matrix3d::Zero();  // columns: channels
  Vec3 lo = Vec3::Constant(std::numeric_limits<double>::infinity()), hi = -lo;
  Vec3 mean = Vec3::Zero();
  double wsum = 0.0;
  int used = 0;
  for (size_t i = 0; i < candidates.size(); ++i) {
    if (w[i] <= 0.0) continue;
    const Eigen::Vector3d row(1.0, x[i].x(), x[i].y());
    A += w[i] * row * row.transpose();
    B += w[i] * row * values[i].transpose();
    mean += w[i] * values[i];
    wsum += w[i];
    lo = lo.cwiseMin(values[i]);
    hi = hi.cwiseMax(values[i]);
    ++used;
  }
  if (used == 0 || wsum <= 0.0) return Vec3::Zero();
  mean /= wsum;
  Vec3 result = mean;
  if (linear && used >= 3) {
    // The pivots of a symmetric LDL^T factorisation bound the conditioning well enough to tell a
    // usable fit from samples that (nearly) lie on a line or a point.
    const Eigen::LDLT<Eigen::Matrix3d> ldlt(A);
    const Vec3 pivots = ldlt.vectorD().cwiseAbs();
    if (ldlt.info() == Eigen::Success && pivots.minCoeff() > kMinPivotRatio * pivots.maxCoeff()) {
      // One channel at a time: a matrix right-hand side would take Eigen's blocked (GEMM) path,
      // which is slower for 3 x 3 and trips GCC 12's false uninitialised warnings under AVX-512.
      Vec3 fitted;
      for (int c = 0; c < 3; ++c) fitted[c] = ldlt.solve(Vec3(B.col(c)))[0];
      if (fitted.allFinite()) result = fitted;
    }
  }
  return result.cwiseMax(lo).cwiseMin(hi);
}

// YIQ chroma: the mean chromaticity (I and Q per unit of Y) of the `count` samples nearest st in
// the nine cells around it (all bins, direct entries only), weighted by a tricube of radius twice
// their mean distance. Relative, not absolute, chroma: with high dynamic range a bright sample's
// I and Q are large, and pasted under a dim intensity they would be far too saturated (a window's
// reflection next to the room's). Each sample's chromaticity counts by its distance only, not by
// its brightness, so one highlight among the samples does not give the point its colour. NaN when
// there are none.
Vec2 chromaNearPoint(const samples::SampleStore& store, const samples::ChartBins& cb,
                     const Vec2& st, int count, Scratch& s) {
  auto& near = s.binCandidates;
  near.clear();
  const int cx = cb.cellX(st.x()), cy = cb.cellY(st.y());
  for (int y = std::max(0, cy - 1); y <= std::min(cb.gridSize - 1, cy + 1); ++y)
    for (int x = std::max(0, cx - 1); x <= std::min(cb.gridSize - 1, cx + 1); ++x)
      for (const samples::BinEntry& e : cb.cell(x, y)) {
        if (e.filled) continue;
        for (uint32_t i = e.first; i < e.first + e.count; ++i) {
          const samples::BinnedSample& bs = cb.samples[i];
          if (store.sourceWeight(bs.source) <= 0.0f) continue;
          near.push_back(
              {i, 0, 0.0, (cb.st(bs) - st).squaredNorm(), Vec2::Zero(), 0.0, Vec3::Zero()});
        }
      }
  if (near.empty()) return Vec2::Constant(std::numeric_limits<double>::quiet_NaN());
  const size_t keep = std::min(near.size(), size_t(std::max(1, count)));
  std::partial_sort(near.begin(), near.begin() + keep, near.end(),
                    [](const Candidate& a, const Candidate& b) {
                      return a.domainDistance2 < b.domainDistance2 ||
                             (a.domainDistance2 == b.domainDistance2 && a.index < b.index);
                    });
  double mean = 0.0;
  for (size_t i = 0; i < keep; ++i) mean += std::sqrt(near[i].domainDistance2);
  const double radius = std::max(2.0 * mean / keep, 1e-9);
  Vec2 sum = Vec2::Zero();
  double wsum = 0.0;
  for (size_t i = 0; i < keep; ++i) {
    const samples::BinnedSample& bs = cb.samples[near[i].index];
    const Vec3 yiq = rgbToYiq(Vec3(bs.rgb[0], bs.rgb[1], bs.rgb[2]));
    if (!(yiq.x() > 1e-9)) continue;  // black: no chromaticity
    const double w =
        tricube(std::sqrt(near[i].domainDistance2) / radius) * store.sourceWeight(bs.source);
    sum += w * yiq.tail<2>() / yiq.x();
    wsum += w;
  }
  if (!(wsum > 0.0)) return Vec2::Constant(std::numeric_limits<double>::quiet_NaN());
  return sum / wsum;
}

// Step 3 of the header, on the gathered candidates; nullopt if none carries weight.
std::optional<Vec3> fit(const samples::SampleStore& store, const samples::ChartBins& cb,
                        const Vec2& st, const Vec2& queryProjected, int k, bool yiq,
                        int chromaSamples, bool linear, Scratch& s) {
  auto& cands = s.candidates;
  if (cands.empty()) return std::nullopt;
  // The direction fit: the samples of the k nearest directions, in a tricube kernel of radius
  // twice their mean distance (the seed's rule), times each direction's fade (see the header).
  double meanDistance = 0.0, meanDomain = 0.0;
  int inFit = 0;
  for (const Candidate& c : cands) {
    if (c.binRank < k) {
      meanDistance += (c.projected - queryProjected).norm();
      meanDomain += std::sqrt(c.domainDistance2);
      ++inFit;
    }
  }
  if (inFit == 0) return std::nullopt;
  const double radius = std::max(2.0 * meanDistance / inFit, kMinKernelRadius);
  // And samples nearer the point count more (a tricube of twice their mean domain distance):
  // each direction's k samples surround the point, and weighting them by distance interpolates
  // over the surface instead of averaging a patch of it (it matters for textures).
  const double domainRadius = std::max(2.0 * meanDomain / inFit, 1e-12);
  const double nearest = s.angles.front();
  const double next =
      s.angles.size() > size_t(k) ? s.angles[size_t(k)] : std::numeric_limits<double>::infinity();
  const double farSpan = (kFarRatioPerK * (k - 1)) * nearest;
  auto fade = [&](double angle) {
    double f = std::isfinite(next) && next > 0.0 ? tricube(angle / next) : 1.0;
    if (angle > nearest) f *= farSpan > 0.0 ? tricube((angle - nearest) / farSpan) : 0.0;
    return std::max(f, 1e-9);  // never 0: a lone direction still answers
  };
  thread_local std::vector<Vec2> x;
  thread_local std::vector<double> w;
  thread_local std::vector<Vec3> values;
  x.resize(cands.size());
  w.resize(cands.size());
  values.resize(cands.size());
  for (size_t i = 0; i < cands.size(); ++i) {
    Candidate& c = cands[i];
    x[i] = (c.projected - queryProjected) / radius;
    const float sourceWeight = store.sourceWeight(cb.samples[c.index].source);
    c.weight = c.binRank < k
                   ? tricube(x[i].norm()) * fade(c.binCost) *
                         std::max(tricube(std::sqrt(c.domainDistance2) / domainRadius), 1e-9) *
                         sourceWeight
                   : 0.0;
    w[i] = c.weight;
    values[i] = yiq ? rgbToYiq(c.colour) : c.colour;
  }
  bool any = false;
  for (double wi : w) any = any || wi > 0.0;
  if (!any) return std::nullopt;
  Vec3 result = fitAtQuery(cands, x, w, values, linear);
  if (!yiq) return result;

  // Chroma from the samples closest on the surface, whatever their direction.
  const Vec2 chromaticity = chromaNearPoint(store, cb, st, chromaSamples, s);
  if (chromaticity.allFinite()) result.tail<2>() = std::max(result.x(), 0.0) * chromaticity;
  // Intensity and chroma come from different samples; their mix can leave the RGB cube below 0.
  return Vec3(yiqToRgb(result).cwiseMax(0.0));
}

std::unique_ptr<ChartTable> buildChartTable(const samples::ChartBins& cb) {
  auto table = std::make_unique<ChartTable>();
  table->samplesData = cb.samples.data();
  table->sampleCount = cb.samples.size();
  table->entryCount = cb.entries.size();
  table->fillCount = cb.fillRefs.size();
  for (const samples::BinnedSample& bs : cb.samples) table->sources.push_back(bs.source);
  std::sort(table->sources.begin(), table->sources.end());
  table->sources.erase(std::unique(table->sources.begin(), table->sources.end()),
                       table->sources.end());
  const int n = cb.gridSize;
  table->cellStart.assign(size_t(n) * n + 1, 0);
  std::vector<const samples::BinEntry*> window;
  std::vector<uint32_t> fill;
  for (int cy = 0; cy < n; ++cy)
    for (int cx = 0; cx < n; ++cx) {
      window.clear();
      for (int y = std::max(0, cy - 1); y <= std::min(n - 1, cy + 1); ++y)
        for (int x = std::max(0, cx - 1); x <= std::min(n - 1, cx + 1); ++x)
          for (const samples::BinEntry& e : cb.cell(x, y)) window.push_back(&e);
      std::stable_sort(
          window.begin(), window.end(),
          [](const samples::BinEntry* a, const samples::BinEntry* b) { return a->bin < b->bin; });
      for (size_t i = 0; i < window.size();) {
        size_t j = i;
        WindowBin wb{};
        wb.bin = window[i]->bin;
        wb.rangeBegin = uint32_t(table->ranges.size());
        fill.clear();
        for (; j < window.size() && window[j]->bin == wb.bin; ++j) {
          const samples::BinEntry& e = *window[j];
          if (!e.filled) {
            table->ranges.push_back({e.first, e.first + e.count});
            continue;
          }
          for (uint32_t r = 0; r < e.count; ++r) {
            const uint32_t index = cb.fillRefs[e.first + r];
            const Vec2 p = cb.st(cb.samples[index]);
            if (std::abs(cb.cellX(p.x()) - cx) > 1 || std::abs(cb.cellY(p.y()) - cy) > 1)
              fill.push_back(index);
          }
        }
        wb.rangeEnd = uint32_t(table->ranges.size());
        std::sort(fill.begin(), fill.end());
        fill.erase(std::unique(fill.begin(), fill.end()), fill.end());
        wb.fillBegin = uint32_t(table->fill.size());
        table->fill.insert(table->fill.end(), fill.begin(), fill.end());
        wb.fillEnd = uint32_t(table->fill.size());
        // The cone: the mean direction and the farthest sample from it.
        Vec3 sum = Vec3::Zero();
        auto each = [&](auto&& f) {
          for (uint32_t r = wb.rangeBegin; r < wb.rangeEnd; ++r)
            for (uint32_t k = table->ranges[r].first; k < table->ranges[r].second; ++k) f(k);
          for (uint32_t r = wb.fillBegin; r < wb.fillEnd; ++r) f(table->fill[r]);
        };
        each([&](uint32_t k) { sum += directions::decodeOctahedral(cb.samples[k].direction); });
        if (sum.norm() > 1e-9) {
          wb.axis = sum.normalized();
          double widest = 0.0;
          each([&](uint32_t k) {
            widest = std::max(
                widest, (directions::decodeOctahedral(cb.samples[k].direction) - wb.axis).norm());
          });
          wb.coneChord = widest + 1e-9;
        } else {
          wb.axis = Vec3::UnitX();
          wb.coneChord = 3.0;  // no bound
        }
        table->windowBins.push_back(wb);
        i = j;
      }
      table->cellStart[size_t(cy) * n + cx + 1] = uint32_t(table->windowBins.size());
    }
  return table;
}

// The fast counterpart of gatherInto: the same candidates, in the same order.
int gatherFast(const samples::SampleStore& store, const ChartTable& table, int chart,
               const Vec2& st, const Vec3& outgoing, const manifold::Frame& frame, int k,
               int directionsWanted, Scratch& s) {
  s.candidates.clear();
  s.angles.clear();
  const samples::ChartBins& cb = store.chart(chart);
  if (cb.gridSize == 0) return 0;
  const int cell = cb.cellY(st.y()) * cb.gridSize + cb.cellX(st.x());
  const WindowBin* wbs = table.windowBins.data() + table.cellStart[size_t(cell)];
  const uint32_t count = table.cellStart[size_t(cell) + 1] - table.cellStart[size_t(cell)];
  if (count == 0) return 0;
  // Hidden sources, looked up once per query rather than per sample.
  auto& hidden = s.hidden;
  bool anyHidden = false;
  for (samples::SourceId src : table.sources)
    if (store.sourceWeight(src) <= 0.0f) {
      if (hidden.size() <= src) hidden.resize(size_t(src) + 1, 0);
      hidden[src] = 1;
      anyHidden = true;
    }

  auto& order = s.order;
  order.resize(count);
  auto& bound = s.bounds;
  bound.resize(count);
  for (uint32_t i = 0; i < count; ++i) {
    order[i] = i;
    bound[i] = (wbs[i].axis - outgoing).norm() - wbs[i].coneChord;
  }
  std::sort(order.begin(), order.end(), [&](uint32_t a, uint32_t b) {
    return bound[a] < bound[b] || (bound[a] == bound[b] && a < b);
  });

  // Looks at one bin: its k visible samples closest to the point, closest first, into s.nearest
  // (k slots per looked-at bin), and its group record.
  const size_t kk = size_t(k);
  s.groups.clear();
  s.nearest.clear();
  auto look = [&](uint32_t w) {
    const WindowBin& wb = wbs[w];
    const size_t base = s.nearest.size();
    s.nearest.resize(base + kk);
    Near* best = s.nearest.data() + base;
    size_t have = 0;
    auto consider = [&](uint32_t index) {
      const samples::BinnedSample& bs = cb.samples[index];
      const double d2 = (cb.st(bs) - st).squaredNorm();
      if (have == kk && !closerOnSurface(d2, index, best[kk - 1].d2, best[kk - 1].index)) return;
      if (anyHidden && bs.source < hidden.size() && hidden[bs.source]) return;
      size_t at = have < kk ? have++ : kk - 1;
      while (at > 0 && closerOnSurface(d2, index, best[at - 1].d2, best[at - 1].index)) {
        best[at] = best[at - 1];
        --at;
      }
      best[at] = {d2, index};
    };
    for (uint32_t r = wb.rangeBegin; r < wb.rangeEnd; ++r)
      for (uint32_t i = table.ranges[r].first; i < table.ranges[r].second; ++i) consider(i);
    for (uint32_t r = wb.fillBegin; r < wb.fillEnd; ++r) consider(table.fill[r]);
    s.nearest.resize(base + have);
    if (have == 0) return;
    BinGroup g{wb.bin,
               uint32_t(base),
               uint32_t(base + have),
               best[0].index,
               best[0].d2,
               0.0,
               directions::decodeOctahedral(cb.samples[best[0].index].direction)};
    g.chord = (g.direction - outgoing).norm();
    s.groups.push_back(g);
  };

  // Clusters the looked-at bins as gatherInto does; true once the directions chosen can no
  // longer change. Every bin not looked at has a chord of at least `next` (its bound); a bin
  // joins a direction only within sameChord of that direction's seed, and a direction's chord
  // (its representative's) is at least its seed's. So every direction whose chord is at most
  // next - sameChord has its seed and all its members among the looked-at bins, exactly as in
  // gatherInto, and every other direction there has a larger chord. Once directionsWanted such
  // directions are found they are the nearest, with the same members.
  const SameDirection sameDirection(store.bins());
  const double sameChord = sameDirection.chord() + 1e-9;
  auto cluster = [&] {
    s.sortedGroups.resize(s.groups.size());
    for (uint32_t i = 0; i < s.groups.size(); ++i) s.sortedGroups[i] = i;
    clusterBins(cb, outgoing, sameDirection, s.sortedGroups, s);
  };
  const size_t wanted = size_t(directionsWanted);
  for (uint32_t i = 0; i < count;) {
    look(order[i++]);
    const double next = i < count ? bound[order[i]] : std::numeric_limits<double>::infinity();
    if (std::isinf(next)) {
      cluster();
      break;
    }
    const double settled = next - sameChord;
    size_t ready = 0;  // a cheap necessary condition first: enough bins that near
    for (const BinGroup& g : s.groups) ready += g.chord <= settled;
    if (ready < wanted) continue;
    cluster();
    if (s.clusterCount >= wanted && s.clusters[wanted - 1].chord <= settled) break;
  }
  if (anyHidden)
    for (samples::SourceId src : table.sources)
      if (src < hidden.size()) hidden[src] = 0;
  if (s.groups.empty()) return 0;

  int rank = 0;
  for (size_t c = 0; c < s.clusterCount && rank < directionsWanted; ++c, ++rank) {
    const Cluster& cl = s.clusters[c];
    s.angles.push_back(cl.angle);
    // The direction's k samples closest to the point: the best of its bins' k closest.
    auto& merged = s.merged;
    merged.clear();
    for (uint32_t gi : cl.members)
      for (uint32_t i = s.groups[gi].begin; i < s.groups[gi].end; ++i)
        merged.push_back(s.nearest[i]);
    const size_t keep = std::min(merged.size(), kk);
    std::partial_sort(
        merged.begin(), merged.begin() + keep, merged.end(),
        [](const Near& a, const Near& b) { return closerOnSurface(a.d2, a.index, b.d2, b.index); });
    for (size_t i = 0; i < keep; ++i) {
      const samples::BinnedSample& bs = cb.samples[merged[i].index];
      const Vec3 local = frame.toLocal(directions::decodeOctahedral(bs.direction));
      if (1.0 + local.y() < 1e-3) continue;  // as in gatherInto
      s.candidates.push_back({merged[i].index, rank, cl.angle, merged[i].d2,
                              Vec2(local.x(), local.z()) / (1.0 + local.y()), 0.0,
                              Vec3(bs.rgb[0], bs.rgb[1], bs.rgb[2])});
    }
  }
  return rank;
}

// The three queries, on either gather.
template <class Gather>
std::optional<Vec3> radianceInChartWith(const samples::SampleStore& store, int chart,
                                        const Vec2& st, const Vec3& outgoing,
                                        const ReconstructOptions& options, Gather&& gather) {
  const int k = std::max(1, options.samplesPerDirection);
  const auto frame = store.atlas().frame(chart, st);
  if (!frame) return std::nullopt;
  Scratch& s = scratch();
  if (gather(*frame, k, std::max(k + 1, options.directionBins), s) == 0) return std::nullopt;
  return fit(store, store.chart(chart), st, manifold::stereographic(*frame, outgoing), k,
             options.yiq, options.chromaSamples, options.fit == FitModel::Linear, s);
}

template <class InChart>
std::optional<Vec3> radianceWith(const samples::SampleStore& store, const subd::PtexCoord& p,
                                 InChart&& inChart) {
  const manifold::Atlas& atlas = store.atlas();
  const manifold::ChartPoints charts = atlas.chartsAt(manifold::cornerFromPtex(atlas.mesh(), p));
  Vec3 sum = Vec3::Zero();
  double weight = 0.0;
  for (const manifold::ChartPoint& cp : charts) {
    if (cp.weight <= 0.0) continue;
    if (auto c = inChart(cp.chart, cp.st)) {
      sum += cp.weight * *c;
      weight += cp.weight;
    }
  }
  if (weight > 0.0) return Vec3(sum / weight);
  // The charts that carry the point have nothing near it; one that barely reaches it might.
  for (const manifold::ChartPoint& cp : charts)
    if (cp.weight <= 0.0)
      if (auto c = inChart(cp.chart, cp.st)) return c;
  return std::nullopt;
}

template <class Gather>
std::vector<GatheredSample> gatherWith(const samples::SampleStore& store, int chart, const Vec2& st,
                                       const Vec3& outgoing, const ReconstructOptions& options,
                                       Gather&& gather) {
  std::vector<GatheredSample> out;
  const int k = std::max(1, options.samplesPerDirection);
  const auto frame = store.atlas().frame(chart, st);
  if (!frame) return out;
  Scratch& s = scratch();
  if (gather(*frame, k, std::max(k + 1, options.directionBins), s) == 0) return out;
  fit(store, store.chart(chart), st, manifold::stereographic(*frame, outgoing), k, options.yiq,
      options.chromaSamples, options.fit == FitModel::Linear, s);
  for (const Candidate& c : s.candidates)
    out.push_back({c.index, c.binRank, std::sqrt(c.domainDistance2), c.projected, c.weight});
  return out;
}

}  // namespace

Reconstructor::Reconstructor(const samples::SampleStore& store)
    : store_(&store), tables_(std::make_shared<detail::ChartTables>(store.atlas().chartCount())) {}

const detail::ChartTable& Reconstructor::chartTable(int chart) const {
  const samples::ChartBins& cb = store_->chart(chart);
  std::atomic<const ChartTable*>& slot = tables_->slots[size_t(chart)];
  const ChartTable* table = slot.load(std::memory_order_acquire);
  if (table && table->builtFrom(cb)) return *table;
  std::lock_guard lock(tables_->mutex);
  table = slot.load(std::memory_order_relaxed);
  if (table && table->builtFrom(cb)) return *table;
  tables_->owned.push_back(buildChartTable(cb));
  slot.store(tables_->owned.back().get(), std::memory_order_release);
  return *tables_->owned.back();
}

std::optional<Vec3> Reconstructor::radianceInChart(int chart, const Vec2& st, const Vec3& outgoing,
                                                   const ReconstructOptions& options) const {
  const ChartTable& table = chartTable(chart);
  return radianceInChartWith(*store_, chart, st, outgoing, options,
                             [&](const manifold::Frame& frame, int k, int wanted, Scratch& s) {
                               return gatherFast(*store_, table, chart, st, outgoing, frame, k,
                                                 wanted, s);
                             });
}

std::optional<Vec3> Reconstructor::radiance(const subd::PtexCoord& p, const Vec3& outgoing,
                                            const ReconstructOptions& options) const {
  return radianceWith(*store_, p, [&](int chart, const Vec2& st) {
    return radianceInChart(chart, st, outgoing, options);
  });
}

std::vector<GatheredSample> Reconstructor::gather(int chart, const Vec2& st, const Vec3& outgoing,
                                                  const ReconstructOptions& options) const {
  const ChartTable& table = chartTable(chart);
  return gatherWith(*store_, chart, st, outgoing, options,
                    [&](const manifold::Frame& frame, int k, int wanted, Scratch& s) {
                      return gatherFast(*store_, table, chart, st, outgoing, frame, k, wanted, s);
                    });
}

std::optional<Vec3> ReferenceReconstructor::radianceInChart(
    int chart, const Vec2& st, const Vec3& outgoing, const ReconstructOptions& options) const {
  return radianceInChartWith(*store_, chart, st, outgoing, options,
                             [&](const manifold::Frame& frame, int k, int wanted, Scratch& s) {
                               return gatherReference(*store_, chart, st, outgoing, frame, k,
                                                      wanted, s);
                             });
}

std::optional<Vec3> ReferenceReconstructor::radiance(const subd::PtexCoord& p, const Vec3& outgoing,
                                                     const ReconstructOptions& options) const {
  return radianceWith(*store_, p, [&](int chart, const Vec2& st) {
    return radianceInChart(chart, st, outgoing, options);
  });
}

std::vector<GatheredSample> ReferenceReconstructor::gather(
    int chart, const Vec2& st, const Vec3& outgoing, const ReconstructOptions& options) const {
  return gatherWith(*store_, chart, st, outgoing, options,
                    [&](const manifold::Frame& frame, int k, int wanted, Scratch& s) {
                      return gatherReference(*store_, chart, st, outgoing, frame, k, wanted, s);
                    });
}

std::optional<Vec3> Reconstructor::nearestSample(int chart, const Vec2& st,
                                                 const Vec3& outgoing) const {
  const samples::ChartBins& cb = store_->chart(chart);
  if (cb.gridSize == 0) return std::nullopt;
  const int bin = store_->bins().nearest(outgoing);
  const int cx = cb.cellX(st.x()), cy = cb.cellY(st.y());
  for (const samples::BinEntry& e : cb.cell(cx, cy)) {
    if (e.bin != bin) continue;
    double best = std::numeric_limits<double>::infinity();
    const samples::BinnedSample* found = nullptr;
    cb.forEachSample(e, [&](uint32_t i) {
      const samples::BinnedSample& bs = cb.samples[i];
      if (store_->sourceWeight(bs.source) <= 0.0f) return;
      const double d2 = (cb.st(bs) - st).squaredNorm();
      if (d2 < best) {
        best = d2;
        found = &bs;
      }
    });
    if (found) return Vec3(found->rgb[0], found->rgb[1], found->rgb[2]);
  }
  return std::nullopt;
}

}  // namespace aspect::reconstruct
