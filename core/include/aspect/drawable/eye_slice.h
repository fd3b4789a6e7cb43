#pragma once
// The per-eye slice of the image representation (seed section 3's prototype, refilled): for the
// current eye, every chart's 2D texture of the colour toward the eye, each texel looked up toward
// its own direction to the eye. A renderer draws the chart triangles (chart_mesh.h) with one
// texture tap per chart, so a frame costs what a plain textured mesh costs; the 4D lookup is done
// here, on the CPU, only when the eye has moved enough to change it.
//
// Texels. A chart of n cells gets T = t n texels along each axis, texel i at grid coordinate
// (i + 1/2) / T, with t the smallest odd number that gives at least minTexelsPerChart. With an
// odd t every cell centre is a texel centre, so bilinear filtering between texels follows the
// representation's own bilinear interpolation between cells; the texels in between follow the
// direction to the eye across a coarse cell (fine cells, about a view's pixel each, need none).
// Texels store premultiplied RGBA: alpha is 0 outside the chart's domain, in empty cells and on
// texels facing away from the eye (never seen), so filtering never bleeds unknown colour in.
//
// Refills. update() refills a chart when it faces the eye and the direction from any corner of
// its bounding box to the eye has turned by more than the given angle since its last fill (or
// when its data changed, see invalidate). Charts facing away keep their old texels.

#include <atomic>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <vector>

#include "aspect/camera/camera.h"
#include "aspect/compress/image_representation.h"

namespace aspect::drawable {

struct EyeSliceOptions {
  int minTexelsPerChart = 24;  // see the header comment
  int atlasWidth = 4096;       // texels; tiles are packed in rows (shelves) of this width
};

// Where a chart's texels are in the slice atlas: size x size texels from (x, y), inside a one-texel
// gutter that repeats the edge; size 0 when the chart has no data.
struct SliceTile {
  int x = 0, y = 0, size = 0;
};

// Where the colour is seen from: a point (perspective) or a direction (orthographic).
struct Eye {
  Vec3 position = Vec3::Zero();
  Vec3 towardEye = Vec3::UnitZ();  // orthographic: unit, from the surface to the eye
  bool orthographic = false;

  static Eye of(const camera::Camera& camera);
  // Unit direction from `point` to the eye.
  Vec3 from(const Vec3& point) const {
    return orthographic ? towardEye : Vec3((position - point).normalized());
  }
};

class EyeSlice {
 public:
  // Evaluates every texel's surface point once (parallel); the representation must outlive the
  // slice. No texel is filled until update(). With `reuse` (a slice over a representation of the
  // same atlas, with the same options, e.g. the one before an edit) the surface points of every
  // chart whose tile size is unchanged are taken from it instead: they depend on nothing else,
  // so the slice is the same as one made from scratch, at a fraction of the cost (the fish: 0.9
  // s). They are shared, not copied (sharesPoints); `reuse` is only read, and only its points,
  // which nothing changes after construction: it may be updated by another thread meanwhile.
  explicit EyeSlice(const compress::ImageRepresentation& representation,
                    const EyeSliceOptions& options = {}, const EyeSlice* reuse = nullptr);

  // Refills the charts that face `eye` and whose direction to it turned by more than
  // `angleDegrees` since they were filled (0: every facing chart not filled for exactly this
  // eye). Returns the refilled charts, ascending. Parallel over charts. Once `*cancel` is set,
  // charts not yet begun are left as they are (for the next update): an editor stops a refill
  // for an eye it has left.
  std::vector<int> update(const Eye& eye, double angleDegrees = 0.5,
                          const std::atomic<bool>* cancel = nullptr);
  // Fills every texel with a colour that does not depend on the eye (linear RGB at the texel's
  // chart and grid point; nullopt: transparent), e.g. a heat map of coverage. Every chart is then
  // refilled at the next update. Parallel over charts; `colour` is called concurrently.
  void fillWith(const std::function<std::optional<Vec3>(int chart, const Vec2& st)>& colour);
  // Marks charts (or all) for refilling at the next update, whatever the eye: their data changed.
  void invalidate(const std::vector<int>& charts);
  void invalidateAll();

  const compress::ImageRepresentation& representation() const { return *representation_; }
  const EyeSliceOptions& options() const { return options_; }
  int atlasWidth() const { return atlasWidth_; }
  int atlasHeight() const { return atlasHeight_; }
  // RGBA premultiplied, linear, row-major from the top row: the tiles of every chart.
  const std::vector<float>& texels() const { return texels_; }
  const SliceTile& tile(int chart) const { return tiles_[chart]; }
  int chartCount() const { return int(tiles_.size()); }
  long texelCount() const;  // in tiles
  // Whether the chart's surface points are `other`'s own (one slice made reusing the other).
  bool sharesPoints(int chart, const EyeSlice& other) const {
    return points_[chart] == other.points_[chart];
  }
  size_t memoryBytes() const;

 private:
  void fill(int chart, const Eye& eye);
  void fillGutter(int chart);
  bool needsFill(int chart, const Eye& eye, double cosAngle) const;

  struct TexelPoint {
    Vec3f position = Vec3f::Zero();
    Vec3f normal = Vec3f::Zero();
    Vec2 st = Vec2::Zero();
    bool valid = false;
  };
  struct ChartState {
    Bounds3 box;  // of the chart's texel points
    Eye filledFor;
    bool filled = false;
  };

  const compress::ImageRepresentation* representation_;
  EyeSliceOptions options_;
  std::vector<SliceTile> tiles_;
  // Per chart, its texels' surface points, row by row; shared with the slices that reuse them
  // (immutable once made).
  std::vector<std::shared_ptr<const std::vector<TexelPoint>>> points_;
  std::vector<ChartState> state_;
  int atlasWidth_ = 0, atlasHeight_ = 0;
  std::vector<float> texels_;
};

}  // namespace aspect::drawable
