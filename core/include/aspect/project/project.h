#pragma once
// A project (DESIGN.md section 5): a versioned JSON manifest `NAME.aspect` beside a sidecar folder
// `NAME.aspect.d/` that holds the control mesh, the views' images and their captured samples.
// Sidecar files are named by a hash of their content, so saving never overwrites a file the
// previous manifest refers to: the sidecars are written first, then the manifest is replaced
// atomically, then files no manifest refers to are removed. A crash at any point leaves either
// the old project or the new one.
//
// The manifest (format version 2), pretty-printed, keys in this order:
//   {"format": "aspect-project", "version": 2,
//    "mesh": {"file": "mesh-<hash>.obj", "hash": "<hash>"},
//    "settings": {"direction_bins": 800, "samples_per_direction": 1, "yiq": false},
//    "views": [{"name": "top", "source": 1, "camera": {Camera::toJson},
//               "weight": 1.0,
//               "image": {"file": "image-<hash>.png", "hash": "<hash>"} or null,
//               "image_visible": true,
//               "paint": {"file": "paint-<hash>.png", "hash": "<hash>"} or null,
//               "paint_visible": true,
//               "samples": {"file": "samples-<hash>.bin", "count": 1234,
//                           "checksum": "<hash>"} or null}]}
// <hash> is contentHash() as 16 lowercase hex digits (strings, since JSON readers disagree about
// 64-bit integers). "file" is a plain name inside the sidecar folder. Every field is required and
// unknown fields are refused (they are usually typos); a view without samples has "samples": null.
// Sidecar names: mesh-<hash>.<ext>, image-<hash>.<ext> and paint-<hash>.<ext> (the original
// file's extension, lowercased; none if it is not 1 to 16 letters or digits) and
// samples-<hash>.bin, where the samples hash is the payload checksum.
// Version 1 (before paint layers) is read too: its views have no "image_visible", "paint" or
// "paint_visible" and get an image that is visible and no paint.
//
// A samples sidecar (little-endian):
//   char[8]  magic "ASPSMPL\0"
//   uint32   format version (1)
//   uint32   record size (sizeof(Sample) = 32)
//   uint64   count
//   Sample   records[count]   (the in-memory layout of samples::Sample)
//   uint64   checksum         (contentHash of the records' bytes)
//
// Messages name the file as the caller spelled its path, e.g.
//   "fish.aspect: format version 7 is newer than this Aspect supports (1)",
//   "fish.aspect: views[2].camera: field \"width\" is missing",
//   "fish.aspect.d/samples-0123456789abcdef.bin: damaged (checksum mismatch)".
//
// One writer at a time: two programs saving the same project concurrently would remove each
// other's new sidecars, and a reader loading while a save removes old ones would fail. Callers
// hold the project's lock (aspect/project/project_lock.h): exclusively from before load() until
// after save(), shared around load(). A save also removes what a killed save left behind (its
// temporaries and sidecars no manifest names), which only the lock's holder may do.
// A manifest that is a symbolic link is followed: load() and save() use its target and the
// target's sidecar folder, and a save replaces the target, leaving the link a link.
// POSIX only, like aspect/util/atomic_file.h.

#include <cstdint>
#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "aspect/camera/camera.h"
#include "aspect/samples/sample.h"
#include "aspect/util/expected.h"

