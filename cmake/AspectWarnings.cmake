# One interface target carries the project's warning flags, so third-party code is not affected.
add_library(aspect_warnings INTERFACE)
target_compile_options(aspect_warnings INTERFACE
  -Wall -Wextra -Wpedantic -Wshadow -Wnon-virtual-dtor -Wcast-align -Woverloaded-virtual
  -Wimplicit-fallthrough)
# GCC 12 at -O3 reports false -Wrestrict and -Wstringop-overflow on inlined std::string code
# (GCC bug 105329 and relatives); they point into libstdc++, not at our code. On machines with
# AVX-512 (-march=native) it also reports -Wmaybe-uninitialized inside its own intrinsics
# (_mm256_undefined_pd in avxintrin.h, inlined into Eigen's matrix-vector products): definite
# uses of uninitialised values (-Wuninitialized) are still reported.
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_CXX_COMPILER_VERSION VERSION_LESS 13)
  target_compile_options(aspect_warnings INTERFACE -Wno-restrict -Wno-stringop-overflow
                                                   -Wno-maybe-uninitialized)
endif()
option(ASPECT_WERROR "Treat warnings as errors" OFF)
if(ASPECT_WERROR)
  target_compile_options(aspect_warnings INTERFACE -Werror)
endif()
