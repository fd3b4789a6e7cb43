#pragma once
// The GLSL sources in resources/shaders, compiled into the library at build time (no files to
// find at run time). The renderer's (surface, chart_table, slice, full, overlay) are bodies
// without a #version line, which the gpu module prepends; an exported asset's (asset.vert,
// asset.frag) are whole GLSL ES 3.00 shaders, for WebGL 2 and any GL that takes ES shaders.

#include <string_view>
#include <vector>

namespace aspect::shaders {

// The source of resources/shaders/NAME (e.g. "full.frag"); empty for an unknown name.
std::string_view shaderSource(std::string_view name);
// Every embedded file name.
std::vector<std::string_view> shaderNames();

}  // namespace aspect::shaders
