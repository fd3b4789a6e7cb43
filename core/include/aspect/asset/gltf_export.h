#pragma once
// Export of the image representation as a glTF 2.0 asset that any glTF viewer opens (README,
// "Exported assets", documents the format; resources/gltf holds the extension's JSON schema):
//   * the display tessellation of the limit surface (drawable::ChartMesh), positions relative to
//     its centre and the node translated there, so far-away geometry keeps its float precision;
//   * a view-independent baseColorTexture (the hemisphere mean, asset/fallback_texture.h) on an
//     unlit material (KHR_materials_unlit: the function is emitted light), for plain viewers;
//   * the view-dependent data in the primitive's ASPECT_view_dependent_texture extension: the
//     per-vertex chart coordinates and weights (as application-specific attributes), the atlas
//     pages (images, or a wavelet's stored form), the chart and cell tables (buffer views) and
//     the reference shader
//     (resources/shaders/asset.vert and asset.frag) that draws them.
// Everything is embedded (a .glb's binary chunk, or a .gltf's base64 buffer), and the file is
// written to a temporary and renamed: one file, never half written.

#include <filesystem>
#include <string>

#include "aspect/asset/fallback_texture.h"
#include "aspect/compress/image_representation.h"
#include "aspect/compress/wavelet_representation.h"
#include "aspect/drawable/chart_mesh.h"
#include "aspect/util/expected.h"
#include "aspect/util/progress.h"

namespace aspect::asset {

inline constexpr const char* kExtensionName = "ASPECT_view_dependent_texture";
// Version 2 stores the cell frames as half floats (version 1, still read, as floats).
inline constexpr int kExtensionVersion = 2;

enum class PageFormat { Jpeg, Png };

// How the atlas pages travel: as images, or as the wavelet representation's stored form
// (compress/wavelet_representation.h), one buffer view that a reader inverts into the same
// pages (the web viewer does it in JavaScript).
enum class AssetRepresentation { Image, Wavelet };

struct ExportOptions {
  AssetRepresentation representation = AssetRepresentation::Image;
  PageFormat format = PageFormat::Jpeg;  // the pages, when they are images
  int quality = 90;                      // JPEG quality, 1 to 100
  compress::WaveletOptions wavelet;      // the pages, when they are a wavelet
  FallbackTextureOptions fallback;
  std::string generator = "Aspect";
};

struct ExportStats {
  size_t fileBytes = 0;
  size_t pageBytes = 0;      // the atlas pages as stored (JPEG, PNG or the wavelet's bytes)
  size_t fallbackBytes = 0;  // the baseColorTexture as stored
  int pages = 0, triangles = 0, vertices = 0, charts = 0;
  long cells = 0;
  float colorScale = 1.0f;
  int fallbackWidth = 0, fallbackHeight = 0;
};

// Writes `output` (.glb binary, .gltf text). `mesh` must be built over the representation's
// atlas, with every chart drawn (no `drawsChart` filter), so that each triangle has its face
// chart for the fallback texture. `progress` (optional) may cancel: nothing is then written.
Status exportGltf(const compress::ImageRepresentation& representation,
                  const drawable::ChartMesh& mesh, const std::filesystem::path& output,
                  const ExportOptions& options = {}, const ProgressCallback& progress = {},
                  ExportStats* stats = nullptr);

}  // namespace aspect::asset
