#pragma once
// The image representation on disk: a small JSON layout file beside its atlas pages, images any
// tool opens (OpenImageIO writes and reads them).
//
//   NAME.json    {"format": "aspect-image-representation", "version": 1,
//                 "key": "<the caller's: what the representation was baked from>",
//                 "charts": 1694, "pixel_format": "exr" | "png" | "jpeg", "quality": 90,
//                 "pages": [{"file": "NAME-<hash>.exr", "width": 4096, "height": 3011,
//                            "hash": "<contentHash, 16 hex digits>"}],
//                 "tiles": [[cells, directions, radius, page, x, y] per chart ([0, 0, 1, 0, 0, 0]
//                           for a chart without samples)],
//                 "empty_cells": [[chart, cell, cell, ...], ...],
//                 "chart_keys": ["<ImageRepresentation::chartKey, 16 hex digits>" per chart]
//                               (optional: without it a later bake keeps no tile)}
//   NAME-<hash>.ext  the pages, named by their content's hash: linear half-float EXR (keeps high
//                dynamic range), or 8-bit sRGB PNG or JPEG (values above 1 are clipped; JPEG at
//                the given quality). The same pixels make the same bytes.
//
// Pages are written first and the layout last, each atomically, so a layout never names a page
// that is not there, and a new bake never overwrites the pages of the layout it replaces; every
// page's hash is checked on reading, so a damaged, truncated or foreign page is refused, never
// drawn. Pages no layout names are the writer's to remove (compress::tidyCache).

#include <filesystem>
#include <string>

#include "aspect/compress/image_representation.h"

namespace aspect::compress {

enum class PixelFormat { Exr, Png, Jpeg };
const char* extensionOf(PixelFormat format);                      // "exr", "png", "jpg"
Expected<PixelFormat> parsePixelFormat(const std::string& name);  // exr, png, jpeg (or jpg)

struct StoreOptions {
  PixelFormat format = PixelFormat::Exr;
  int jpegQuality = 90;  // 1 to 100
  std::string key;       // stored as it is; readers compare it to decide whether it is stale
};

// Writes `layoutPath` (NAME.json) and its pages beside it. Fails, with the file named, on a write
// error or a quality out of range.
Status writeImageRepresentation(const ImageRepresentation& representation,
                                const std::filesystem::path& layoutPath,
                                const StoreOptions& options);

// What a layout file says about itself, without reading its pages.
struct StoredInfo {
  std::string key;
  PixelFormat format = PixelFormat::Exr;
  int quality = 0;
  std::vector<std::filesystem::path> pages;  // absolute
  uintmax_t bytes = 0;                       // the layout and its pages on disk
};
Expected<StoredInfo> readImageRepresentationInfo(const std::filesystem::path& layoutPath);

// Reads a stored representation for `atlas` (which must outlive it). Refuses, naming the file: a
// malformed or foreign layout, a newer version, a layout for another mesh (chart count, tiles),
// a missing, damaged or resized page.
Expected<ImageRepresentation> readImageRepresentation(const std::filesystem::path& layoutPath,
                                                      const manifold::Atlas& atlas);

}  // namespace aspect::compress
