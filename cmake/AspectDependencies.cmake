# Every third-party library Aspect uses, found the way that works with Debian 12's packages.
find_package(Threads REQUIRED)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(TBB REQUIRED)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(tinyobjloader REQUIRED)
find_package(TinyGLTF REQUIRED)
find_package(embree 3 REQUIRED)
find_package(PkgConfig REQUIRED)

# Debian's OpenSubdivConfig.cmake points at a static library that is not shipped (DESIGN.md 4).
find_path(OPENSUBDIV_INCLUDE_DIR opensubdiv/version.h REQUIRED)
find_library(OPENSUBDIV_CPU_LIBRARY osdCPU REQUIRED)
add_library(aspect_opensubdiv INTERFACE)
target_include_directories(aspect_opensubdiv SYSTEM INTERFACE ${OPENSUBDIV_INCLUDE_DIR})
target_link_libraries(aspect_opensubdiv INTERFACE ${OPENSUBDIV_CPU_LIBRARY})

# OpenImageIO's CMake config references a missing OpenCV include; pkg-config works.
pkg_check_modules(OIIO REQUIRED IMPORTED_TARGET OpenImageIO)
# libpng directly, to check PNGs quietly before OpenImageIO reads them (image_io.cpp).
find_package(PNG REQUIRED)
find_package(ZLIB REQUIRED)  # the wavelet representation deflates its coefficients
# Half floats (an exported asset's cell frames); Imath comes with OpenImageIO.
pkg_check_modules(IMATH REQUIRED IMPORTED_TARGET Imath)
# OpenGL and EGL entry points, loaded at run time (the GPU renderer; DESIGN.md section 4).
pkg_check_modules(EPOXY REQUIRED IMPORTED_TARGET epoxy)

if(ASPECT_BUILD_TESTS)
  find_package(GTest REQUIRED)
endif()
