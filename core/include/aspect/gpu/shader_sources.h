#pragma once
// The GLSL sources in resources/shaders, compiled into the library at build time (no files to
// find at run time). Each is the body without a #version line, so the same source serves
// OpenGL 3.3 core here and GLSL ES 3.00 (WebGL 2) in an exported asset's viewer.

#include <string_view>
#include <vector>

namespace aspect::gpu {

// The source of resources/shaders/NAME (e.g. "full.frag"); empty for an unknown name.
std::string_view shaderSource(std::string_view name);
// Every embedded file name.
std::vector<std::string_view> shaderNames();

}  // namespace aspect::gpu
