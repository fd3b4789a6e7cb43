#include "aspect/reconstruct/reconstructor.h"

#include <Eigen/Cholesky>

#include <algorithm>
#include <cmath>

#include "aspect/reconstruct/yiq.h"

namespace aspect::reconstruct {
namespace {

// Below this many stereographic units (about 0.01 degrees) two directions are the same: the
// kernel radius never shrinks under it, so a query that lands on a sample is not singular.
constexpr double kMinKernelRadius = 1e-4;
// A fit whose normal matrix is this badly conditioned falls back to the weighted mean.
constexpr double kMinPivotRatio = 1e-3;

double tricube(double x) {
  if (x >= 1.0) return 0.0;
  const double a = 1.0 - x * x * x;
  return a * a * a;
}

struct Candidate {
  uint32_t index;
  int binRank;
  double binCost;  // its bin's rank cost (see gatherInto)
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
  uint32_t begin, end;      // into the BinRef list
  uint32_t representative;  // its sample closest to the point
  double cost;              // how well the representative matches (see gatherInto)
  double bound;             // a lower bound of the cost, from the bin's centre
};

// Per-thread scratch, so concurrent queries never share buffers and none allocates once warm.
struct Scratch {
  std::vector<BinRef> refs, sortedRefs;
  std::vector<BinGroup> groups;
  std::vector<int> groupOf;  // per bin: its group, or -1
  std::vector<double> bestCosts;
  std::vector<Candidate> binCandidates;
  std::vector<uint32_t> fillIndices;
  std::vector<Candidate> candidates;
};

Scratch& scratch() {
  thread_local Scratch s;
  return s;
}

// Steps 1 and 2 of the header: fills `out` with the gathered samples, projected into `frame`.
// Returns the number of bins that contributed.
int gatherInto(const samples::SampleStore& store, int chart, const Vec2& st, const Vec3& outgoing,
               const manifold::Frame& frame, int k, int binsWanted, double domainPenalty,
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
      s.groups.push_back({r.bin, 0, 0, 0, 0.0, 0.0});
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

  // Rank the bins by how well their closest sample matches: the chord of its angle from the
  // query direction (monotone in the angle, and cheaper) plus the domain penalty times its
  // squared distance. Only the closest sample is looked at here; the k are collected below for
  // the few bins that are used. Every sample of a bin lies within one neighbour spacing of its
  // centre, so the bin's centre bounds its cost from below: bins are visited nearest centre
  // first, and once that bound passes the cost of enough visited bins (twice those wanted, as
  // some are passed over as repeats below) the rest cannot be among the chosen.
  const double binRadius = std::acos(std::clamp(bins.neighbourCosine(), -1.0, 1.0));
  for (BinGroup& g : s.groups) {
    const double angle = std::acos(std::clamp(bins.centre(g.bin).dot(outgoing), -1.0, 1.0));
    g.bound = 2.0 * std::sin(0.5 * std::max(0.0, angle - binRadius));
  }
  std::sort(s.groups.begin(), s.groups.end(), [](const BinGroup& a, const BinGroup& b) {
    return a.bound < b.bound || (a.bound == b.bound && a.bin < b.bin);
  });
  const size_t enough = size_t(2 * binsWanted + 2);
  auto& bestCosts = s.bestCosts;  // a max-heap of the `enough` smallest costs so far
  bestCosts.clear();
  for (BinGroup& g : s.groups) {
    g.cost = std::numeric_limits<double>::infinity();
    if (bestCosts.size() >= enough && g.bound > bestCosts.front()) continue;  // cannot win
    double best = std::numeric_limits<double>::infinity();
    uint32_t bestIndex = 0;
    for (uint32_t r = g.begin; r < g.end; ++r)
      cb.forEachSample(*s.sortedRefs[r].entry, [&](uint32_t index) {
        const samples::BinnedSample& bs = cb.samples[index];
        const double d2 = (cb.st(bs) - st).squaredNorm();
        if (d2 < best || (d2 == best && index < bestIndex)) {
          if (store.sourceWeight(bs.source) <= 0.0f) return;
          best = d2;
          bestIndex = index;
        }
      });
    g.representative = bestIndex;
    if (!std::isfinite(best)) continue;  // only hidden sources here
    const Vec3 d = directions::decodeOctahedral(cb.samples[bestIndex].direction);
    g.cost = (d - outgoing).norm() + domainPenalty * best;
    if (bestCosts.size() < enough) {
      bestCosts.push_back(g.cost);
      std::push_heap(bestCosts.begin(), bestCosts.end());
    } else if (g.cost < bestCosts.front()) {
      std::pop_heap(bestCosts.begin(), bestCosts.end());
      bestCosts.back() = g.cost;
      std::push_heap(bestCosts.begin(), bestCosts.end());
    }
  }
  std::sort(s.groups.begin(), s.groups.end(), [](const BinGroup& a, const BinGroup& b) {
    return a.cost < b.cost || (a.cost == b.cost && a.bin < b.bin);
  });

  // A view's samples around one point share a direction, but where that direction crosses a bin
  // boundary they fall into two bins; bins whose closest samples point within half a bin spacing
  // of a better-ranked bin's are the same direction, not another one, and are skipped.
  const double sameDirection = std::cos(0.5 * std::acos(store.bins().neighbourCosine()));
  thread_local std::vector<Vec3> chosen;
  chosen.clear();
  auto closer = [](const Candidate& a, const Candidate& b) {
    return a.domainDistance2 < b.domainDistance2 ||
           (a.domainDistance2 == b.domainDistance2 && a.index < b.index);
  };
  int rank = 0;
  for (const BinGroup& g : s.groups) {
    if (rank >= binsWanted || !std::isfinite(g.cost)) break;
    const Vec3 rd = directions::decodeOctahedral(cb.samples[g.representative].direction);
    bool repeat = false;
    for (const Vec3& c : chosen) repeat = repeat || c.dot(rd) > sameDirection;
    if (repeat) continue;
    chosen.push_back(rd);
    // The bin's k samples closest to the point. A filled pair may reference a sample that one of
    // the nine cells holds directly, and filled pairs of neighbouring cells often reference the
    // same samples; each sample counts once.
    s.binCandidates.clear();
    s.fillIndices.clear();
    auto add = [&](uint32_t index) {
      const samples::BinnedSample& bs = cb.samples[index];
      if (store.sourceWeight(bs.source) <= 0.0f) return;
      s.binCandidates.push_back(
          {index, rank, g.cost, (cb.st(bs) - st).squaredNorm(), Vec2::Zero(), 0.0, Vec3::Zero()});
    };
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
    std::sort(s.fillIndices.begin(), s.fillIndices.end());
    s.fillIndices.erase(std::unique(s.fillIndices.begin(), s.fillIndices.end()),
                        s.fillIndices.end());
    for (uint32_t index : s.fillIndices) add(index);
    if (s.binCandidates.size() > size_t(k))
      std::nth_element(s.binCandidates.begin(), s.binCandidates.begin() + k, s.binCandidates.end(),
                       closer);
    std::sort(s.binCandidates.begin(),
              s.binCandidates.begin() + std::min(s.binCandidates.size(), size_t(k)), closer);
    const size_t keep = std::min(s.binCandidates.size(), size_t(k));
    for (size_t i = 0; i < keep; ++i) {
      Candidate c = s.binCandidates[i];
      const samples::BinnedSample& bs = cb.samples[c.index];
      const Vec3 local = frame.toLocal(directions::decodeOctahedral(bs.direction));
      // Directions at the far pole of the projection (straight into the surface) cannot be
      // placed in the plane; they carry no information about an outward view anyway.
      if (1.0 + local.y() < 1e-3) continue;
      c.projected = Vec2(local.x(), local.z()) / (1.0 + local.y());
      c.colour = Vec3(bs.rgb[0], bs.rgb[1], bs.rgb[2]);
      s.candidates.push_back(c);
    }
    ++rank;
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
  // The direction fit: the samples of the k nearest bins, in a tricube kernel of radius twice
  // their mean distance (the seed's rule). Each bin's weight also fades with its rank cost
  // toward the cost of the next bin (rank k), tricube(cost / next cost), so a bin has faded out
  // by the time it drops out of the k nearest and the blend changes continuously as the point
  // or the eye moves (Buehler et al.'s rule for the Unstructured Lumigraph).
  double meanDistance = 0.0, meanDomain = 0.0, nextCost = std::numeric_limits<double>::infinity();
  int inFit = 0;
  for (const Candidate& c : cands) {
    if (c.binRank < k) {
      meanDistance += (c.projected - queryProjected).norm();
      meanDomain += std::sqrt(c.domainDistance2);
      ++inFit;
    } else if (c.binRank == k) {
      nextCost = c.binCost;
    }
  }
  if (inFit == 0) return std::nullopt;
  const double radius = std::max(2.0 * meanDistance / inFit, kMinKernelRadius);
  // And samples nearer the point count more (a tricube of twice their mean domain distance):
  // each bin's k samples surround the point, and weighting them by distance interpolates over
  // the surface instead of averaging a patch of it (it matters for textures).
  const double domainRadius = std::max(2.0 * meanDomain / inFit, 1e-12);
  auto binFade = [&](double cost) {
    if (!std::isfinite(nextCost) || nextCost <= 0.0) return 1.0;
    return std::max(tricube(cost / nextCost), 1e-9);  // never 0: a lone bin still answers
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
                   ? tricube(x[i].norm()) * binFade(c.binCost) *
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

}  // namespace

Reconstructor::Reconstructor(const samples::SampleStore& store) : store_(&store) {}

std::optional<Vec3> Reconstructor::radianceInChart(int chart, const Vec2& st, const Vec3& outgoing,
                                                   const ReconstructOptions& options) const {
  const int k = std::max(1, options.samplesPerDirection);
  const auto frame = store_->atlas().frame(chart, st);
  if (!frame) return std::nullopt;
  Scratch& s = scratch();
  if (gatherInto(*store_, chart, st, outgoing, *frame, k, std::max(k + 1, options.directionBins),
                 options.domainPenalty, s) == 0)
    return std::nullopt;
  return fit(*store_, store_->chart(chart), st, manifold::stereographic(*frame, outgoing), k,
             options.yiq, options.chromaSamples, options.fit == FitModel::Linear, s);
}

std::optional<Vec3> Reconstructor::radiance(const subd::PtexCoord& p, const Vec3& outgoing,
                                            const ReconstructOptions& options) const {
  const manifold::Atlas& atlas = store_->atlas();
  const manifold::ChartPoints charts = atlas.chartsAt(manifold::cornerFromPtex(atlas.mesh(), p));
  Vec3 sum = Vec3::Zero();
  double weight = 0.0;
  for (const manifold::ChartPoint& cp : charts) {
    if (cp.weight <= 0.0) continue;
    if (auto c = radianceInChart(cp.chart, cp.st, outgoing, options)) {
      sum += cp.weight * *c;
      weight += cp.weight;
    }
  }
  if (weight > 0.0) return Vec3(sum / weight);
  // The charts that carry the point have nothing near it; one that barely reaches it might.
  for (const manifold::ChartPoint& cp : charts)
    if (cp.weight <= 0.0)
      if (auto c = radianceInChart(cp.chart, cp.st, outgoing, options)) return c;
  return std::nullopt;
}

std::vector<GatheredSample> Reconstructor::gather(int chart, const Vec2& st, const Vec3& outgoing,
                                                  const ReconstructOptions& options) const {
  std::vector<GatheredSample> out;
  const int k = std::max(1, options.samplesPerDirection);
  const auto frame = store_->atlas().frame(chart, st);
  if (!frame) return out;
  Scratch& s = scratch();
  if (gatherInto(*store_, chart, st, outgoing, *frame, k, std::max(k + 1, options.directionBins),
                 options.domainPenalty, s) == 0)
    return out;
  fit(*store_, store_->chart(chart), st, manifold::stereographic(*frame, outgoing), k, options.yiq,
      options.chromaSamples, options.fit == FitModel::Linear, s);
  for (const Candidate& c : s.candidates)
    out.push_back({c.index, c.binRank, std::sqrt(c.domainDistance2), c.projected, c.weight});
  return out;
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
