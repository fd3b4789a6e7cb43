# aspect::core is one library per module (folder), so the dependency graph between modules is
# explicit and a module builds and tests on its own. Nothing here includes Qt.

# PARSES marks the modules that read files: with ASPECT_FUZZ they are instrumented for libFuzzer's
# coverage, the others (the numeric work) are not, so the sanitizer tests in the same build tree
# run at the sanitizers' own speed.
function(aspect_module name)
  cmake_parse_arguments(M "PARSES" "" "SOURCES;DEPS;PRIVATE_DEPS" ${ARGN})
  add_library(aspect_${name} STATIC ${M_SOURCES})
  add_library(aspect::${name} ALIAS aspect_${name})
  target_include_directories(aspect_${name} PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
  target_link_libraries(aspect_${name} PUBLIC ${M_DEPS} PRIVATE aspect_warnings ${M_PRIVATE_DEPS})
  set_target_properties(aspect_${name} PROPERTIES POSITION_INDEPENDENT_CODE ON)
  if(ASPECT_FUZZ AND M_PARSES)
    target_compile_options(aspect_${name} PRIVATE -fsanitize=fuzzer-no-link)
  endif()
endfunction()

aspect_module(util PARSES
  SOURCES src/util/check.cpp src/util/log.cpp src/util/atomic_file.cpp src/util/input_file.cpp
    src/util/hash.cpp src/util/memory.cpp
  DEPS Eigen3::Eigen)

aspect_module(bench
  SOURCES src/bench/bench_report.cpp
  DEPS nlohmann_json::nlohmann_json
  PRIVATE_DEPS embree)
target_compile_definitions(aspect_bench PRIVATE ASPECT_BUILD_TYPE="${CMAKE_BUILD_TYPE}")

aspect_module(mesh PARSES
  SOURCES src/mesh/control_mesh.cpp src/mesh/obj_io.cpp src/mesh/primitives.cpp src/mesh/repair.cpp
  DEPS aspect::util
  PRIVATE_DEPS tinyobjloader::tinyobjloader_double)

aspect_module(subd
  SOURCES src/subd/limit_surface.cpp src/subd/corner_coordinates.cpp
  DEPS aspect::mesh
  PRIVATE_DEPS aspect_opensubdiv TBB::tbb)

aspect_module(manifold
  SOURCES src/manifold/blend.cpp src/manifold/atlas.cpp src/manifold/frame.cpp
  DEPS aspect::subd
  PRIVATE_DEPS TBB::tbb)

aspect_module(camera PARSES
  SOURCES src/camera/camera.cpp src/camera/preset_views.cpp src/camera/image_alignment.cpp
          src/camera/resection.cpp
  DEPS aspect::util nlohmann_json::nlohmann_json)

aspect_module(raycast
  SOURCES src/raycast/tessellation.cpp src/raycast/tessellation_file.cpp src/raycast/ray_scene.cpp
  DEPS aspect::subd aspect::camera
  PRIVATE_DEPS embree TBB::tbb)

aspect_module(io PARSES
  SOURCES src/io/image_io.cpp src/io/image_metrics.cpp
  DEPS aspect::util
  PRIVATE_DEPS PkgConfig::OIIO PNG::PNG)

aspect_module(directions
  SOURCES src/directions/icosahedral_bins.cpp src/directions/octahedral.cpp
  DEPS aspect::util)

aspect_module(samples
  SOURCES src/samples/sample_store.cpp src/samples/coverage.cpp
  DEPS aspect::directions aspect::manifold
  PRIVATE_DEPS TBB::tbb)

aspect_module(capture
  SOURCES src/capture/snapshot.cpp src/capture/uniform.cpp
  DEPS aspect::samples aspect::raycast aspect::io
  PRIVATE_DEPS TBB::tbb)

aspect_module(reconstruct
  SOURCES src/reconstruct/reconstructor.cpp src/reconstruct/reference_reconstructor.cpp
          src/reconstruct/lwr_rules.cpp src/reconstruct/yiq.cpp
  DEPS aspect::samples)
# Reconstructor and ReferenceReconstructor compute the same expressions in different code; with
# contraction into fused multiply-adds left to the compiler, the same expression can round
# differently in the two, and the two are held to the same answers bit for bit.
target_compile_options(aspect_reconstruct PRIVATE -ffp-contract=off)

aspect_module(project PARSES
  SOURCES src/project/project.cpp src/project/project_lock.cpp
  DEPS aspect::camera aspect::directions
  PRIVATE_DEPS nlohmann_json::nlohmann_json)

aspect_module(render
  SOURCES src/render/chart_image.cpp src/render/reconstruction_render.cpp
          src/render/supersampled_cast.cpp src/render/unstructured_lumigraph.cpp
  DEPS aspect::manifold aspect::raycast aspect::io aspect::reconstruct
  PRIVATE_DEPS TBB::tbb)

aspect_module(compress PARSES
  SOURCES src/compress/image_representation.cpp src/compress/image_representation_file.cpp
          src/compress/representation_cache.cpp src/compress/wavelet_representation.cpp
          src/compress/fitted_representation.cpp
  DEPS aspect::reconstruct aspect::manifold aspect::io aspect::project
  PRIVATE_DEPS TBB::tbb PkgConfig::OIIO nlohmann_json::nlohmann_json ZLIB::ZLIB)

aspect_module(drawable
  SOURCES src/drawable/chart_mesh.cpp src/drawable/eye_slice.cpp src/drawable/overlay_geometry.cpp
  DEPS aspect::compress aspect::raycast aspect::camera
  PRIVATE_DEPS TBB::tbb)

# The shaders in resources/shaders become string constants of the gpu module (shader_sources.h).
# Read at configure time; editing a shader re-runs CMake.
set(ASPECT_SHADERS surface.vert chart_table.glsl slice.frag full.frag overlay.vert overlay.frag
                   asset.vert asset.frag base_colour.vert base_colour.frag)
set(shader_table "")
foreach(shader ${ASPECT_SHADERS})
  set(shader_path ${PROJECT_SOURCE_DIR}/resources/shaders/${shader})
  set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${shader_path})
  file(READ ${shader_path} shader_text)
  string(APPEND shader_table "    {\"${shader}\", R\"glsl(${shader_text})glsl\"},\n")
