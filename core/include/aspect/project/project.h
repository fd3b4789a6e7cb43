#pragma once
// A project (DESIGN.md section 5): a versioned JSON manifest `NAME.aspect` beside a sidecar folder
// `NAME.aspect.d/` that holds the control mesh, the views' images and their captured samples.
// Sidecar files are named by a hash of their content, so saving never overwrites a file the
// previous manifest refers to: the sidecars are written first, then the manifest is replaced
// atomically, then files no manifest refers to are removed. A crash at any point leaves either
// the old project or the new one.

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "aspect/camera/camera.h"
#include "aspect/samples/sample.h"
#include "aspect/util/expected.h"

namespace aspect::project {

// The manifest's "version"; files with a larger one are refused (written by a newer Aspect).
inline constexpr int kFormatVersion = 1;

struct Settings {
  int directionBinTarget = 800;   // icosahedral bins (seed section 4.1)
  int samplesPerDirection = 1;    // k, the default for rendering
  bool yiq = false;               // reconstruct intensity and chroma separately
};

struct View {
  std::string name;  // unique in the project; [A-Za-z0-9_.-], 1 to 64 characters
  samples::SourceId source = 0;  // unique in the project, never reused while the view exists
  camera::Camera camera;
  // The image the view's snapshot was captured from (a file OpenImageIO reads), or none for a
  // view without an image (a camera to paint from later). Absolute: the user's file until the
  // project is saved, the sidecar copy after.
  std::optional<std::filesystem::path> image;
  float weight = 1.0f;                  // the source's weight in reconstruction, >= 0
  std::vector<samples::Sample> samples;  // the snapshot's samples (source == this->source)
};

class Project {
 public:
  // A new, unsaved project on a mesh file (not parsed here: the caller validates the mesh).
  // Fails if the file cannot be read.
  static Expected<Project> create(const std::filesystem::path& meshPath);
  // Reads a manifest and its sidecars. Refuses, with the file and the problem: unreadable or
  // malformed JSON, another format, a newer version, missing fields, a missing or damaged sidecar
  // (wrong size, magic or checksum), duplicate view names or sources.
  static Expected<Project> load(const std::filesystem::path& manifestPath);
  // Writes sidecars, then the manifest, atomically (see the file comment). On failure the files
  // on disk are those of the previous save.
  Status save(const std::filesystem::path& manifestPath);

  const std::filesystem::path& meshPath() const { return meshPath_; }
  const Settings& settings() const { return settings_; }
  Settings& settings() { return settings_; }

  const std::vector<View>& views() const { return views_; }
  View* findView(const std::string& name);
  const View* findView(const std::string& name) const;
  // Adds a view with a fresh source id; fails on a bad or duplicate name.
  Expected<View*> addView(const std::string& name, const camera::Camera& camera);
  bool removeView(const std::string& name);

 private:
  std::filesystem::path meshPath_;
  Settings settings_;
  std::vector<View> views_;
};

// The sidecar folder of a manifest: "fish.aspect" -> "fish.aspect.d".
std::filesystem::path sidecarFolder(const std::filesystem::path& manifestPath);

}  // namespace aspect::project
