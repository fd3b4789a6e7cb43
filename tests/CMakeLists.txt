# One test program per core module, mirroring core/: tests/core/<module>/<file>_test.cpp tests
# core/src/<module>/<file>.cpp. Assets are passed in as compile definitions.
include(GoogleTest)

function(aspect_add_test name)
  cmake_parse_arguments(T "" "LABEL" "SOURCES;DEPS" ${ARGN})
  if(NOT T_LABEL)
    set(T_LABEL core)
  endif()
  add_executable(${name} ${T_SOURCES})
  target_link_libraries(${name} PRIVATE ${T_DEPS} aspect_test_support GTest::gtest_main
                                        aspect_warnings)
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600 LABELS ${T_LABEL})
endfunction()

add_library(aspect_test_support STATIC support/test_meshes.cpp)
target_include_directories(aspect_test_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/support)
target_link_libraries(aspect_test_support PUBLIC aspect::mesh GTest::gtest PRIVATE aspect_warnings)
target_compile_definitions(aspect_test_support PUBLIC
  ASPECT_EXAMPLES_DIR="${PROJECT_SOURCE_DIR}/examples"
  ASPECT_TEST_ASSETS_DIR="${CMAKE_CURRENT_SOURCE_DIR}/assets")

aspect_add_test(util_tests
  SOURCES core/util/atomic_file_test.cpp core/util/input_file_test.cpp core/util/memory_test.cpp
  DEPS aspect::util)
aspect_add_test(mesh_tests
  SOURCES core/mesh/control_mesh_test.cpp core/mesh/obj_io_test.cpp core/mesh/primitives_test.cpp
          core/mesh/repair_test.cpp
  DEPS aspect::mesh)
aspect_add_test(subd_tests
  SOURCES core/subd/limit_surface_test.cpp core/subd/corner_coordinates_test.cpp
  DEPS aspect::subd aspect_opensubdiv embree)
aspect_add_test(manifold_tests
  SOURCES core/manifold/blend_test.cpp core/manifold/atlas_test.cpp core/manifold/frame_test.cpp
  DEPS aspect::manifold)
aspect_add_test(camera_tests
  SOURCES core/camera/camera_test.cpp core/camera/preset_views_test.cpp
          core/camera/image_alignment_test.cpp core/camera/resection_test.cpp
  DEPS aspect::camera aspect::manifold aspect::raycast)
aspect_add_test(raycast_tests
  SOURCES core/raycast/tessellation_test.cpp core/raycast/tessellation_file_test.cpp
    core/raycast/ray_scene_test.cpp
  DEPS aspect::raycast aspect::manifold)
aspect_add_test(workspace_tests
  SOURCES core/workspace/workspace_test.cpp
  DEPS aspect::workspace)
aspect_add_test(render_tests
  SOURCES core/render/chart_image_test.cpp core/render/reconstruction_render_test.cpp
          core/render/unstructured_lumigraph_test.cpp
  DEPS aspect::render aspect::capture)
aspect_add_test(cli_tests
  LABEL cli
  SOURCES core/cli/cli_test.cpp core/cli/eval_cli_test.cpp core/cli/project_cli_test.cpp
          core/cli/synth_cli_test.cpp
  DEPS aspect::util aspect::io aspect::project nlohmann_json::nlohmann_json)
target_compile_definitions(cli_tests PRIVATE ASPECT_CLI_PATH="$<TARGET_FILE:aspect>")
# The exported asset in the glTF validator and the web viewer (node, chromium).
aspect_add_test(web_viewer_tests
  LABEL web
  SOURCES core/cli/web_viewer_cli_test.cpp
  DEPS aspect::io nlohmann_json::nlohmann_json)
target_compile_definitions(web_viewer_tests PRIVATE ASPECT_CLI_PATH="$<TARGET_FILE:aspect>"
                                                    ASPECT_WEB_VIEWER_DIR="${PROJECT_SOURCE_DIR}/resources/web-viewer")
add_dependencies(web_viewer_tests aspect)
add_dependencies(cli_tests aspect)
aspect_add_test(io_tests
  SOURCES core/io/image_io_test.cpp core/io/image_metrics_test.cpp
  DEPS aspect::io)
aspect_add_test(directions_tests
  SOURCES core/directions/icosahedral_bins_test.cpp core/directions/octahedral_test.cpp
  DEPS aspect::directions)
aspect_add_test(compress_tests
  SOURCES core/compress/image_representation_test.cpp core/compress/image_representation_file_test.cpp
          core/compress/wavelet_representation_test.cpp core/compress/fitted_representation_test.cpp
  DEPS aspect::compress aspect::capture aspect::render nlohmann_json::nlohmann_json ZLIB::ZLIB)
aspect_add_test(samples_tests
  SOURCES core/samples/sample_store_test.cpp core/samples/coverage_test.cpp
  DEPS aspect::samples)
aspect_add_test(capture_tests
  SOURCES core/capture/snapshot_test.cpp core/capture/uniform_test.cpp
  DEPS aspect::capture)
aspect_add_test(reconstruct_tests
  SOURCES core/reconstruct/reconstructor_test.cpp core/reconstruct/yiq_test.cpp
  DEPS aspect::reconstruct aspect::capture aspect::render)