endforeach()
file(CONFIGURE OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/generated/shader_sources.cpp CONTENT [=[
// Generated by core/CMakeLists.txt from resources/shaders; edit those files instead.
#include "aspect/shaders/shader_sources.h"

#include <utility>

namespace aspect::shaders {
namespace {
const std::pair<std::string_view, std::string_view> kShaders[] = {
@shader_table@};
}  // namespace

std::string_view shaderSource(std::string_view name) {
  for (const auto& [file, text] : kShaders)
    if (file == name) return text;
  return {};
}

std::vector<std::string_view> shaderNames() {
  std::vector<std::string_view> names;
  for (const auto& shader : kShaders) names.push_back(shader.first);
  return names;
}

}  // namespace aspect::shaders
]=] @ONLY)

aspect_module(shaders
  SOURCES ${CMAKE_CURRENT_BINARY_DIR}/generated/shader_sources.cpp)

aspect_module(gpu
  SOURCES src/gpu/headless_context.cpp src/gpu/surface_renderer.cpp src/gpu/gl_program.cpp
          src/gpu/asset_renderer.cpp
  DEPS aspect::drawable aspect::io aspect::shaders aspect::asset
  PRIVATE_DEPS PkgConfig::EPOXY)

aspect_module(asset PARSES
  SOURCES src/asset/fallback_texture.cpp src/asset/gltf_export.cpp src/asset/gltf_import.cpp
  DEPS aspect::compress aspect::drawable
  PRIVATE_DEPS aspect::shaders TBB::tbb TinyGLTF::TinyGLTF nlohmann_json::nlohmann_json
               PkgConfig::IMATH)

aspect_module(scene
  SOURCES src/scene/environment.cpp src/scene/material.cpp src/scene/synthetic_scene.cpp
          src/scene/synthetic_experiment.cpp
  DEPS aspect::render aspect::capture
  PRIVATE_DEPS embree TBB::tbb)

aspect_module(paint PARSES
  SOURCES src/paint/brush.cpp
  DEPS aspect::io
  PRIVATE_DEPS nlohmann_json::nlohmann_json)

aspect_module(workspace
  SOURCES src/workspace/workspace.cpp
  DEPS aspect::project aspect::raycast aspect::samples aspect::compress aspect::capture
       aspect::paint)

add_library(aspect_core INTERFACE)
add_library(aspect::core ALIAS aspect_core)
target_link_libraries(aspect_core INTERFACE
  aspect::util aspect::mesh aspect::subd aspect::manifold aspect::camera aspect::raycast aspect::io aspect::compress
  aspect::directions aspect::samples aspect::capture aspect::reconstruct aspect::project
  aspect::render aspect::scene aspect::drawable aspect::shaders aspect::gpu aspect::asset aspect::paint aspect::workspace
  aspect::bench)

add_subdirectory(cli)
