#include "lwr_rules.h"

#include <Eigen/Cholesky>

#include <algorithm>
#include <array>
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
                     const DomainMetric& metric, const Vec2& st, int count) {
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
          near.push_back({metric.d2(bs.s, bs.t), i});
        }
      }
  const Vec2 none = Vec2::Constant(std::numeric_limits<double>::quiet_NaN());
  if (near.empty()) return none;
  const size_t keep = std::min(near.size(), size_t(std::max(1, count)));
  std::partial_sort(near.begin(), near.begin() + keep, near.end());
  double mean = 0.0;
  for (size_t i = 0; i < keep; ++i) mean += std::sqrt(double(near[i].d2));
  const double radius = std::max(2.0 * mean / keep, 1e-9);
  Vec2 sum = Vec2::Zero();
  double wsum = 0.0;
  for (size_t i = 0; i < keep; ++i) {
    const samples::BinnedSample& bs = cb.samples[near[i].index];
    const Vec3 yiq = rgbToYiq(Vec3(bs.rgb[0], bs.rgb[1], bs.rgb[2]));
    if (!(yiq.x() > 1e-9)) continue;  // black: no chromaticity
    const double w =
        tricube(std::sqrt(double(near[i].d2)) / radius) * store.sourceWeight(bs.source);
    sum += w * yiq.tail<2>() / yiq.x();
    wsum += w;
  }
  if (!(wsum > 0.0)) return none;
  return sum / wsum;
}

