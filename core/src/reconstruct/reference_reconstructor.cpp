#include "aspect/reconstruct/reference_reconstructor.h"

#include <algorithm>

#include "lwr_rules.h"

namespace aspect::reconstruct {
namespace {

using detail::Near;

// The first half of a query (lwr_rules.h) as plainly as possible: every sample of the nine
// cells and every filled reference they hold is looked at.
void gatherPlainly(const samples::SampleStore& store, int chart, const Vec2& st, int k,
                   detail::PointBins& out) {
  const samples::ChartBins& cb = store.chart(chart);
  out.clear(k, store, cb, st);
  if (cb.gridSize == 0) return;
  const detail::DomainMetric& metric = out.metric;
  const int n = cb.gridSize;
  const int cx = cb.cellX(st.x()), cy = cb.cellY(st.y());
  // The bins present in the nine cells, each once, in the order of the bins.
  std::vector<uint16_t> bins;
  for (int y = std::max(0, cy - 1); y <= std::min(n - 1, cy + 1); ++y)
    for (int x = std::max(0, cx - 1); x <= std::min(n - 1, cx + 1); ++x)
      for (const samples::BinEntry& e : cb.cell(x, y)) bins.push_back(e.bin);
  std::sort(bins.begin(), bins.end());
  bins.erase(std::unique(bins.begin(), bins.end()), bins.end());
  auto visible = [&](uint32_t i) { return store.sourceWeight(cb.samples[i].source) > 0.0f; };
  for (uint16_t bin : bins) {
    std::vector<Near> near;
    std::vector<uint32_t> fill;
    for (int y = std::max(0, cy - 1); y <= std::min(n - 1, cy + 1); ++y)
      for (int x = std::max(0, cx - 1); x <= std::min(n - 1, cx + 1); ++x)
        for (const samples::BinEntry& e : cb.cell(x, y)) {
          if (e.bin != bin) continue;
          if (!e.filled) {
            for (uint32_t i = e.first; i < e.first + e.count; ++i)
              if (visible(i)) near.push_back({metric.d2(cb.samples[i].s, cb.samples[i].t), i});
            continue;
          }
          // A filled pair may reference a sample one of the nine cells holds directly (counted
          // there), and neighbouring cells' filled pairs often reference the same samples.
          for (uint32_t r = e.first; r < e.first + e.count; ++r) {
            const uint32_t i = cb.fillRefs[r];
            const Vec2 p = cb.st(cb.samples[i]);
            if (std::abs(cb.cellX(p.x()) - cx) > 1 || std::abs(cb.cellY(p.y()) - cy) > 1)
              fill.push_back(i);
          }
        }
    std::sort(fill.begin(), fill.end());
    fill.erase(std::unique(fill.begin(), fill.end()), fill.end());
    for (uint32_t i : fill)
      if (visible(i)) near.push_back({metric.d2(cb.samples[i].s, cb.samples[i].t), i});
    if (near.empty()) continue;  // only hidden sources
    std::sort(near.begin(), near.end());
    near.resize(std::min(near.size(), size_t(k)));
    detail::BinRecord record;
    record.bin = bin;
    record.repSource = cb.samples[near.front().index].source;
    record.repDirection = directions::decodeOctahedral(cb.samples[near.front().index].direction);
    const float corner[4] = {detail::cornerDensity(store, cb, bin, cx, cy, true),
                             detail::cornerDensity(store, cb, bin, cx + 1, cy, true),
                             detail::cornerDensity(store, cb, bin, cx, cy + 1, true),
                             detail::cornerDensity(store, cb, bin, cx + 1, cy + 1, true)};
    record.density = detail::interpolateDensity(detail::cellFraction(cb, st), corner);
    record.nearBegin = uint32_t(out.nears.size());
    out.nears.insert(out.nears.end(), near.begin(), near.end());
    record.nearEnd = uint32_t(out.nears.size());
    out.bins.push_back(record);
  }
}

// One chart's answer. `atSurfacePoint`: st came from Atlas::chartsAt (so it is in the domain),
// and `normal` is the surface's there when known.
std::optional<Vec3> inChart(const samples::SampleStore& store, int chart, const Vec2& st,
                            bool atSurfacePoint, const Vec3* normal, const Vec3& outgoing,
                            const ReconstructOptions& options,
                            std::vector<GatheredSample>* gathered = nullptr) {
  if (!atSurfacePoint && !detail::inDomain(store.atlas(), chart, st)) return std::nullopt;
  std::optional<manifold::Frame> frame;
  if (detail::needsFrame(options, gathered != nullptr)) {
    frame = detail::chartFrame(store.atlas(), chart, st, normal);
    if (!frame) return std::nullopt;
  }
  detail::PointBins point;
  gatherPlainly(store, chart, st, std::max(1, options.samplesPerDirection), point);
  return detail::answer(store, store.chart(chart), point, frame ? &*frame : nullptr, st, outgoing,
                        options, gathered);
}

}  // namespace

std::optional<Vec3> ReferenceReconstructor::radianceInChart(
    int chart, const Vec2& st, const Vec3& outgoing, const ReconstructOptions& options) const {
  return inChart(*store_, chart, st, false, nullptr, outgoing, options);
}

std::optional<Vec3> ReferenceReconstructor::radiance(const subd::PtexCoord& p, const Vec3& outgoing,
                                                     const ReconstructOptions& options) const {
  std::optional<Vec3> out;
  detail::blendCharts(
      store_->atlas(), p, {&outgoing, 1}, {&out, 1}, detail::needsFrame(options, false),
      [&](int chart, const Vec2& st, const Vec3* normal, std::span<std::optional<Vec3>> one) {
        one[0] = inChart(*store_, chart, st, true, normal, outgoing, options);
      });
  return out;
}

std::vector<GatheredSample> ReferenceReconstructor::gather(
    int chart, const Vec2& st, const Vec3& outgoing, const ReconstructOptions& options) const {
  std::vector<GatheredSample> out;
  inChart(*store_, chart, st, false, nullptr, outgoing, options, &out);
  return out;
}

}  // namespace aspect::reconstruct
