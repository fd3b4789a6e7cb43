#pragma once
// The view-independent picture of the surface that an exported asset carries for renderers that
// know nothing of the view-dependent data (glTF's baseColorTexture): at every point, the mean of
// the emitted-light function over the outward hemisphere of directions, blended over the charts
// as the representation blends them.
//
// Layout: one square tile per chart that carries a mesh vertex's texture coordinates (the
// triangle's face chart, which covers its whole quadrant of a ptex face), the chart's grid
// [0, 1]^2 mapped onto the tile's inner texels, with a gutter of edge texels around it so that
// bilinear filtering never reads a neighbouring tile.

#include <vector>

#include "aspect/compress/image_representation.h"
#include "aspect/drawable/chart_mesh.h"
#include "aspect/io/image_io.h"

namespace aspect::asset {

// The representation's mean over the outward hemisphere at a point, per chart and blended: each
// cell's mean over its direction pixels inside the unit disk of its stereographic square,
// weighted by the solid angle each pixel stands for, interpolated between cells.
class HemisphereMean {
 public:
  explicit HemisphereMean(const compress::ImageRepresentation& representation);
  // nullopt where the chart has no data at st.
  std::optional<Vec3> inChart(int chart, const Vec2& st) const;
  // Blended over the charts at the point by their weights; charts of weight 0 there answer only
  // when none with weight does (as ImageRepresentation::radiance).
  std::optional<Vec3> at(const subd::CornerPoint& point) const;

 private:
  const compress::ImageRepresentation* representation_;
  std::vector<size_t> firstCell_;  // per chart, into means_ and valid_
  std::vector<Vec3f> means_;
  std::vector<uint8_t> valid_;
};

// The base colour texture's largest side: what GPUs and WebGL take (tiles shrink to fit).
inline constexpr int kMaxFallbackSide = 8192;

struct FallbackTextureOptions {
  int texelsPerTile = 48;                 // inner texels along each side of a chart's tile, at most
  int gutter = 2;                         // edge texels around each tile
  Vec3 holeColour = Vec3(0.5, 0.0, 0.5);  // surface no sample describes, as render:: draws it
};

struct FallbackTexture {
  io::ImageRGBA image;    // linear; alpha 1
  std::vector<float> uv;  // two per mesh vertex, glTF's convention: (0, 0) the image's top left
  int tiles = 0;
};

// Fails when a mesh vertex has no chart (a mesh not built from the representation's atlas).
Expected<FallbackTexture> bakeFallbackTexture(const compress::ImageRepresentation& representation,
                                              const drawable::ChartMesh& mesh,
                                              const FallbackTextureOptions& options = {});

}  // namespace aspect::asset
