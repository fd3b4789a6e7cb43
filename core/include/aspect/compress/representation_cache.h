#pragma once
// A project's baked image representation, kept in its sidecar folder (NAME.aspect.d/cache/)
// so commands after `aspect bake` (render, the editor, export) look it up instead of baking it
// again. The cache is keyed by everything the bake read: the mesh, every view's samples and
// weight, the reconstruction and layout settings, and the baking code's version. A cache whose
// key differs is stale: it is rebuilt, never used. A damaged one (a page whose hash is wrong, a
// layout for another mesh) is refused by the reader and rebuilt likewise.
//
// The cache is not part of the project: a save never removes it (it is not a sidecar the
// manifest names) and deleting the folder costs only a bake.

#include <filesystem>
#include <optional>
#include <string>

#include "aspect/compress/image_representation_file.h"
#include "aspect/project/project.h"

namespace aspect::compress {

// The key of a bake of `project` with `options` (storage format aside: any stored form of the
// same bake answers).
std::string bakeKey(const project::Project& project, const BakeOptions& options);

// NAME.aspect.d/cache/image.json
std::filesystem::path cachedLayoutPath(const std::filesystem::path& manifestPath);

struct CacheLookup {
  std::optional<ImageRepresentation> representation;  // when fresh and sound
  std::string reason;  // otherwise why not: "none", "stale (...)", or the reader's refusal
  StoredInfo info;     // of the stored one, when it was read
  // A stale bake read back whole, for ImageRepresentation::update to keep its unchanged charts
  // from: only EXR and PNG pages, which read back as the values they were written from
  // (kept tiles then store as the bake from scratch would; JPEG would compress them again).
  std::optional<ImageRepresentation> stale;
};

// The cached representation when its key is `key` and it reads back whole.
CacheLookup lookUpCachedRepresentation(const std::filesystem::path& manifestPath,
                                       const std::string& key, const manifold::Atlas& atlas);

// Stores `representation` as the project's cache (pages, then layout, each atomic), replacing
// what was there, then tidies the cache; the caller holds the project's lock for writing.
Status storeCachedRepresentation(const ImageRepresentation& representation,
                                 const std::filesystem::path& manifestPath,
                                 const StoreOptions& options);

// Removes what a killed bake can leave in the cache folder: temporaries, and pages the layout
// does not name (all pages when there is no readable layout). The caller holds the project's
// lock for writing, so no other bake is under way.
void tidyCache(const std::filesystem::path& manifestPath);

}  // namespace aspect::compress
