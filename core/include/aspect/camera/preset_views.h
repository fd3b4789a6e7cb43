#pragma once
// The report's nine view directions for the hand-drawn fish (Grimm, section 8.3): top, front,
// back, both sides, and both sides tilted up and down. Named for a model that faces +x with +y up
// (the fish); any model gets the same directions, aimed at its centre and framed to fit.

#include <span>
#include <string>
#include <vector>

#include "aspect/camera/camera.h"

namespace aspect::camera {

struct PresetView {
  std::string name;  // "top", "front", "back", "left", "right", "left-up", ...
  Camera camera;
};

// The size a preset view gets unless asked otherwise: room to paint at a viewport's size.
inline constexpr int kPresetWidth = 1024, kPresetHeight = 768;

// The names, in the report's order.
const std::vector<std::string>& presetViewNames();

// The nine views of the points `xyz` (x, y, z of each point, e.g. a tessellation's vertices):
// every eye at the same distance from the centre of their bounding box (2.4 times its
// half-diagonal), each field of view set so that the points span 75% of the frame. On the fish
// these are examples/fish-views' cameras. Empty when there are no finite points.
// The points are xyz in `frame` (a tessellation's vertices are in its own).
std::vector<PresetView> presetViews(std::span<const float> xyz, const LocalFrame& frame, int width,
                                    int height);

}  // namespace aspect::camera
