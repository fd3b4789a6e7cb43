#pragma once
// Uniform capture (seed section 6): where the colour of any surface point seen from any direction
// can be computed (a synthetic scene), sample every chart at evenly spaced domain points, each
// from evenly spaced outward directions.

#include <functional>
#include <vector>

#include "aspect/manifold/atlas.h"
#include "aspect/samples/sample.h"
#include "aspect/util/progress.h"

namespace aspect::capture {

// What a colour function is told about the surface point it is asked about.
struct SurfacePoint {
  int chart = -1;
  Vec2 st = Vec2::Zero();
  Vec3 position = Vec3::Zero();
  Vec3 normal = Vec3::UnitY();  // outward
  subd::PtexCoord ptex;
};

// Linear RGB leaving `point` toward `outgoing` (unit, surface to eye). Called concurrently from
// worker threads: it must be thread-safe. Non-finite results are refused.
using RadianceFunction = std::function<Vec3(const SurfacePoint& point, const Vec3& outgoing)>;

// The same for colour functions with per-point work that does not depend on the direction (a
// synthetic scene lights each point once): called once per domain point, it returns the colour
// toward each direction there. Both are called concurrently and must be thread-safe.
using PointRadiance = std::function<Vec3(const Vec3& outgoing)>;
using PreparedRadianceFunction = std::function<PointRadiance(const SurfacePoint& point)>;

struct UniformOptions {
  int pointsPerSide = 12;      // domain points: a pointsPerSide^2 grid over each chart's box
  int directionFrequency = 4;  // outward directions: icosahedral bins (10 f^2 + 2) with N.d > 0
  double minCosine = 0.02;     // directions closer to grazing than this are skipped
};

struct UniformStats {
  long points = 0;  // domain points inside charts
  long samples = 0;
};

// One sample per (chart point, outward direction). Points outside a chart's domain are skipped.
// Fails on a non-finite colour (naming the chart and point) or when cancelled.
Expected<std::vector<samples::Sample>> captureUniform(const manifold::Atlas& atlas,
                                                      const RadianceFunction& radiance,
                                                      samples::SourceId source,
                                                      const UniformOptions& options = {},
                                                      const ProgressCallback& progress = {},
                                                      UniformStats* stats = nullptr);
Expected<std::vector<samples::Sample>> captureUniform(const manifold::Atlas& atlas,
                                                      const PreparedRadianceFunction& radiance,
                                                      samples::SourceId source,
                                                      const UniformOptions& options = {},
                                                      const ProgressCallback& progress = {},
                                                      UniformStats* stats = nullptr);

}  // namespace aspect::capture
