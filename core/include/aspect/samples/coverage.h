#pragma once
// How many views saw a point of the surface: the distinct sources whose samples lie in the
// store's cell at the point or next to it (a view's pixels land a cell apart at most, so the
// neighbours close the gaps between them). Hidden sources (weight 0) do not count. What the
// editor's coverage heat map shows.

#include <cstdint>
#include <vector>

#include "aspect/samples/sample_store.h"

namespace aspect::samples {

class CoverageMap {
 public:
  // Each cell's sources, gathered once (parallel over charts); the store may change afterwards.
  explicit CoverageMap(const SampleStore& store);

  // The views that saw the point at grid coordinates `st` of `chart`. Thread-safe.
  int viewsSeeing(int chart, const Vec2& st) const;

 private:
  struct Chart {
    int gridSize = 0;
    Vec2 lo = Vec2::Zero(), cellSize = Vec2::Ones();
    std::vector<std::vector<SourceId>> cells;  // sorted, unique
  };
  std::vector<Chart> charts_;
};

// What the store holds toward each of its direction bins, over the whole surface: samples of a
// visible view (seen), only samples propagated from neighbouring bins (filled), or nothing
// (empty). What the editor's direction sphere shows.
enum class DirectionState : uint8_t { Empty, Filled, Seen };
std::vector<DirectionState> directionStates(const SampleStore& store);

// Where a source's samples lie on the surface (world positions), thinned evenly to at most
// `maxSites`: what the editor draws to show where a view's samples landed. Each point of the
// surface lies in exactly one face chart, so the face charts' samples are each sample once.
std::vector<Vec3> sourceSites(const SampleStore& store, SourceId source, size_t maxSites);

}  // namespace aspect::samples
