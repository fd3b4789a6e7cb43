#include "aspect/capture/uniform.h"

#include <tbb/parallel_for.h>

#include <atomic>
#include <cmath>
#include <mutex>

#include "aspect/directions/icosahedral_bins.h"
#include "aspect/directions/octahedral.h"

namespace aspect::capture {

Expected<std::vector<samples::Sample>> captureUniform(
    const manifold::Atlas& atlas, const RadianceFunction& radiance, samples::SourceId source,
    const UniformOptions& options, const ProgressCallback& progress, UniformStats* stats) {
  const PreparedRadianceFunction prepared = [&radiance](const SurfacePoint& point) {
    return PointRadiance([&radiance, point](const Vec3& d) { return radiance(point, d); });
  };
  return captureUniform(atlas, prepared, source, options, progress, stats);
}

Expected<std::vector<samples::Sample>> captureUniform(const manifold::Atlas& atlas,
                                                      const PreparedRadianceFunction& radiance,
                                                      samples::SourceId source,
                                                      const UniformOptions& options,
                                                      const ProgressCallback& progress,
                                                      UniformStats* stats) {
  const int m = std::max(1, options.pointsPerSide);
  const directions::IcosahedralBins sphere(std::max(1, options.directionFrequency));
  const int charts = atlas.chartCount();
  std::vector<std::vector<samples::Sample>> perChart(charts);
  std::vector<long> pointsPerChart(charts, 0);
  std::atomic<bool> cancelled{false};
  std::mutex mutex;  // guards progress and the first error
  std::string error;
  int done = 0;

  tbb::parallel_for(0, charts, [&](int chart) {
    if (cancelled.load(std::memory_order_relaxed)) return;
    Vec2 lo, hi;
    atlas.domainBounds(chart, &lo, &hi);
    std::vector<samples::Sample>& out = perChart[chart];
    for (int j = 0; j < m; ++j)
      for (int i = 0; i < m; ++i) {
        const Vec2 st =
            lo + Vec2((i + 0.5) / m * (hi.x() - lo.x()), (j + 0.5) / m * (hi.y() - lo.y()));
        const auto embedding = atlas.embed(chart, st);
        if (!embedding) continue;
        ++pointsPerChart[chart];
        const SurfacePoint point{chart, st, embedding->position, embedding->normal,
                                 embedding->ptex};
        const PointRadiance radianceHere = radiance(point);
        for (int b = 0; b < sphere.count(); ++b) {
          const Vec3& d = sphere.centre(b);
          if (d.dot(point.normal) < options.minCosine) continue;
          const Vec3 c = radianceHere(d);
          if (!c.allFinite()) {
            std::lock_guard lock(mutex);
            if (error.empty())
              error = "chart " + std::to_string(chart) + " at (" + std::to_string(st.x()) + ", " +
                      std::to_string(st.y()) +
                      "): the colour function returned a non-finite colour";
            cancelled = true;
            return;
          }
          samples::Sample s;
          s.chart = uint32_t(chart);
          s.s = float(st.x());
          s.t = float(st.y());
          s.direction = directions::encodeOctahedral(d);
          for (int k = 0; k < 3; ++k) s.rgb[k] = float(c[k]);
          s.source = source;
          out.push_back(s);
        }
      }
    std::lock_guard lock(mutex);
    ++done;
    if (progress && !cancelled && !progress(double(done) / charts)) cancelled = true;
  });
  if (!error.empty()) return Error{error};
  if (cancelled) return Error{"uniform capture cancelled"};

  std::vector<samples::Sample> result;
  long points = 0;
  for (int c = 0; c < charts; ++c) {
    result.insert(result.end(), perChart[c].begin(), perChart[c].end());
    points += pointsPerChart[c];
  }
  if (stats) {
    stats->points = points;
    stats->samples = long(result.size());
  }
  return result;
}

}  // namespace aspect::capture
