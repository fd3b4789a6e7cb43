# The `aspect` command line: the headless face of every capability.
add_executable(aspect
  main.cpp
  cli_support.cpp
  cmd_info.cpp
  cmd_charts.cpp
  cmd_bench.cpp
  cmd_project.cpp
  cmd_edit.cpp
  image_args.cpp
  camera_args.cpp
  project_session.cpp
  cmd_eval.cpp
  cmd_synth.cpp
  cmd_repair.cpp
  cmd_export.cpp
  bench_geometry.cpp
  bench_reconstruct.cpp
  bench_synthetic.cpp
  bench_image.cpp
  bench_fish.cpp
  bench_compress.cpp)
target_link_libraries(aspect PRIVATE aspect::core CLI11::CLI11 TBB::tbb nlohmann_json::nlohmann_json embree
                                     aspect_warnings)
target_compile_definitions(aspect PRIVATE ASPECT_VERSION="${PROJECT_VERSION}"
                                          ASPECT_EXAMPLES_DIR="${PROJECT_SOURCE_DIR}/examples"
                                          ASPECT_BUILD_TYPE="${CMAKE_BUILD_TYPE}")
