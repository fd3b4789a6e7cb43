# One interface target carries the project's warning flags, so third-party code is not affected.
add_library(aspect_warnings INTERFACE)
target_compile_options(aspect_warnings INTERFACE
  -Wall -Wextra -Wpedantic -Wshadow -Wnon-virtual-dtor -Wcast-align -Woverloaded-virtual
  -Wimplicit-fallthrough)
option(ASPECT_WERROR "Treat warnings as errors" OFF)
if(ASPECT_WERROR)
  target_compile_options(aspect_warnings INTERFACE -Werror)
endif()
