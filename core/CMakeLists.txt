# aspect::core is one library per module (folder), so the dependency graph between modules is
# explicit and a module builds and tests on its own. Nothing here includes Qt.

function(aspect_module name)
  cmake_parse_arguments(M "" "" "SOURCES;DEPS;PRIVATE_DEPS" ${ARGN})
  add_library(aspect_${name} STATIC ${M_SOURCES})
  add_library(aspect::${name} ALIAS aspect_${name})
  target_include_directories(aspect_${name} PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
  target_link_libraries(aspect_${name} PUBLIC ${M_DEPS} PRIVATE aspect_warnings ${M_PRIVATE_DEPS})
  set_target_properties(aspect_${name} PROPERTIES POSITION_INDEPENDENT_CODE ON)
endfunction()

aspect_module(util
  SOURCES src/util/check.cpp src/util/log.cpp src/util/atomic_file.cpp src/util/input_file.cpp
  DEPS Eigen3::Eigen)

aspect_module(mesh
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

aspect_module(camera
  SOURCES src/camera/camera.cpp
  DEPS aspect::util nlohmann_json::nlohmann_json)

aspect_module(raycast
  SOURCES src/raycast/tessellation.cpp src/raycast/ray_scene.cpp
  DEPS aspect::subd aspect::camera
  PRIVATE_DEPS embree TBB::tbb)

aspect_module(io
  SOURCES src/io/image_io.cpp src/io/image_metrics.cpp
  DEPS aspect::util
  PRIVATE_DEPS PkgConfig::OIIO PNG::PNG)

aspect_module(directions
  SOURCES src/directions/icosahedral_bins.cpp src/directions/octahedral.cpp
  DEPS aspect::util)

aspect_module(samples
  SOURCES src/samples/sample_store.cpp
  DEPS aspect::directions aspect::manifold
  PRIVATE_DEPS TBB::tbb)

aspect_module(capture
  SOURCES src/capture/snapshot.cpp src/capture/uniform.cpp
  DEPS aspect::samples aspect::raycast aspect::io
  PRIVATE_DEPS TBB::tbb)

aspect_module(reconstruct
  SOURCES src/reconstruct/reconstructor.cpp src/reconstruct/yiq.cpp
  DEPS aspect::samples)

aspect_module(project
  SOURCES src/project/project.cpp src/project/project_lock.cpp
  DEPS aspect::camera aspect::directions
  PRIVATE_DEPS nlohmann_json::nlohmann_json)

aspect_module(render
  SOURCES src/render/chart_image.cpp src/render/reconstruction_render.cpp
          src/render/supersampled_cast.cpp src/render/unstructured_lumigraph.cpp
  DEPS aspect::manifold aspect::raycast aspect::io aspect::reconstruct
  PRIVATE_DEPS TBB::tbb)

aspect_module(compress
  SOURCES src/compress/image_representation.cpp src/compress/image_representation_file.cpp
  DEPS aspect::reconstruct aspect::manifold aspect::io aspect::project
  PRIVATE_DEPS TBB::tbb PkgConfig::OIIO nlohmann_json::nlohmann_json)

aspect_module(scene
  SOURCES src/scene/environment.cpp src/scene/material.cpp src/scene/synthetic_scene.cpp
          src/scene/synthetic_experiment.cpp
  DEPS aspect::render aspect::capture
  PRIVATE_DEPS embree TBB::tbb)

add_library(aspect_core INTERFACE)
add_library(aspect::core ALIAS aspect_core)
target_link_libraries(aspect_core INTERFACE
  aspect::util aspect::mesh aspect::subd aspect::manifold aspect::camera aspect::raycast aspect::io aspect::compress
  aspect::directions aspect::samples aspect::capture aspect::reconstruct aspect::project
  aspect::render aspect::scene)

add_subdirectory(cli)
