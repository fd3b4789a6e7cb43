# Example programs. They are run by hand, never by the build or the tests; each source file's
# header says what it shows and how to run it.

# The nine "scanned drawings" in examples/fish-views (the report's hand-drawn fish, section 8.3).
# It links only the modules it uses, so it builds while unrelated modules are being changed.
add_executable(make_fish_drawings make_fish_drawings.cpp)
target_link_libraries(make_fish_drawings PRIVATE
  aspect::mesh aspect::subd aspect::raycast aspect::camera aspect::io aspect_warnings)
