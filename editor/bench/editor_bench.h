#pragma once
// aspect-editor --bench: the editor's own figures, measured in a shown window on a project (the
// fish by default), each beside the core's baseline for the same work in the same run:
//   open_fish_seconds        opening the project until the preview has converged
//   orbit_fps_1280x800       frames a second while orbiting (a middle-button drag), the
//                            viewport at 1280 x 800
//   converged_after_stop_ms  from the last orbit frame until the picture is exact again
//   dab_to_pixel_ms          from a brush's mouse event to its pixels in the framebuffer
//   undo_stroke_ms           from undoing a stroke to the pixels restored on screen
// Prints {"benchmark", "machine", "inputs", "figures"} as `aspect bench` does.

#include <nlohmann/json.hpp>

#include <filesystem>

#include "aspect/util/expected.h"

namespace aspect::editor {

class MainWindow;

struct EditorBenchOptions {
  std::filesystem::path project;  // a project with a view named `view` that has an image
  std::string view = "left";
  bool quick = false;  // fewer frames and dabs (tests)
};

// Runs on `window` (shown, nothing open) in the application's event loop. The project is only
// read: every edit is undone and nothing is saved.
Expected<nlohmann::json> runEditorBench(MainWindow& window, const EditorBenchOptions& options);

}  // namespace aspect::editor
