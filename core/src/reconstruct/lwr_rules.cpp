#include "lwr_rules.h"

#include <Eigen/Cholesky>

#include <algorithm>
#include <cmath>

#include "aspect/reconstruct/yiq.h"

namespace aspect::reconstruct::detail {

float cornerDensity(const samples::SampleStore& store, const samples::ChartBins& cb, uint16_t bin,
                    int X, int Y, bool skipHidden) {
  const int n = cb.gridSize;
  const Vec2 corner = cb.lo + Vec2(X * cb.cellSize.x(), Y * cb.cellSize.y());
  const Vec2 inverse(1.0 / cb.cellSize.x(), 1.0 / cb.cellSize.y());
  double sum = 0.0;
  for (int y = std::max(0, Y - 1); y <= std::min(n - 1, Y); ++y)
    for (int x = std::max(0, X - 1); x <= std::min(n - 1, X); ++x)
      for (const samples::BinEntry& e : cb.cell(x, y)) {
        if (e.bin != bin || e.filled) continue;
        for (uint32_t i = e.first; i < e.first + e.count; ++i) {
          const samples::BinnedSample& s = cb.samples[i];
          if (skipHidden && store.sourceWeight(s.source) <= 0.0f) continue;
          const Vec2 r = (cb.st(s) - corner).cwiseProduct(inverse);
          const double r2 = r.squaredNorm();
          if (r2 < 1.0) sum += (1.0 - r2) * (1.0 - r2);
        }
      }
  return float(sum);
}

Vec2 cellFraction(const samples::ChartBins& cb, const Vec2& st) {
  return {std::clamp((st.x() - cb.lo.x()) / cb.cellSize.x() - cb.cellX(st.x()), 0.0, 1.0),
          std::clamp((st.y() - cb.lo.y()) / cb.cellSize.y() - cb.cellY(st.y()), 0.0, 1.0)};
}

SameDirection SameDirection::of(const directions::IcosahedralBins& bins) {
  // Two transcendental calls per query add up; the bins rarely change between queries.
  thread_local double cachedCosine = 2.0;
  thread_local SameDirection cached;
  if (bins.neighbourCosine() != cachedCosine) {
    cachedCosine = bins.neighbourCosine();
    cached.anyCosine = std::cos(0.5 * std::acos(bins.neighbourCosine()));
    cached.viewCosine = std::min(cached.anyCosine, std::cos(kSameViewDegrees * kPi / 180.0));
  }
  return cached;
}

std::optional<manifold::Frame> chartFrame(const manifold::Atlas& atlas, int chart, const Vec2& st,
                                          const Vec3* normal) {
  if (normal)
    if (auto f = atlas.frameWithNormal(chart, *normal)) return f;
  return atlas.frame(chart, st);
}

// The mean chromaticity (I and Q per unit of Y) of the `count` samples nearest st in the nine
// cells around it (all bins, direct entries only), weighted by a tricube of radius twice their
// mean distance (reconstructor.h says why relative chroma, and why not by brightness).
Vec2 chromaNearPoint(const samples::SampleStore& store, const samples::ChartBins& cb,
                     const Vec2& st, int count) {
  thread_local std::vector<Near> near;
  near.clear();
  const int cx = cb.cellX(st.x()), cy = cb.cellY(st.y());
  for (int y = std::max(0, cy - 1); y <= std::min(cb.gridSize - 1, cy + 1); ++y)
    for (int x = std::max(0, cx - 1); x <= std::min(cb.gridSize - 1, cx + 1); ++x)
      for (const samples::BinEntry& e : cb.cell(x, y)) {
        if (e.filled) continue;
        for (uint32_t i = e.first; i < e.first + e.count; ++i) {
          const samples::BinnedSample& bs = cb.samples[i];
          if (store.sourceWeight(bs.source) <= 0.0f) continue;
          near.push_back({domainDistance2(cb, bs, st), i});
        }
      }
  const Vec2 none = Vec2::Constant(std::numeric_limits<double>::quiet_NaN());
  if (near.empty()) return none;
  const size_t keep = std::min(near.size(), size_t(std::max(1, count)));
  std::partial_sort(near.begin(), near.begin() + keep, near.end());
  double mean = 0.0;
  for (size_t i = 0; i < keep; ++i) mean += std::sqrt(near[i].d2);
  const double radius = std::max(2.0 * mean / keep, 1e-9);
  Vec2 sum = Vec2::Zero();
  double wsum = 0.0;
  for (size_t i = 0; i < keep; ++i) {
    const samples::BinnedSample& bs = cb.samples[near[i].index];
    const Vec3 yiq = rgbToYiq(Vec3(bs.rgb[0], bs.rgb[1], bs.rgb[2]));
    if (!(yiq.x() > 1e-9)) continue;  // black: no chromaticity
    const double w = tricube(std::sqrt(near[i].d2) / radius) * store.sourceWeight(bs.source);
    sum += w * yiq.tail<2>() / yiq.x();
    wsum += w;
  }
  if (!(wsum > 0.0)) return none;
  return sum / wsum;
}

AnswerScratch& answerScratch() {
  thread_local AnswerScratch s;
  return s;
}

namespace {

// Weighted linear regression at the origin of `x` (already centred on the query and scaled by
// the kernel radius); weighted mean when the fit is ill-conditioned. Clamped to the weighted
// samples' range.
Vec3 fitAtQuery(std::span<const Vec2> x, std::span<const double> w, std::span<const Vec3> values,
                bool linear) {
  Eigen::Matrix3d A = Eigen::Matrix3d::Zero();
  Eigen::Matrix3d B = Eigen::Matrix3d::Zero();  // columns: channels
  Vec3 lo = Vec3::Constant(std::numeric_limits<double>::infinity()), hi = -lo;
  Vec3 mean = Vec3::Zero();
  double wsum = 0.0;
  int used = 0;
  for (size_t i = 0; i < x.size(); ++i) {
    if (w[i] <= 0.0) continue;
    if (linear) {
      const Eigen::Vector3d row(1.0, x[i].x(), x[i].y());
      A += w[i] * row * row.transpose();
      B += w[i] * row * values[i].transpose();
    }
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

}  // namespace

std::optional<Vec3> answer(const samples::SampleStore& store, const samples::ChartBins& cb,
                           PointBins& point, const manifold::Frame& frame, const Vec2& st,
                           const Vec3& outgoing, const ReconstructOptions& options,
                           std::vector<GatheredSample>* gathered) {
  if (point.bins.empty()) return std::nullopt;
  AnswerScratch& s = answerScratch();
  const int k = point.k;
  const size_t wanted = size_t(std::max(k + 1, options.directionBins));
  const std::vector<BinRecord>& bins = point.bins;

  // Bins best-pointing first (by the chord of their closest sample's direction: the angle's
  // order without its rounding; ties by bin), by insertion (a window holds a few bins).
  s.order.resize(bins.size());
  for (uint32_t i = 0; i < bins.size(); ++i) {
    const std::pair<double, uint32_t> e{(bins[i].repDirection - outgoing).norm(), i};
    size_t at = i;
    for (; at > 0; --at) {
      const auto& prev = s.order[at - 1];
      if (!(e.first < prev.first || (e.first == prev.first && bins[i].bin < bins[prev.second].bin)))
        break;
      s.order[at] = prev;
    }
    s.order[at] = e;
  }
  // Directions: a bin joins the first direction it points the same way as, else starts one.
  const SameDirection& same = point.same;
  s.directions.clear();
  s.homes.resize(bins.size());
  for (size_t j = 0; j < s.order.size(); ++j) {
    const uint32_t i = s.order[j].second;
    const BinRecord& b = bins[i];
    size_t home = 0;
    for (; home < s.directions.size(); ++home) {
      const Direction& d = s.directions[home];
      const double cosine = d.seed.dot(b.repDirection);
      if (cosine > same.anyCosine || (b.repSource == d.seedSource && cosine > same.viewCosine))
        break;
    }
    if (home == s.directions.size())
      s.directions.push_back({b.repDirection, b.repSource, b.bin, i, 0.0, 0.0, 0.0, 0, i, 0, 0.0});
    Direction& d = s.directions[home];
    d.density += b.density;
    ++d.members;
    if (point.nears[b.nearBegin] < point.nears[bins[d.rep].nearBegin]) d.rep = i;
    s.homes[j] = uint32_t(home);
  }
  // Nearest first by their closest samples' directions (ties by their first bin).
  for (Direction& d : s.directions) d.chord = (bins[d.rep].repDirection - outgoing).norm();
  {
    // Members listed by direction, in the bins' order (only directions with several need it).
    uint32_t offset = 0;
    for (Direction& d : s.directions) {
      d.next = offset;
      offset += d.members;
    }
    s.members.resize(offset);
    for (size_t j = 0; j < s.order.size(); ++j)
      s.members[s.directions[s.homes[j]].next++] = s.order[j].second;
    for (Direction& d : s.directions) d.next -= d.members;
  }
  for (size_t i = 1; i < s.directions.size(); ++i) {
    const Direction d = s.directions[i];
    size_t at = i;
    for (; at > 0; --at) {
      const Direction& prev = s.directions[at - 1];
      if (!(d.chord < prev.chord || (d.chord == prev.chord && d.seedBin < prev.seedBin))) break;
      s.directions[at] = prev;
    }
    s.directions[at] = d;
  }
  const size_t gatheredDirections = std::min(s.directions.size(), wanted);
  for (size_t r = 0; r < gatheredDirections; ++r) {
    Direction& d = s.directions[r];
    d.angle = 2.0 * std::asin(std::min(1.0, 0.5 * d.chord));
  }

  // The samples: each direction's k closest to the point, from all its bins (the k nearest of
  // the union are among the union of each bin's k nearest).
  s.candidates.clear();
  const size_t fitted = std::min(size_t(k), gatheredDirections);
  const size_t collect = gathered ? gatheredDirections : fitted;
  for (size_t r = 0; r < collect; ++r) {
    const Direction& d = s.directions[r];
    const Near* near;
    size_t keep;
    if (d.members == 1) {
      const BinRecord& b = bins[d.first];
      near = point.nears.data() + b.nearBegin;
      keep = b.nearEnd - b.nearBegin;  // already the k nearest, nearest first
    } else {
      s.merged.clear();
      for (uint32_t m = d.next; m < d.next + d.members; ++m) {
        const BinRecord& b = bins[s.members[m]];
        s.merged.insert(s.merged.end(), point.nears.begin() + b.nearBegin,
                        point.nears.begin() + b.nearEnd);
      }
      keep = std::min(s.merged.size(), size_t(k));
      std::partial_sort(s.merged.begin(), s.merged.begin() + keep, s.merged.end());
      near = s.merged.data();
    }
    for (size_t i = 0; i < keep; ++i) {
      const samples::BinnedSample& bs = cb.samples[near[i].index];
      const Vec3 local = frame.toLocal(directions::decodeOctahedral(bs.direction));
      // Directions at the far pole of the projection (straight into the surface) cannot be
      // placed in the plane; they carry no information about an outward view anyway.
      if (1.0 + local.y() < 1e-3) continue;
      s.candidates.push_back({near[i].index, int(r), near[i].d2,
                              Vec2(local.x(), local.z()) / (1.0 + local.y()),
                              Vec3(bs.rgb[0], bs.rgb[1], bs.rgb[2]), 0.0});
    }
  }

  // The weights (reconstructor.h): the seed's kernel in the plane of directions, each
  // direction's fades and density, and within a direction its samples' domain weights, which sum
  // to one.
  const Vec2 q = manifold::stereographic(frame, outgoing);
  double meanDistance = 0.0;
  int inFit = 0;
  s.domainRadius.assign(fitted, 0.0);  // the mean domain distance, for now
  s.domainSum.assign(fitted, 0.0);
  s.count.assign(fitted, 0);
  s.x.resize(s.candidates.size());
  for (size_t i = 0; i < s.candidates.size(); ++i) {
    Candidate& c = s.candidates[i];
    if (size_t(c.rank) >= fitted) continue;
    meanDistance += (c.projected - q).norm();
    c.weight = std::sqrt(c.domainDistance2);  // the domain distance, for now
    s.domainRadius[size_t(c.rank)] += c.weight;
    ++s.count[size_t(c.rank)];
    ++inFit;
  }
  if (inFit == 0) return std::nullopt;
  const double radius = std::max(2.0 * meanDistance / inFit, kMinKernelRadius);
  double densest = 0.0;
  for (size_t r = 0; r < fitted; ++r) {
    if (s.count[r] > 0)
      s.domainRadius[r] = std::max(kDomainRadiusFactor * s.domainRadius[r] / s.count[r], 1e-12);
    densest = std::max(densest, s.directions[r].density);
  }
  for (Candidate& c : s.candidates)
    if (size_t(c.rank) < fitted) {
      c.weight = std::max(tricube(c.weight / s.domainRadius[size_t(c.rank)]), kMinWeight);
      s.domainSum[size_t(c.rank)] += c.weight;
    }
  const double nearest = s.directions.front().angle;
  const double next = gatheredDirections > size_t(k) ? s.directions[size_t(k)].angle
                                                     : std::numeric_limits<double>::infinity();
  const double farSpan = kFarRatioPerK * (k - 1) * std::max(nearest, kFarFloorDegrees * kPi / 180);
  for (size_t r = 0; r < fitted; ++r) {
    Direction& d = s.directions[r];
    double f = std::isfinite(next) && next > 0.0 ? tricube(d.angle / next) : 1.0;
    if (d.angle > nearest) f *= farSpan > 0.0 ? tricube((d.angle - nearest) / farSpan) : 0.0;
    const double relative = densest > 0.0 ? d.density / densest : 1.0;
    static_assert(kDensityPower == 2.0);
    d.weight = std::max(f, kMinWeight) * std::max(relative * relative, kMinWeight);
  }
  s.w.resize(s.candidates.size());
  s.values.resize(s.candidates.size());
  for (size_t i = 0; i < s.candidates.size(); ++i) {
    Candidate& c = s.candidates[i];
    s.x[i] = (c.projected - q) / radius;
    c.weight = size_t(c.rank) < fitted
                   ? tricube(s.x[i].norm()) * s.directions[size_t(c.rank)].weight *
                         (c.weight / s.domainSum[size_t(c.rank)]) *
                         store.sourceWeight(cb.samples[c.index].source)
                   : 0.0;
    s.w[i] = c.weight;
    s.values[i] = options.yiq ? rgbToYiq(c.colour) : c.colour;
  }
  if (gathered) {
    gathered->clear();
    for (const Candidate& c : s.candidates)
      gathered->push_back({c.index, c.rank, std::sqrt(c.domainDistance2), c.projected, c.weight});
  }
  bool any = false;
  for (double wi : s.w) any = any || wi > 0.0;
  if (!any) return std::nullopt;
  Vec3 result = fitAtQuery(s.x, s.w, s.values, options.fit == FitModel::Linear);
  if (!options.yiq) return result;

  // Chroma from the samples closest on the surface, whatever their direction.
  if (!point.chromaDone) {
    point.chroma = chromaNearPoint(store, cb, st, options.chromaSamples);
    point.chromaDone = true;
  }
  if (point.chroma.allFinite()) result.tail<2>() = std::max(result.x(), 0.0) * point.chroma;
  // Intensity and chroma come from different samples; their mix can leave the RGB cube below 0.
  return Vec3(yiqToRgb(result).cwiseMax(0.0));
}

void blendCharts(const manifold::Atlas& atlas, const subd::PtexCoord& p,
                 std::span<const Vec3> outgoing, std::span<std::optional<Vec3>> out,
                 const InChart& inChart) {
  const size_t n = outgoing.size();
  const manifold::ChartPoints charts = atlas.chartsAt(manifold::cornerFromPtex(atlas.mesh(), p));
  // Every chart at the point shares the surface's normal there: one evaluation for all.
  const Vec3 normal = atlas.surface().evaluate(p).normal();
  const Vec3* known = normal.isZero() ? nullptr : &normal;
  thread_local std::vector<std::optional<Vec3>> one;
  thread_local std::vector<Vec3> sum;
  thread_local std::vector<double> weight;
  one.resize(n);
  sum.assign(n, Vec3::Zero());
  weight.assign(n, 0.0);
  for (const manifold::ChartPoint& cp : charts) {
    if (cp.weight <= 0.0) continue;
    inChart(cp.chart, cp.st, known, one);
    for (size_t i = 0; i < n; ++i)
      if (one[i]) {
        sum[i] += cp.weight * *one[i];
        weight[i] += cp.weight;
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
    if (cp.weight > 0.0) continue;
    inChart(cp.chart, cp.st, known, one);
    for (size_t i = 0; i < n; ++i)
      if (!out[i] && one[i]) {
        out[i] = one[i];
        --missing;
      }
  }
}

}  // namespace aspect::reconstruct::detail
