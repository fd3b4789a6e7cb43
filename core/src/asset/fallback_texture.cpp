#include "aspect/asset/fallback_texture.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>

namespace aspect::asset {

HemisphereMean::HemisphereMean(const compress::ImageRepresentation& rep) : representation_(&rep) {
  firstCell_.assign(size_t(rep.chartCount()) + 1, 0);
  for (int c = 0; c < rep.chartCount(); ++c)
    firstCell_[size_t(c) + 1] =
        firstCell_[size_t(c)] + size_t(rep.chart(c).cells) * rep.chart(c).cells;
  means_.assign(firstCell_.back(), Vec3f::Zero());
  valid_.assign(firstCell_.back(), 0);
  tbb::parallel_for(0, rep.chartCount(), [&](int c) {
    const compress::ChartLayout& L = rep.chart(c);
    const int n = L.cells, m = L.directions;
    for (int cy = 0; cy < n; ++cy)
      for (int cx = 0; cx < n; ++cx) {
        if (rep.cellEmpty(c, cx, cy)) continue;
        // A pixel at stereographic (u, v) stands for 4 / (1 + u^2 + v^2)^2 of solid angle per
        // unit area of the square; the unit disk is the outward hemisphere.
        Vec3f sum = Vec3f::Zero();
        float weight = 0.0f;
        for (int j = 0; j < m; ++j)
          for (int i = 0; i < m; ++i) {
            const double u = -L.radius + (i + 0.5) * 2.0 * L.radius / m;
            const double v = -L.radius + (j + 0.5) * 2.0 * L.radius / m;
            const double r2 = u * u + v * v;
            if (r2 > 1.0) continue;
            const float w = float(4.0 / ((1.0 + r2) * (1.0 + r2)));
            sum += w * rep.pixel(c, cx * m + i, cy * m + j);
            weight += w;
          }
        if (weight <= 0.0f) continue;  // m = 1 on a wide square: no pixel inside the disk
        const size_t at = firstCell_[size_t(c)] + size_t(cy) * n + cx;
        means_[at] = sum / weight;
        valid_[at] = 1;
      }
  });
}

std::optional<Vec3> HemisphereMean::inChart(int chart, const Vec2& st) const {
  const compress::ChartLayout& L = representation_->chart(chart);
  if (L.cells == 0) return std::nullopt;
  const int n = L.cells;
  const Vec2 g = compress::gridFromChart(representation_->atlas(), chart, st) * n - Vec2(0.5, 0.5);
  const int gx = int(std::floor(g.x())), gy = int(std::floor(g.y()));
  const double fx = g.x() - gx, fy = g.y() - gy;
  Vec3 sum = Vec3::Zero();
  double weight = 0.0;
  for (int k = 0; k < 4; ++k) {
    const double w = ((k & 1) ? fx : 1.0 - fx) * ((k & 2) ? fy : 1.0 - fy);
    if (w <= 0.0) continue;
    const int cx = std::clamp(gx + (k & 1), 0, n - 1), cy = std::clamp(gy + (k >> 1), 0, n - 1);
    const size_t at = firstCell_[size_t(chart)] + size_t(cy) * n + cx;
    if (!valid_[at]) continue;
    sum += w * means_[at].cast<double>();
    weight += w;
  }
  if (weight <= 0.0) return std::nullopt;
  return Vec3(sum / weight);
}

std::optional<Vec3> HemisphereMean::at(const subd::CornerPoint& point) const {
  const manifold::ChartPoints charts = representation_->atlas().chartsAt(point);
  Vec3 sum = Vec3::Zero();
  double weight = 0.0;
  for (const manifold::ChartPoint& cp : charts) {
    if (cp.weight <= 0.0) continue;
    if (auto c = inChart(cp.chart, cp.st)) {
      sum += cp.weight * *c;
      weight += cp.weight;
    }
  }
  if (weight > 0.0) return Vec3(sum / weight);
  for (const manifold::ChartPoint& cp : charts)
    if (cp.weight <= 0.0)
      if (auto c = inChart(cp.chart, cp.st)) return c;
  return std::nullopt;
}

Expected<FallbackTexture> bakeFallbackTexture(const compress::ImageRepresentation& rep,
                                              const drawable::ChartMesh& mesh,
                                              const FallbackTextureOptions& options) {
  const manifold::Atlas& atlas = rep.atlas();
  const std::vector<drawable::ChartVertex>& vertices = mesh.vertices();
  // Each vertex's tile chart: its triangle's face chart, else its first chart (a face chart
  // whose domain does not hold the whole triangle; not seen on the meshes built here).
  std::vector<int> tileChart(vertices.size(), -1);
  for (size_t i = 0; i < vertices.size(); ++i) {
    const drawable::ChartVertex& v = vertices[i];
    for (int k = 0; k < drawable::kChartsPerVertex && tileChart[i] < 0; ++k)
      if (v.chart[k] >= 0 && v.chart[k] < atlas.chartCount() &&
          atlas.kind(v.chart[k]) == manifold::ChartKind::Face)
        tileChart[i] = v.chart[k];
    if (tileChart[i] < 0) tileChart[i] = v.chart[0];
    if (tileChart[i] < 0 || tileChart[i] >= atlas.chartCount())
      return Error{"vertex " + std::to_string(i) + " of the mesh has no chart of the atlas"};
  }
  std::vector<int> tileOf(size_t(atlas.chartCount()), -1), charts;
  for (int c : tileChart)
    if (tileOf[size_t(c)] < 0) {
      tileOf[size_t(c)] = int(charts.size());
      charts.push_back(c);
    }
  // Square-ish, and at most kMaxSide wide and tall (what renderers take): tiles shrink to fit.
  const int gutter = std::max(0, options.gutter);
  const int columns = std::max(1, int(std::ceil(std::sqrt(double(charts.size())))));
  const int rows = std::max(1, int((charts.size() + size_t(columns) - 1) / size_t(columns)));
  const int inner = std::min(std::max(2, options.texelsPerTile),
                             kMaxFallbackSide / std::max(columns, rows) - 2 * gutter);
  if (inner < 2)
    return Error{std::to_string(charts.size()) + " tiles do not fit a base colour texture of " +
                 std::to_string(kMaxFallbackSide) + " texels"};
  const int side = inner + 2 * gutter;
  FallbackTexture out;
  out.tiles = int(charts.size());
  out.image = io::ImageRGBA(columns * side, rows * side);
  const HemisphereMean mean(rep);
  tbb::parallel_for(0, int(charts.size()), [&](int tile) {
    const int chart = charts[size_t(tile)];
    const int x0 = (tile % columns) * side, y0 = (tile / columns) * side;
    // The inner texels at their centres' grid points. Those outside the chart's domain or
    // without data take their known neighbours' mean, ring by ring, so that filtering at the
    // domain's edge and at unseen surface reads sensible colours; a tile with no data at all is
    // the hole colour.
    std::vector<Vec3> colour(size_t(inner) * inner, Vec3::Zero());
    std::vector<uint8_t> known(size_t(inner) * inner, 0);
    for (int j = 0; j < inner; ++j)
      for (int i = 0; i < inner; ++i) {
        const Vec2 g((i + 0.5) / inner, (j + 0.5) / inner);
        const auto corner = atlas.cornerFromChart(chart, compress::chartFromGrid(atlas, chart, g));
        if (!corner) continue;
        if (auto c = mean.at(*corner)) {
          colour[size_t(j) * inner + i] = *c;
          known[size_t(j) * inner + i] = 1;
        }
      }
    for (int pass = 0; pass < inner; ++pass) {
      std::vector<uint8_t> next = known;
      bool missing = false, grew = false;
      for (int j = 0; j < inner; ++j)
        for (int i = 0; i < inner; ++i) {
          if (known[size_t(j) * inner + i]) continue;
          Vec3 sum = Vec3::Zero();
          int count = 0;
          for (int dy = -1; dy <= 1; ++dy)
            for (int dx = -1; dx <= 1; ++dx) {
              const int x = i + dx, y = j + dy;
              if (x < 0 || y < 0 || x >= inner || y >= inner || !known[size_t(y) * inner + x])
                continue;
              sum += colour[size_t(y) * inner + x];
              ++count;
            }
          if (count > 0) {
            colour[size_t(j) * inner + i] = sum / count;
            next[size_t(j) * inner + i] = 1;
            grew = true;
          } else {
            missing = true;
          }
        }
      known.swap(next);
      if (!missing || !grew) break;
    }
    for (int y = 0; y < side; ++y)
      for (int x = 0; x < side; ++x) {
        const int i = std::clamp(x - gutter, 0, inner - 1),
                  j = std::clamp(y - gutter, 0, inner - 1);
        const Vec3 c =
            known[size_t(j) * inner + i] ? colour[size_t(j) * inner + i] : options.holeColour;
        float* p = out.image.at(x0 + x, y0 + y);
        p[0] = float(c.x());
        p[1] = float(c.y());
        p[2] = float(c.z());
        p[3] = 1.0f;
      }
  });
  out.uv.resize(vertices.size() * 2);
  const double width = out.image.width, height = out.image.height;
  for (size_t i = 0; i < vertices.size(); ++i) {
    const drawable::ChartVertex& v = vertices[i];
    const int chart = tileChart[i], tile = tileOf[size_t(chart)];
    int slot = 0;
    while (v.chart[slot] != chart) ++slot;
    const double x0 = (tile % columns) * side + gutter, y0 = (tile / columns) * side + gutter;
    out.uv[i * 2] = float((x0 + v.grid[slot][0] * inner) / width);
    out.uv[i * 2 + 1] = float((y0 + v.grid[slot][1] * inner) / height);
  }
  return out;
}

}  // namespace aspect::asset
