#pragma once
// How every representation answers at a surface point: each chart there answers in its own
// domain, and the answers are blended by the charts' weights (as LWR blends them). Where every
// weighted chart is silent, a chart of weight 0 that answers does.

#include <optional>

#include "aspect/manifold/atlas.h"

namespace aspect::compress {

// `inChart(chart, st)` is a chart's answer at its domain point, or nullopt.
template <class InChart>
std::optional<Vec3> blendOverCharts(const manifold::Atlas& atlas, const subd::PtexCoord& p,
                                    const InChart& inChart) {
  const manifold::ChartPoints charts = atlas.chartsAt(p);
  Vec3 sum = Vec3::Zero();
  double weight = 0.0;
  for (const manifold::ChartPoint& cp : charts) {
    if (cp.weight <= 0.0) continue;
    if (std::optional<Vec3> c = inChart(cp.chart, cp.st)) {
      sum += cp.weight * *c;
      weight += cp.weight;
    }
  }
  if (weight > 0.0) return Vec3(sum / weight);
  for (const manifold::ChartPoint& cp : charts)
    if (cp.weight <= 0.0)
      if (std::optional<Vec3> c = inChart(cp.chart, cp.st)) return c;
  return std::nullopt;
}

}  // namespace aspect::compress
