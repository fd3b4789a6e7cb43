#include "aspect/drawable/eye_slice.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <numeric>

#include "aspect/util/check.h"

namespace aspect::drawable {
namespace {

// A chart faces the eye when one of its texels does, with this much slack past the silhouette
// (its texels there are still filtered into the silhouette's pixels).
constexpr double kFacingSlack = 0.2;

bool sameEye(const Eye& a, const Eye& b) {
  return a.orthographic == b.orthographic &&
         (a.orthographic ? a.towardEye == b.towardEye : a.position == b.position);
}

}  // namespace

Eye Eye::of(const camera::Camera& camera) {
  Eye eye;
  eye.orthographic = camera.orthographic();
  eye.position = camera.position();
  eye.towardEye = -camera.forward().normalized();
  return eye;
}

EyeSlice::EyeSlice(const compress::ImageRepresentation& representation,
                   const EyeSliceOptions& options, const EyeSlice* reuse)
    : representation_(&representation), options_(options) {
  const int charts = representation.chartCount();
  tiles_.assign(charts, {});
  state_.assign(charts, {});
  points_.assign(charts, nullptr);

  // Shelf packing, tallest first: tiles are square, so rows of equal sizes waste little. Each
  // tile has a one-texel gutter copying its edge, so bilinear taps at its outermost texel
  // centres and beyond read the edge (as the representation holds its outermost cells).
  std::vector<int> order(charts);
  std::iota(order.begin(), order.end(), 0);
  for (int c = 0; c < charts; ++c) {
    const int n = representation.chart(c).cells;
    if (n == 0) continue;
    int perCell = 1;
    while (perCell * n < options.minTexelsPerChart) perCell += 2;
    tiles_[c].size = perCell * n;
  }
  std::stable_sort(order.begin(), order.end(),
                   [&](int a, int b) { return tiles_[a].size > tiles_[b].size; });
  atlasWidth_ = std::max(options.atlasWidth, 1);
  int x = 0, y = 0, shelf = 0;
  for (int c : order) {
    SliceTile& t = tiles_[c];
    if (t.size == 0) continue;
    const int outer = t.size + 2;
    ASPECT_CHECK(outer <= atlasWidth_);
    if (x + outer > atlasWidth_) {
      x = 0;
      y += shelf;
      shelf = 0;
    }
    t.x = x + 1;
    t.y = y + 1;
    x += outer;
    shelf = std::max(shelf, outer);
  }
  atlasHeight_ = std::max(y + shelf, 1);
  texels_.assign(size_t(atlasWidth_) * atlasHeight_ * 4, 0.0f);

  const manifold::Atlas& atlas = representation.atlas();
  if (reuse && (&reuse->representation().atlas() != &atlas || reuse->chartCount() != charts ||
                reuse->options_.minTexelsPerChart != options.minTexelsPerChart))
    reuse = nullptr;
  tbb::parallel_for(0, charts, [&](int c) {
    const int size = tiles_[c].size;
    if (reuse && reuse->tiles_[c].size == size) {
      points_[c] = reuse->points_[c];
      state_[c].box = reuse->state_[c].box;
      return;
    }
    auto points = std::make_shared<std::vector<TexelPoint>>(size_t(size) * size);
    Bounds3 box;
    for (int j = 0; j < size; ++j)
      for (int i = 0; i < size; ++i) {
        TexelPoint& p = (*points)[size_t(j) * size + i];
        const Vec2 g((i + 0.5) / size, (j + 0.5) / size);
        p.st = compress::chartFromGrid(atlas, c, g);
        if (auto e = atlas.embed(c, p.st)) {
          p.position = e->position.cast<float>();
          p.normal = e->normal.cast<float>();
          p.valid = true;
          box.add(e->position);
        }
      }
    state_[c].box = box;
    points_[c] = std::move(points);
  });
}

long EyeSlice::texelCount() const {
  long sum = 0;
  for (const SliceTile& t : tiles_) sum += long(t.size) * t.size;
  return sum;
}

size_t EyeSlice::memoryBytes() const {
  // The points count whole, though another slice may share them.
  size_t points = 0;
  for (const auto& p : points_) points += p ? p->capacity() * sizeof(TexelPoint) : 0;
  return texels_.capacity() * sizeof(float) + points + tiles_.capacity() * sizeof(SliceTile) +
         state_.capacity() * sizeof(ChartState);
}

void EyeSlice::invalidate(const std::vector<int>& charts) {
  for (int c : charts)
    if (c >= 0 && c < chartCount()) state_[c].filled = false;
}

void EyeSlice::invalidateAll() {
  for (ChartState& s : state_) s.filled = false;
}

bool EyeSlice::needsFill(int chart, const Eye& eye, double cosAngle) const {
  const ChartState& s = state_[chart];
  if (tiles_[chart].size == 0 || s.box.empty()) return false;
  if (s.filled) {
    if (sameEye(s.filledFor, eye)) return false;
    if (cosAngle < 1.0) {
      bool turned = false;
      for (int k = 0; k < 8 && !turned; ++k) {
        const Vec3 corner((k & 1) ? s.box.max.x() : s.box.min.x(),
                          (k & 2) ? s.box.max.y() : s.box.min.y(),
                          (k & 4) ? s.box.max.z() : s.box.min.z());
        turned = s.filledFor.from(corner).dot(eye.from(corner)) < cosAngle;
      }
      if (!turned) return false;
    }
  }
  // Facing: some texel sees the eye (within the slack).
  for (const TexelPoint& p : *points_[chart]) {
    if (p.valid && p.normal.cast<double>().dot(eye.from(p.position.cast<double>())) > -kFacingSlack)
      return true;
  }
  return false;
}

void EyeSlice::fill(int chart, const Eye& eye) {
  const SliceTile& t = tiles_[chart];
  for (int j = 0; j < t.size; ++j) {
    float* row = texels_.data() + (size_t(t.y + j) * atlasWidth_ + t.x) * 4;
    for (int i = 0; i < t.size; ++i) {
      const TexelPoint& p = (*points_[chart])[size_t(j) * t.size + i];
      float* texel = row + size_t(i) * 4;
      std::optional<Vec3> colour;
      if (p.valid)
        colour = representation_->radianceInChart(chart, p.st, eye.from(p.position.cast<double>()));
      if (colour) {
        for (int c = 0; c < 3; ++c) texel[c] = float((*colour)[c]);
        texel[3] = 1.0f;
      } else {
        std::fill(texel, texel + 4, 0.0f);
      }
    }
  }
  fillGutter(chart);
  state_[chart].filledFor = eye;
  state_[chart].filled = true;
}

void EyeSlice::fillGutter(int chart) {
  const SliceTile& t = tiles_[chart];
  // Columns, then rows (corners included).
  auto texelAt = [&](int i, int j) {
    return texels_.data() + (size_t(t.y + j) * atlasWidth_ + t.x + i) * 4;
  };
  for (int j = 0; j < t.size; ++j) {
    std::copy_n(texelAt(0, j), 4, texelAt(-1, j));
    std::copy_n(texelAt(t.size - 1, j), 4, texelAt(t.size, j));
  }
  std::copy_n(texelAt(-1, 0), size_t(t.size + 2) * 4, texelAt(-1, -1));
  std::copy_n(texelAt(-1, t.size - 1), size_t(t.size + 2) * 4, texelAt(-1, t.size));
}

void EyeSlice::fillWith(
    const std::function<std::optional<Vec3>(int chart, const Vec2& st)>& colour) {
  tbb::parallel_for(0, chartCount(), [&](int chart) {
    const SliceTile& t = tiles_[chart];
    for (int j = 0; j < t.size; ++j) {
      float* row = texels_.data() + (size_t(t.y + j) * atlasWidth_ + t.x) * 4;
      for (int i = 0; i < t.size; ++i) {
        const TexelPoint& p = (*points_[chart])[size_t(j) * t.size + i];
        const std::optional<Vec3> c = p.valid ? colour(chart, p.st) : std::nullopt;
        float* texel = row + size_t(i) * 4;
        for (int k = 0; k < 3; ++k) texel[k] = c ? float((*c)[k]) : 0.0f;
        texel[3] = c ? 1.0f : 0.0f;
      }
    }
    if (t.size > 0) fillGutter(chart);
    state_[chart].filled = false;  // no eye's colours: the next update fills it again
  });
}

std::vector<int> EyeSlice::update(const Eye& eye, double angleDegrees,
                                  const std::atomic<bool>* cancel) {
  const double cosAngle = angleDegrees > 0 ? std::cos(angleDegrees * kPi / 180.0) : 1.0;
  std::vector<uint8_t> refill(chartCount(), 0);
  tbb::parallel_for(0, chartCount(), [&](int c) {
    if (cancel && cancel->load(std::memory_order_relaxed)) return;
    if (needsFill(c, eye, cosAngle)) {
      fill(c, eye);
      refill[c] = 1;
    }
  });
  std::vector<int> charts;
  for (int c = 0; c < chartCount(); ++c)
    if (refill[c]) charts.push_back(c);
  return charts;
}

}  // namespace aspect::drawable
