#pragma once
// Inverse painting's strokes (seed section 3): a brush dragged across a view's paint layer, an
// image at the view camera's size. The layer is composited over the view's imported image and
// the result captured as the view's samples (capture/snapshot.h), so what the artist paints from
// a view is what the surface looks like from there.
//
// A stroke lays round dabs along its path, a quarter of the radius apart, and keeps for every
// pixel the strongest coverage any of its dabs gave it; the stroke's colour is then laid over
// the layer as it was before the stroke with that coverage times the opacity. So a stroke never
// grows more opaque than its opacity where it crosses itself, as in common painting programs; a
// new stroke builds on the last. The eraser lowers the layer's alpha the same way.

#include <optional>
#include <string>
#include <vector>

#include "aspect/io/image_io.h"
#include "aspect/util/expected.h"
#include "aspect/util/math.h"

namespace aspect::paint {

struct Brush {
  Vec3 colour = Vec3(0.0, 0.0, 0.0);  // linear RGB
  double radius = 8.0;                // pixels of the layer, > 0
  double hardness = 0.8;              // in [0, 1]: the fraction of the radius at full coverage
  double opacity = 1.0;               // in [0, 1]
  bool eraser = false;
};

struct StrokePoint {
  Vec2 position = Vec2::Zero();  // layer pixels, (0, 0) the top-left corner
  double pressure = 1.0;         // in [0, 1]: scales the radius (a tablet; 1 for a mouse)
};

struct Stroke {
  Brush brush;
  std::vector<StrokePoint> points;
};

// Pixels [x0, x1) x [y0, y1).
struct PixelRect {
  int x0 = 0, y0 = 0, x1 = 0, y1 = 0;
  bool empty() const { return x1 <= x0 || y1 <= y0; }
  void unite(const PixelRect& other);
};

// A brush's coverage at distance d from a dab's centre of radius r: 1 within hardness * r, then
// a smooth fall to 0 at r (at least one pixel wide, so hard brushes are antialiased).
double dabCoverage(double d, double r, double hardness);

// Paints one stroke into a layer point by point (the editor calls it as the mouse moves).
class StrokePainter {
 public:
  // The layer must outlive the painter and keep its size.
  StrokePainter(io::ImageRGBA& layer, const Brush& brush);
  // Dabs from the last point to `point` (a single dab at the first); returns the pixels changed.
  PixelRect addPoint(const StrokePoint& point);
  // All the pixels the stroke changed so far, and the layer as the stroke found it.
  const PixelRect& changed() const { return changed_; }
  const io::ImageRGBA& before() const { return before_; }

 private:
  void dab(const Vec2& centre, double radius, PixelRect& changed);
  // How far a point lies outside the layer's rectangle (0 inside).
  double distanceOffLayer(const Vec2& p) const;
  void composite(const PixelRect& rect);

  io::ImageRGBA& layer_;
  Brush brush_;
  io::ImageRGBA before_;         // the layer as the stroke found it (only `changed_` is read)
  std::vector<float> coverage_;  // the strongest dab coverage per pixel so far
  std::optional<StrokePoint> last_;
  double toNextDab_ = 0.0;  // path length to the next dab
  PixelRect changed_;
};

// Paints whole strokes (aspect paint); refuses, naming `sourceName`, strokes whose brush is out
// of range. Returns the pixels changed.
Expected<PixelRect> paintStrokes(io::ImageRGBA& layer, const std::vector<Stroke>& strokes,
                                 const std::string& sourceName);

// Strokes as JSON (the format `aspect paint --strokes` reads, documented in the README):
//   [{"colour": [r, g, b] (sRGB, 0 to 1), "radius": px, "hardness": h, "opacity": o,
//     "eraser": false, "points": [[x, y], [x, y, pressure], ...]}, ...]
// "hardness", "opacity", "eraser" and a point's pressure are optional (0.8, 1, false, 1).
Expected<std::vector<Stroke>> parseStrokes(std::string_view text, const std::string& sourceName);
std::string strokesToJson(const std::vector<Stroke>& strokes);

// `paint` over `image` (straight alpha, linear, the same size): what a view's samples are
// captured from. Either may be absent; with neither the result is empty (0 x 0).
io::ImageRGBA composite(const io::ImageRGBA* image, const io::ImageRGBA* paint);
// The same for the pixels of `rect` only, written into `out` (of the images' size): a stroke's
// dabs as they come.
void compositeInto(io::ImageRGBA& out, const io::ImageRGBA* image, const io::ImageRGBA* paint,
                   const PixelRect& rect);

}  // namespace aspect::paint
