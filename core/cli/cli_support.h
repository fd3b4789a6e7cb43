#pragma once
// What every subcommand shares: the bad-input exit path and loading the surface stack.

#include <CLI/CLI.hpp>

#include <filesystem>
#include <memory>
#include <string>

#include "aspect/camera/camera.h"
#include "aspect/manifold/atlas.h"
#include "aspect/mesh/control_mesh.h"
#include "aspect/subd/limit_surface.h"
#include "aspect/workspace/workspace.h"

namespace aspect::cli {

// Exit status for bad input (a file that cannot be used, a malformed argument).
inline constexpr int kBadInput = 2;

// Thrown by commands for bad input; main prints "aspect: <message>" and exits with 2.
struct BadInput {
  std::string message;
};

// A mesh with its limit surface and atlas (the core's, shared with the editor).
using LoadedSurface = workspace::Surface;

// Loads MESH (OBJ) and builds its limit surface and atlas; throws BadInput on failure.
LoadedSurface loadSurface(const std::filesystem::path& meshPath);

// The camera at another size (--width/--height), keeping its aspect ratio when only one side is
// given; 0 leaves a side as it is. Throws BadInput for sizes out of range.
camera::Camera resizedCamera(const camera::Camera& camera, int width, int height);

// Throws BadInput for an output path that would damage a project: one in a project's sidecar
// folder (its files are Aspect's alone) or, unless `manifestAllowed` (`new -o`), a manifest.
void refuseProjectOutput(const std::filesystem::path& output, bool manifestAllowed = false);

// A number in [0, 1] for options such as thresholds. CLI::Range lets NaN through (every
// comparison with it is false).
CLI::Validator unitInterval();

// Unwraps an Expected or throws BadInput with its message.
template <class T>
T orBadInput(Expected<T> e) {
  if (!e.ok()) throw BadInput{e.error().message};
  return std::move(e).value();
}
inline void orBadInput(const Status& s) {
  if (!s.ok()) throw BadInput{s.error().message};
}

// Each subcommand registers itself; the callback runs the command.
void addInfoCommand(CLI::App& app);
void addChartsCommand(CLI::App& app);
void addBenchCommand(CLI::App& app);
void addProjectCommands(CLI::App& app);  // new, add-view, render, bake
void addEditCommands(CLI::App& app);     // show, remove-view, rename-view, set, paint
void addEvalCommand(CLI::App& app);
void addSynthCommand(CLI::App& app);
void addRepairCommand(CLI::App& app);
void addExportCommand(CLI::App& app);

}  // namespace aspect::cli
