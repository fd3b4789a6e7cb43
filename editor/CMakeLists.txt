# The editor: `aspect_editor_lib` holds all of it (documents, commands, the viewport, docks and
# the main window), so the tests drive the same code; `aspect-editor` is main.cpp alone.
find_package(Qt6 6.4 REQUIRED COMPONENTS Widgets OpenGLWidgets Concurrent)

set(CMAKE_AUTOMOC ON)

add_library(aspect_editor_lib STATIC
  document/project_document.cpp
  document/commands.cpp
  document/image_import.cpp
  document/autosave.cpp
  preview/preview_engine.cpp
  viewport/orbit_camera.cpp
  viewport/viewport.cpp
  viewport/viewport_surface.cpp
  docks/views_dock.cpp
  docks/blend_dock.cpp
  docks/paint_dock.cpp
  docks/direction_sphere.cpp
  dialogs/camera_dialog.cpp
  dialogs/point_pairs_dialog.cpp
  dialogs/export_dialog.cpp
  bench/editor_bench.cpp
  window/main_window.cpp)
target_include_directories(aspect_editor_lib PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
# The icons (SVG, drawn by Qt's SVG icon engine, libqt6svg6) inside the program, as :/icons/NAME.
qt_add_resources(aspect_editor_lib "icons"
  PREFIX "/icons"
  BASE ${PROJECT_SOURCE_DIR}/resources/icons
  FILES ${PROJECT_SOURCE_DIR}/resources/icons/aspect.svg
        ${PROJECT_SOURCE_DIR}/resources/icons/navigate.svg
        ${PROJECT_SOURCE_DIR}/resources/icons/brush.svg
        ${PROJECT_SOURCE_DIR}/resources/icons/eraser.svg
        ${PROJECT_SOURCE_DIR}/resources/icons/eyedropper.svg
        ${PROJECT_SOURCE_DIR}/resources/icons/add.svg
        ${PROJECT_SOURCE_DIR}/resources/icons/camera.svg
        ${PROJECT_SOURCE_DIR}/resources/icons/import.svg
        ${PROJECT_SOURCE_DIR}/resources/icons/up.svg
        ${PROJECT_SOURCE_DIR}/resources/icons/down.svg
        ${PROJECT_SOURCE_DIR}/resources/icons/delete.svg)
target_link_libraries(aspect_editor_lib
  PUBLIC aspect::core Qt6::Widgets Qt6::OpenGLWidgets Qt6::Concurrent
  PRIVATE aspect_warnings TBB::tbb nlohmann_json::nlohmann_json)
# Qt's headers use `emit`, `signals` and `slots` as macros only in the editor's own code.
target_compile_definitions(aspect_editor_lib PUBLIC QT_NO_KEYWORDS
                                                    ASPECT_VERSION="${PROJECT_VERSION}")

add_executable(aspect-editor main.cpp)
target_link_libraries(aspect-editor PRIVATE aspect_editor_lib aspect_warnings)