namespace aspect::project {

// The manifest's "version"; files with a larger one are refused (written by a newer Aspect).
inline constexpr int kFormatVersion = 2;
// The samples sidecar's own version (its header), refused likewise when larger.
inline constexpr uint32_t kSamplesFormatVersion = 1;

// Valid ranges of the settings, checked by load() and save().
inline constexpr int kMinDirectionBins = 12, kMaxDirectionBins = 64802;
inline constexpr int kMinSamplesPerDirection = 1, kMaxSamplesPerDirection = 64;
inline constexpr size_t kMaxViewNameLength = 64;

struct Settings {
  int directionBinTarget = 800;  // icosahedral bins (seed section 4.1)
  int samplesPerDirection = 1;   // k, the default for rendering
  bool yiq = false;              // reconstruct intensity and chroma separately
};

struct View {
  std::string name;  // unique in the project; [A-Za-z0-9_.-], 1 to 64 characters
  // Unique in the project, in [1, 65535] (0 is left for "no source", the default of
  // Sample::source, so samples never assigned a source are caught); never reused while the view
  // exists.
  samples::SourceId source = 0;
  camera::Camera camera;
  // The image the view's snapshot was captured from (a file io::readImage reads), or none for a
  // view without an image (a camera to paint from later). Absolute: the user's file until the
  // project is saved, the sidecar copy after.
  std::optional<std::filesystem::path> image;
  float weight = 1.0f;                   // the source's weight in reconstruction, >= 0
  std::vector<samples::Sample> samples;  // the snapshot's samples (source == this->source)
  // The view's paint layer: an image at the camera's size, straight alpha (paint/brush.h), laid
  // over the image. A file like `image`: the painter's own until the project is saved, the
  // sidecar copy after.
  std::optional<std::filesystem::path> paint;
  // Whether the image and the paint are in the composite the samples were captured from (hidden
  // layers stay in the project, untouched).
  bool imageVisible = true;
  bool paintVisible = true;
};

class Project {
 public:
  // A new, unsaved project on a mesh file (not parsed here: the caller validates the mesh).
  // Fails if the file cannot be read. meshPath() is made absolute.
  static Expected<Project> create(const std::filesystem::path& meshPath);
  // Reads a manifest and its sidecars. Refuses, with the file and the problem: unreadable or
  // malformed JSON, another format, a newer version, missing fields, a missing or damaged sidecar
  // (wrong size, magic or checksum), duplicate view names or sources.
  // Also refused: unknown fields, settings out of range, a "file" that is not a plain name, a
  // mesh or image whose bytes do not match their hash, a samples count that differs from the
  // manifest's, samples of another source, non-finite s, t or colour, a non-zero reserved field.
  static Expected<Project> load(const std::filesystem::path& manifestPath);
  // Writes sidecars, then the manifest, atomically (see the file comment). On failure the files
  // on disk are those of the previous save.
  // Refuses (before writing anything) what load() would refuse: views edited through findView()
  // into duplicate or bad names, sources or weights, samples of another source, settings out of
  // range. The manifest's folder must exist; its sidecar folder is created. After success,
  // meshPath() and every View::image are the absolute paths of the sidecar copies; saving to a new
  // path (save as) copies every sidecar. On failure the sidecars this save wrote are removed and
  // the project in memory is unchanged.
  Status save(const std::filesystem::path& manifestPath);

  const std::filesystem::path& meshPath() const { return meshPath_; }
  const Settings& settings() const { return settings_; }
  Settings& settings() { return settings_; }

  const std::vector<View>& views() const { return views_; }
  View* findView(const std::string& name);
  const View* findView(const std::string& name) const;
  // Adds a view with a fresh source id; fails on a bad or duplicate name.
  // The id is 1 + the largest in use; if that would pass 65535, the smallest unused one; fails
  // when all 65535 are taken. The pointer is valid until the next addView or removeView.
  Expected<View*> addView(const std::string& name, const camera::Camera& camera);
  bool removeView(const std::string& name);
  // What an editor's undo needs: a view taken out whole, with its source id, so that undo can
  // put it back as it was; put back at an index; moved; renamed. insertView fails on a bad or
  // duplicate name and on a source id that is 0 or in use; indices past the end mean the end.
  std::optional<View> takeView(const std::string& name);
  Status insertView(size_t index, View view);
  bool moveView(const std::string& name, size_t index);  // false: no such view
  Status renameView(const std::string& from, const std::string& to);
  // The view's position in views(), or nothing.
  std::optional<size_t> indexOf(const std::string& name) const;

 private:
  Project() = default;

  // A file whose hash this project computed (on load, or when save wrote or checked it), so a
  // save does not re-read unchanged images. Trusted only while size and modification time match.
  struct KnownFile {
    uint64_t hash = 0;
    uintmax_t size = 0;
    std::filesystem::file_time_type time;
  };

  std::filesystem::path meshPath_;
  Settings settings_;
  std::vector<View> views_;
  std::map<std::filesystem::path, KnownFile> knownFiles_;
};

// The sidecar folder of a manifest: "fish.aspect" -> "fish.aspect.d".
std::filesystem::path sidecarFolder(const std::filesystem::path& manifestPath);

// The file a manifest path names: symbolic links in its last component followed (a link to a
// missing file gives that file's path); anything else as given.
std::filesystem::path resolveManifestPath(const std::filesystem::path& manifestPath);

// The sidecar folder of a project that `path` is, or lies in, after resolving symbolic links, or
// nothing: what commands refuse to write into. A folder "X.d" counts when a file X sits beside it
// and the folder holds a project's lock file or a mesh sidecar (a project always has one).
std::optional<std::filesystem::path> sidecarFolderContaining(const std::filesystem::path& path);
// True when `path` is a project's manifest, by the same test (X beside such an X.d).
bool isProjectManifest(const std::filesystem::path& path);

// The content hash of sidecar names and checksums: 64-bit FNV-1a, written here rather than taken
// from a library because its value is part of the file format: it must be identical on every
// platform and compiler for ever (std::hash is neither), and it costs no dependency. Not
// cryptographic; it detects damage and names content, and a collision among one project's few
// hundred sidecars has odds of about 1e-15.
uint64_t contentHash(std::string_view bytes);
// 16 lowercase hex digits, as in the manifest and the sidecar names.
std::string hashHex(uint64_t hash);

// True for names accepted by addView: [A-Za-z0-9_.-], 1 to 64 characters.
bool isValidViewName(std::string_view name);

}  // namespace aspect::project
