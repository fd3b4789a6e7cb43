cmake_minimum_required(VERSION 3.25)
project(Aspect VERSION 0.1.0 LANGUAGES CXX
        DESCRIPTION "Painting and authoring view-dependent textures on manifold surfaces")

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(ASPECT_BUILD_TESTS "Build the GoogleTest suite" ON)
option(ASPECT_BUILD_EDITOR "Build the Qt 6 editor (aspect-editor)" ON)
option(ASPECT_NATIVE "Optimise for this machine's CPU (-march=native)" ON)
set(ASPECT_SANITIZE "" CACHE STRING "Sanitizers to build with, e.g. address,undefined")
# The libFuzzer programs (tests/fuzz, run by scripts/fuzz.sh): clang only, always with the
# sanitizers. The modules that parse files are instrumented for coverage (core/CMakeLists.txt).
option(ASPECT_FUZZ "Build the libFuzzer programs (clang; implies address,undefined)" OFF)
if(ASPECT_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "ASPECT_FUZZ needs clang and its libFuzzer "
                        "(-DCMAKE_CXX_COMPILER=clang++-14, or the sanitize preset)")
  endif()
  if(NOT ASPECT_SANITIZE)
    set(ASPECT_SANITIZE address,undefined)
  endif()
endif()

list(APPEND CMAKE_MODULE_PATH "${CMAKE_CURRENT_SOURCE_DIR}/cmake")
include(AspectWarnings)
include(AspectDependencies)

if(ASPECT_NATIVE)
  # OpenSubdiv evaluation and the vectorised kernels gain up to 2.7x from it (DESIGN.md section 4).
  add_compile_options(-march=native)
endif()
if(ASPECT_SANITIZE)
  add_compile_options(-fsanitize=${ASPECT_SANITIZE} -fno-omit-frame-pointer -fno-sanitize-recover=all)
  add_link_options(-fsanitize=${ASPECT_SANITIZE})
endif()

add_subdirectory(core)
if(ASPECT_BUILD_EDITOR)
  add_subdirectory(editor)
endif()
add_subdirectory(examples)

if(ASPECT_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