namespace {

// A direction the point was seen from: bins whose closest samples point the same way.
struct Direction {
  Vec3 seed;       // the direction of its first (best-pointing) bin's closest sample
  double chord;    // of its closest sample's direction from the query's
  double density;  // its bins' summed
  uint32_t rep;    // its bin whose sample is closest to the point (into PointBins::bins)
  uint32_t first;  // its member bins, a list through AnswerScratch::nextMember
  uint32_t last;
  uint32_t members;
  uint16_t seedBin;
  samples::SourceId seedSource;
};

// One gathered direction's part of the fit: its samples [begin, end) in AnswerScratch, the sum
// of their domain weights, and the colour and weight they give (normalised by that sum).
struct DirectionFit {
  uint32_t begin = 0, end = 0;
  double domainSum = 0.0;
  Vec3 colour = Vec3::Zero();
  double weight = 0.0;
  double directionWeight = 0.0;
};

// Per-thread scratch of answer(), grown as needed and never shrunk, so a warm thread allocates
// nothing. The fit's samples are kept as parallel arrays.
struct AnswerScratch {
  std::vector<double> chord;         // per bin record
  std::vector<uint32_t> order;       // bin records, best-pointing first
  std::vector<uint32_t> nextMember;  // per bin record: the next bin of its direction
  std::vector<Direction> directions;
  std::vector<uint32_t> ranked;  // directions, nearest first
  std::vector<Near> merged;
  std::vector<DirectionFit> fit;  // per gathered direction, by rank
  std::vector<uint32_t> index;
  std::vector<int> rank;
  std::vector<float> d2;
  std::vector<double> w, fitWeight;  // w: the domain weight (before normalising)
  std::vector<Vec3> values;
  std::vector<Vec2> projected, x;
};

AnswerScratch& answerScratch() {
  thread_local AnswerScratch s;
  return s;
}

template <class T>
T* atLeast(std::vector<T>& v, size_t n) {
  if (v.size() < n) v.resize(n);
  return v.data();
}

constexpr uint32_t kNone = ~uint32_t(0);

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
  for (size_t i = 0; i < w.size(); ++i) {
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
                           PointBins& point, const manifold::Frame* frame, const Vec2& st,
                           const Vec3& outgoing, const ReconstructOptions& options,
                           std::vector<GatheredSample>* gathered) {
  const size_t nb = point.bins.size();
  if (nb == 0) return std::nullopt;
  AnswerScratch& s = answerScratch();
  const int k = point.k;
  const size_t wanted = size_t(std::max(k + 1, options.directionBins));
  const BinRecord* bins = point.bins.data();
  const Near* nears = point.nears.data();
  const bool linear = options.fit == FitModel::Linear;

  // Bins best-pointing first (by the chord of their closest sample's direction: the angle's
  // order without its rounding; ties by bin), by insertion (a window holds a few bins).
  double* chord = atLeast(s.chord, nb);
  uint32_t* order = atLeast(s.order, nb);
  uint32_t* nextMember = atLeast(s.nextMember, nb);
  for (uint32_t i = 0; i < nb; ++i) {
    chord[i] = (bins[i].repDirection - outgoing).norm();
    size_t at = i;
    for (; at > 0; --at) {
      const uint32_t prev = order[at - 1];
      if (!(chord[i] < chord[prev] || (chord[i] == chord[prev] && bins[i].bin < bins[prev].bin)))
        break;
      order[at] = prev;
    }
    order[at] = i;
  }
  // Directions: a bin joins the first direction it points the same way as, else starts one. A
  // direction is as near as its sample closest to the point.
  const SameDirection same = point.same;
  Direction* directions = atLeast(s.directions, nb);
  size_t nd = 0;
  for (size_t j = 0; j < nb; ++j) {
    const uint32_t i = order[j];
    const BinRecord& b = bins[i];
    nextMember[i] = kNone;
    size_t home = 0;
    for (; home < nd; ++home) {
      const Direction& d = directions[home];
      const double cosine = d.seed.dot(b.repDirection);
      if (cosine > same.anyCosine || (b.repSource == d.seedSource && cosine > same.viewCosine))
        break;
    }
    if (home == nd) {
      directions[nd++] = {b.repDirection, chord[i], b.density, i, i, i, 1, b.bin, b.repSource};
      continue;
    }
    Direction& d = directions[home];
    d.density += b.density;
    ++d.members;
    nextMember[d.last] = i;
    d.last = i;
    if (nears[b.nearBegin] < nears[bins[d.rep].nearBegin]) {
      d.rep = i;
      d.chord = chord[i];
    }
  }
  // Nearest first (ties by their first bin).
  uint32_t* ranked = atLeast(s.ranked, nd);
  for (uint32_t i = 0; i < nd; ++i) {
    const Direction& d = directions[i];
    size_t at = i;
    for (; at > 0; --at) {
      const Direction& prev = directions[ranked[at - 1]];
      if (!(d.chord < prev.chord || (d.chord == prev.chord && d.seedBin < prev.seedBin))) break;
      ranked[at] = ranked[at - 1];
    }
    ranked[at] = i;
  }
  const size_t gatheredDirections = std::min(nd, wanted);
  auto angleOf = [&](size_t r) {
    return 2.0 * std::asin(std::min(1.0, 0.5 * directions[ranked[r]].chord));
  };

  // The samples: each direction's k closest to the point, from all its bins (the k nearest of
  // the union are among the union of each bin's k nearest, which are sorted). Within a
  // direction, samples nearer the point count more (reconstructor.h): per direction, the domain
  // weights' sum and the colour they average to.
  const size_t fitted = std::min(size_t(k), gatheredDirections);
  const size_t collect = gathered ? gatheredDirections : fitted;
  const bool project = frame && needsFrame(options, gathered != nullptr);
  const bool hiding = store.anyHiddenSource();
  const size_t capacity = collect * size_t(k);
  uint32_t* index = atLeast(s.index, capacity);
  int* rank = atLeast(s.rank, capacity);
  float* d2 = atLeast(s.d2, capacity);
  double* w = atLeast(s.w, capacity);
  Vec3* values = atLeast(s.values, capacity);
  Vec2* projectedAt = project ? atLeast(s.projected, capacity) : nullptr;
  DirectionFit* fit = atLeast(s.fit, collect);
  Near* merged = atLeast(s.merged, size_t(k));
  size_t n = 0;
  int inFit = 0;
  double chordSum = 0.0;
  for (size_t r = 0; r < collect; ++r) {
    const Direction& d = directions[ranked[r]];
    const Near* near;
    size_t keep;
    if (d.members == 1) {
      const BinRecord& b = bins[d.first];
      near = nears + b.nearBegin;
      keep = b.nearEnd - b.nearBegin;
    } else {
      keep = 0;
      for (uint32_t m = d.first; m != kNone; m = nextMember[m]) {
        // Insert each bin's sorted list, keeping only the k nearest so far.
        for (uint32_t i = bins[m].nearBegin; i < bins[m].nearEnd; ++i) {
          const Near c = nears[i];
          if (keep == size_t(k) && !(c < merged[keep - 1])) break;
          size_t at = keep < size_t(k) ? keep++ : keep - 1;
          for (; at > 0 && c < merged[at - 1]; --at) merged[at] = merged[at - 1];
          merged[at] = c;
        }
      }
      near = merged;
    }
    const size_t begin = n;
    double distanceSum = 0.0;
    for (size_t i = 0; i < keep; ++i) {
      const samples::BinnedSample& bs = cb.samples[near[i].index];
      if (project) {
        const Vec3 local = frame->toLocal(directions::decodeOctahedral(bs.direction));
        // Directions at the far pole of the projection (straight into the surface) cannot be
        // placed in the plane: the linear fit leaves them out.
        if (1.0 + local.y() < 1e-3) {
          if (linear) continue;
          projectedAt[n] = Vec2::Zero();
        } else {
          projectedAt[n] = Vec2(local.x(), local.z()) / (1.0 + local.y());
        }
      }
      index[n] = near[i].index;
      rank[n] = int(r);
      d2[n] = near[i].d2;
      w[n] = std::sqrt(double(near[i].d2));  // the domain distance, for now
      distanceSum += w[n];
      const Vec3 colour(bs.rgb[0], bs.rgb[1], bs.rgb[2]);
      values[n] = options.yiq ? rgbToYiq(colour) : colour;
      ++n;
    }
    DirectionFit& f = fit[r];
    f = {};
    f.begin = uint32_t(begin);
    f.end = uint32_t(n);
    if (r >= fitted || n == begin) continue;
    // tricube(distance / (1.5 x the mean)), never quite 0; normalised to sum to one.
    const double domainRadius =
        std::max(kDomainRadiusFactor * distanceSum / double(n - begin), 1e-12);
    for (size_t i = begin; i < n; ++i) {
      w[i] = std::max(tricube(w[i] / domainRadius), kMinWeight);
      f.domainSum += w[i];
    }
    for (size_t i = begin; i < n; ++i) {
      const double wi = hiding ? w[i] * store.sourceWeight(cb.samples[index[i]].source) : w[i];
      f.colour += wi * values[i];
      f.weight += wi;
    }
    f.colour /= f.domainSum;
    f.weight /= f.domainSum;
    chordSum += double(n - begin) * d.chord;
    inFit += int(n - begin);
  }
  if (inFit == 0) return std::nullopt;

  // Each direction's weight: the seed's kernel (tricube of its chord over twice the fit
  // samples' mean chord), its two fades and its relative density squared.
  const double radius = std::max(2.0 * chordSum / inFit, kMinKernelRadius);
  double densest = 0.0;
  for (size_t r = 0; r < fitted; ++r) densest = std::max(densest, directions[ranked[r]].density);
  const double nearest = angleOf(0);
  const double next =
      gatheredDirections > size_t(k) ? angleOf(size_t(k)) : std::numeric_limits<double>::infinity();
  const double farSpan = kFarRatioPerK * (k - 1) * std::max(nearest, kFarFloorDegrees * kPi / 180);
  Vec3 sum = Vec3::Zero();
  double wsum = 0.0;
  for (size_t r = 0; r < fitted; ++r) {
    const Direction& d = directions[ranked[r]];
    DirectionFit& f = fit[r];
    if (f.end == f.begin) continue;
    const double angle = r == 0 ? nearest : angleOf(r);
    double fade = std::isfinite(next) && next > 0.0 ? tricube(angle / next) : 1.0;
    if (angle > nearest) fade *= farSpan > 0.0 ? tricube((angle - nearest) / farSpan) : 0.0;
    const double relative = densest > 0.0 ? d.density / densest : 1.0;
    f.directionWeight = tricube(d.chord / radius) * std::max(fade, kMinWeight) *
                        std::max(relative * relative, kMinWeight);
    sum += f.directionWeight * f.colour;
    wsum += f.directionWeight * f.weight;
  }
  // A sample's weight: its direction's, times its share of the direction's domain weights,
  // times its source's.
  auto sampleWeight = [&](size_t i) {
    const size_t r = size_t(rank[i]);
    if (r >= fitted) return 0.0;
    const DirectionFit& f = fit[r];
    const double wi = f.directionWeight * (w[i] / f.domainSum);
    return hiding ? wi * store.sourceWeight(cb.samples[index[i]].source) : wi;
  };
  if (gathered) {
    gathered->clear();
    for (size_t i = 0; i < n; ++i)
      gathered->push_back({index[i], rank[i], std::sqrt(double(d2[i])) * point.metric.unit,
                           projectedAt ? projectedAt[i] : Vec2::Zero(), sampleWeight(i)});
  }
  if (!(wsum > 0.0)) return std::nullopt;
  Vec3 result = sum / wsum;
  if (linear) {
    // The regression's coordinates: the projections, centred on the query's and scaled by
    // twice their mean distance from it (the seed's kernel radius in the plane).
    const Vec2 q = manifold::stereographic(*frame, outgoing);
    double mean = 0.0;
    for (size_t i = 0; i < n; ++i)
      if (size_t(rank[i]) < fitted) mean += (projectedAt[i] - q).norm();
    const double scale = std::max(2.0 * mean / inFit, kMinKernelRadius);
    Vec2* x = atLeast(s.x, n);
    double* fitWeight = atLeast(s.fitWeight, n);
    for (size_t i = 0; i < n; ++i) {
      x[i] = (projectedAt[i] - q) / scale;
      fitWeight[i] = sampleWeight(i);
    }
    result = fitAtQuery({x, n}, {fitWeight, n}, {values, n}, true);
  }
  if (!options.yiq) return result;

  // Chroma from the samples closest on the surface, whatever their direction.
  if (!point.chromaDone) {
    point.chroma = chromaNearPoint(store, cb, point.metric, st, options.chromaSamples);
    point.chromaDone = true;
  }
  if (point.chroma.allFinite()) result.tail<2>() = std::max(result.x(), 0.0) * point.chroma;
  // Intensity and chroma come from different samples; their mix can leave the RGB cube below 0.
  return Vec3(yiqToRgb(result).cwiseMax(0.0));
}

}  // namespace aspect::reconstruct::detail