aspect_add_test(scene_tests
  SOURCES core/scene/environment_test.cpp core/scene/synthetic_scene_test.cpp
  DEPS aspect::scene)
# Quality against the synthetic ground truth: whole experiments, too slow for the sanitizer run
# (labelled quality, not core).
aspect_add_test(scene_quality_tests
  LABEL quality
  SOURCES core/scene/synthetic_experiment_test.cpp
  DEPS aspect::scene aspect::compress)
aspect_add_test(project_tests
  SOURCES core/project/project_test.cpp core/project/project_lock_test.cpp
  DEPS aspect::project)
aspect_add_test(paint_tests
  SOURCES core/paint/brush_test.cpp
  DEPS aspect::paint)
aspect_add_test(drawable_tests
  SOURCES core/drawable/chart_mesh_test.cpp core/drawable/eye_slice_test.cpp core/drawable/overlay_geometry_test.cpp
  DEPS aspect::drawable aspect::capture)
# Labelled apart: OpenGL (Mesa) is not built for the sanitizers' run (.ci/run runs -L core).
aspect_add_test(asset_tests
  SOURCES core/asset/gltf_export_test.cpp
  DEPS aspect::asset aspect::capture nlohmann_json::nlohmann_json
       PkgConfig::IMATH)
aspect_add_test(gpu_tests
  LABEL gpu
  SOURCES core/gpu/surface_renderer_test.cpp core/gpu/asset_renderer_test.cpp
  DEPS aspect::gpu aspect::capture aspect::render)

# The fuzz targets (tests/fuzz/fuzz_targets.h). fuzz_tests replays their committed seeds and every
# input a fuzzer found a defect with, in every build; with ASPECT_FUZZ (clang) each target is also
# a libFuzzer program, <name>_fuzz, that scripts/fuzz.sh runs.
add_library(aspect_fuzz_targets STATIC
  fuzz/fuzz_support.cpp fuzz/obj_fuzz.cpp fuzz/camera_fuzz.cpp fuzz/manifest_fuzz.cpp
  fuzz/samples_fuzz.cpp fuzz/image_fuzz.cpp fuzz/layout_fuzz.cpp fuzz/strokes_fuzz.cpp
  fuzz/points_fuzz.cpp fuzz/asset_fuzz.cpp fuzz/wavelet_fuzz.cpp)
target_include_directories(aspect_fuzz_targets PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/fuzz)
target_link_libraries(aspect_fuzz_targets
  PUBLIC aspect::mesh aspect::subd aspect::camera aspect::project aspect::io aspect::compress
         aspect::capture aspect::paint aspect::asset nlohmann_json::nlohmann_json ZLIB::ZLIB
  PRIVATE aspect_warnings)
aspect_add_test(fuzz_tests
  SOURCES fuzz/fuzz_replay_test.cpp
  DEPS aspect_fuzz_targets)
target_compile_definitions(fuzz_tests PRIVATE ASPECT_FUZZ_DIR="${CMAKE_CURRENT_SOURCE_DIR}/fuzz")
if(ASPECT_FUZZ)
  foreach(target obj camera manifest samples image layout strokes points asset wavelet)
    add_executable(${target}_fuzz fuzz/libfuzzer_main.cpp)
    target_compile_definitions(${target}_fuzz PRIVATE ASPECT_FUZZ_TARGET="${target}")
    target_link_libraries(${target}_fuzz PRIVATE aspect_fuzz_targets aspect_warnings)
    target_link_options(${target}_fuzz PRIVATE -fsanitize=fuzzer)
  endforeach()
endif()

# The editor: the document and its commands without a window (any machine), and the window
# itself under an X server (tests/editor/window; .ci/run gives them Xvfb).
if(ASPECT_BUILD_EDITOR)
  find_package(Qt6 REQUIRED COMPONENTS Test)
  aspect_add_test(editor_tests
    LABEL editor
    SOURCES editor/document/project_document_test.cpp editor/document/autosave_test.cpp
            editor/viewport/orbit_camera_test.cpp editor/editor_test_main.cpp
    DEPS aspect_editor_lib Qt6::Test)
endif()
if(ASPECT_BUILD_EDITOR)
  # One ctest entry for the window tests, run under Xvfb when xvfb-run is there (they skip
  # themselves without a display). Its own main: QApplication needs the display first.
  add_executable(editor_window_tests editor/window/main_window_test.cpp)
  target_link_libraries(editor_window_tests PRIVATE aspect_editor_lib aspect_test_support
                                                    GTest::gtest Qt6::Test aspect_warnings)
  find_program(XVFB_RUN xvfb-run)
  if(XVFB_RUN)
    add_test(NAME editor_window_tests
             COMMAND ${XVFB_RUN} -a -s "-screen 0 1280x1024x24" $<TARGET_FILE:editor_window_tests>)
  else()
    add_test(NAME editor_window_tests COMMAND editor_window_tests)
  endif()
  set_tests_properties(editor_window_tests PROPERTIES LABELS "editor;gui" TIMEOUT 900
                       ENVIRONMENT "QT_QPA_PLATFORM=xcb")
endif()
