#include "aspect/compress/image_representation.h"

#include <gtest/gtest.h>

#include <map>
#include <optional>
#include <random>
#include <tuple>

#include "aspect/capture/snapshot.h"
#include "aspect/io/image_metrics.h"
#include "aspect/render/reconstruction_render.h"
#include "test_scene.h"

namespace aspect::compress {
namespace {

io::ImageRGBA flatImage(int w, int h, const Vec3& c) {
  io::ImageRGBA image(w, h);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      float* p = image.at(x, y);
      p[0] = float(c.x());
      p[1] = float(c.y());
      p[2] = float(c.z());
      p[3] = 1.0f;
    }
  return image;
}

// Like a drawing: smooth colour and hatching in image space, different in every view.
io::ImageRGBA patternImage(int w, int h, int seed) {
  io::ImageRGBA image(w, h);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      float* p = image.at(x, y);
      const double u = double(x) / w, v = double(y) / h;
      p[0] = float(0.5 + 0.4 * std::sin(11.0 * u + seed + 5.0 * v));
      p[1] = float(0.5 + 0.4 * std::sin(9.0 * v * (1 + 0.1 * seed)));
      p[2] = float(0.5 + 0.3 * std::sin(0.6 * (x + 2 * y) + seed));
      p[3] = 1.0f;
    }
  return image;
}

void addView(samples::SampleStore& store, const test::SurfaceScene& s, const camera::Camera& cam,
             const io::ImageRGBA& image, samples::SourceId source) {
  auto captured = capture::captureSnapshot(*s.atlas, *s.scene, cam, image, source, "view");
  ASSERT_TRUE(captured.ok()) << captured.error().message;
  ASSERT_TRUE(store.setSource(source, *captured));
}

io::ImageRGBA renderImage(const ImageRepresentation& rep, const test::SurfaceScene& s,
                          const camera::Camera& cam,
                          render::ReconstructionRenderStats* stats = {}) {
  auto image = render::renderRadiance(
      [&](const subd::PtexCoord& p, const Vec3& d) { return rep.radiance(p, d); }, *s.scene, cam,
      {}, {}, stats);
  EXPECT_TRUE(image.has_value());
  return image ? *image : io::ImageRGBA();
}

TEST(ImageRepresentation, GridMapsEveryChartDomainOntoTheUnitSquareAndBack) {
  test::SurfaceScene s("fish.obj");
  const manifold::Atlas& atlas = *s.atlas;
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  for (int c = 0; c < atlas.chartCount(); ++c) {
    for (int i = 0; i < 20; ++i) {
      const Vec2 g(unit(rng), unit(rng));
      EXPECT_LT((gridFromChart(atlas, c, chartFromGrid(atlas, c, g)) - g).norm(), 1e-12);
    }
    if (atlas.kind(c) == manifold::ChartKind::Edge &&
        !atlas.mesh().isBoundaryEdge(atlas.element(c))) {
      // The diamond's corners go to the square's corners: no cell of the grid is wasted.
      for (const Vec2& corner : {Vec2(1, 0), Vec2(0, 1), Vec2(-1, 0), Vec2(0, -1)}) {
        const Vec2 g = gridFromChart(atlas, c, corner);
        EXPECT_NEAR(std::min(g.x(), 1 - g.x()), 0.0, 1e-12);
        EXPECT_NEAR(std::min(g.y(), 1 - g.y()), 0.0, 1e-12);
      }
    }
  }
}

TEST(ImageRepresentation, OneFlatViewGivesItsColourEverywhereItSaw) {
  test::SurfaceScene s("cube.obj");
  samples::SampleStore store(*s.atlas);
  const Vec3 colour(0.2, 0.5, 0.7);
  const camera::Camera cam = orbitCamera(s, 30, 20, 120, 90);
  addView(store, s, cam, flatImage(120, 90, colour), 1);
  const reconstruct::Reconstructor lwr(store);
  BakeStats stats;
  const auto rep = ImageRepresentation::bake(lwr, {}, {}, &stats);
  ASSERT_TRUE(rep);
  EXPECT_GT(stats.projectedPixels, 0);
  EXPECT_GT(stats.reconstructedPixels, 0);
  EXPECT_EQ(stats.pixels, rep->pixelCount());
  render::ReconstructionRenderStats rs;
  const io::ImageRGBA out = renderImage(*rep, s, cam, &rs);
  EXPECT_EQ(rs.holes, 0);
  EXPECT_GT(rs.hits, 2000);
  for (int y = 0; y < out.height; ++y)
    for (int x = 0; x < out.width; ++x)
      if (out.at(x, y)[3] == 1.0f) {
        for (int ch = 0; ch < 3; ++ch) ASSERT_NEAR(out.at(x, y)[ch], colour[ch], 1e-5);
      }
}

// The fill's two sources of pixels: the mean of the samples that land in a pixel, and LWR at the
// cell's centre toward the pixel's direction for the rest; a lookup at a pixel's own cell centre
// and direction returns the pixel.
TEST(ImageRepresentation, PixelsAreTheSamplesMeanOrTheReconstructionAndLookupsHitThem) {
  test::SurfaceScene s("cube.obj");
  samples::SampleStore store(*s.atlas);
  for (int i = 0; i < 3; ++i)
    addView(store, s, orbitCamera(s, -50 + 50 * i, 25, 80, 60), patternImage(80, 60, i),
            samples::SourceId(i + 1));
  const reconstruct::Reconstructor lwr(store);
  BakeOptions options;
  options.layout.fixedCells = 6;
  options.layout.fixedDirections = 5;
  options.fitSamples = false;  // the fill as it is, before the least-squares refinement
  const auto rep = ImageRepresentation::bake(lwr, options);
  ASSERT_TRUE(rep);
  const manifold::Atlas& atlas = *s.atlas;
  int checkedLwr = 0, checkedSamples = 0;
  for (int c = 0; c < atlas.chartCount(); ++c) {
    const ChartLayout& L = rep->chart(c);
    if (L.cells == 0) continue;
    ASSERT_EQ(L.cells, 6);
    ASSERT_EQ(L.directions, 5);
    const int n = L.cells, m = L.directions;
    // Which pixels received samples, and their mean.
    std::vector<Vec3> sum(size_t(L.tileSize()) * L.tileSize(), Vec3::Zero());
    std::vector<int> count(sum.size(), 0);
    const samples::ChartBins& cb = store.chart(c);
    for (const samples::BinnedSample& bs : cb.samples) {
      const Vec2 g = gridFromChart(atlas, c, cb.st(bs));
      const int cx = std::clamp(int(g.x() * n), 0, n - 1),
                cy = std::clamp(int(g.y() * n), 0, n - 1);
      const Vec2 uv = manifold::stereographic(rep->cellFrame(c, cx, cy),
                                              directions::decodeOctahedral(bs.direction));
      const int i = int(std::floor((uv.x() + L.radius) / (2 * L.radius) * m));
      const int j = int(std::floor((uv.y() + L.radius) / (2 * L.radius) * m));
      if (i < 0 || j < 0 || i >= m || j >= m) continue;
      const size_t p = size_t(cy * m + j) * L.tileSize() + cx * m + i;
      sum[p] += Vec3(bs.rgb[0], bs.rgb[1], bs.rgb[2]);
      ++count[p];
    }
    for (int cy = 0; cy < n; ++cy)
      for (int cx = 0; cx < n; ++cx) {
        if (rep->cellEmpty(c, cx, cy)) continue;
        const Vec2 centreSt = chartFromGrid(atlas, c, Vec2((cx + 0.5) / n, (cy + 0.5) / n));
        if (!atlas.cornerFromChart(c, centreSt)) continue;  // outside a round domain
        for (int j = 0; j < m; ++j)
          for (int i = 0; i < m; ++i) {
            const Vec3 stored = rep->pixel(c, cx * m + i, cy * m + j).cast<double>();
            const Vec2 uv(-L.radius + (i + 0.5) * 2 * L.radius / m,
                          -L.radius + (j + 0.5) * 2 * L.radius / m);
            const Vec3 d = manifold::inverseStereographic(rep->cellFrame(c, cx, cy), uv);
            const size_t p = size_t(cy * m + j) * L.tileSize() + cx * m + i;
            if (count[p] > 0) {
              EXPECT_LT((stored - sum[p] / count[p]).norm(), 1e-5);
              ++checkedSamples;
            } else if (auto v = lwr.radianceInChart(c, centreSt, d)) {
              EXPECT_LT((stored - *v).norm(), 1e-5);
              ++checkedLwr;
            }
            const auto looked = rep->radianceInChart(c, centreSt, d);
            ASSERT_TRUE(looked);
            EXPECT_LT((*looked - stored).norm(), 1e-4) << "chart " << c;
          }
      }
  }
  EXPECT_GT(checkedSamples, 100);
  EXPECT_GT(checkedLwr, 1000);
}

TEST(ImageRepresentation, UnseenSurfaceStaysUnseen) {
  test::SurfaceScene s("cube.obj");
  samples::SampleStore store(*s.atlas);
  const camera::Camera front = orbitCamera(s, 0, 0, 100, 80);
  addView(store, s, front, flatImage(100, 80, Vec3(1, 1, 1)), 1);
  const reconstruct::Reconstructor lwr(store);
  BakeStats stats;
  const auto rep = ImageRepresentation::bake(lwr, {}, {}, &stats);
  ASSERT_TRUE(rep);
  // From behind, most of what LWR leaves as holes the image leaves as holes too.
  const camera::Camera back = orbitCamera(s, 180, 0, 100, 80);
  render::ReconstructionRenderStats lwrStats, imageStats;
  ASSERT_TRUE(render::renderReconstruction(lwr, *s.scene, back, {}, {}, &lwrStats));
  renderImage(*rep, s, back, &imageStats);
  EXPECT_GT(lwrStats.holes, 1000);
  EXPECT_GT(imageStats.holes, lwrStats.holes / 2);
}

TEST(ImageRepresentation, ABakeCanBeCancelled) {
  test::SurfaceScene s("cube.obj");
  samples::SampleStore store(*s.atlas);
  addView(store, s, orbitCamera(s, 0, 20, 80, 60), patternImage(80, 60, 0), 1);
  const reconstruct::Reconstructor lwr(store);
  double last = -1.0;
  int calls = 0;
  const auto rep = ImageRepresentation::bake(lwr, {}, [&](double f) {
    EXPECT_GE(f, last);
    last = f;
    return ++calls < 2;
  });
  EXPECT_FALSE(rep.has_value());
  EXPECT_GE(calls, 2);
}

// The same bake: layouts, pages, empty cells and chart keys, bit for bit.
void expectSameBake(const ImageRepresentation& a, const ImageRepresentation& b) {
  ASSERT_EQ(a.chartCount(), b.chartCount());
  for (int c = 0; c < a.chartCount(); ++c) {
    const ChartLayout &la = a.chart(c), &lb = b.chart(c);
    ASSERT_EQ(std::tie(la.cells, la.directions, la.radius, la.page, la.x, la.y),
              std::tie(lb.cells, lb.directions, lb.radius, lb.page, lb.x, lb.y))
        << "chart " << c;
    EXPECT_EQ(a.chartKey(c), b.chartKey(c)) << "chart " << c;
    EXPECT_EQ(a.emptyCells(c), b.emptyCells(c)) << "chart " << c;
  }
  ASSERT_EQ(a.pageCount(), b.pageCount());
  for (int p = 0; p < a.pageCount(); ++p) {
    ASSERT_EQ(a.pageWidth(p), b.pageWidth(p));
    ASSERT_EQ(a.pageHeight(p), b.pageHeight(p));
    EXPECT_TRUE(a.page(p) == b.page(p)) << "page " << p << " differs";
  }
}

// Adding, replacing, hiding and removing a view, and a brush dab, each updated from the bake
// before: the same as a bake from scratch of a store filled in another order, with only the
// charts whose samples changed baked again.
TEST(ImageRepresentation, AnUpdateBakesOnlyTheChangedChartsAndEqualsABakeFromScratch) {
  test::SurfaceScene s("fish.obj");
  std::vector<camera::Camera> cams;
  // The fourth beside the first, so that both put samples in the same direction bins.
  for (double azimuth : {0.0, 120.0, 240.0, 5.0})
    cams.push_back(orbitCamera(s, azimuth, 15, 96, 72));
  struct View {
    int camera, pattern;
    float weight = 1.0f;
  };
  std::map<samples::SourceId, View> views;  // what the store holds, by source
  samples::SampleStore store(*s.atlas);
  auto apply = [&](samples::SourceId source, std::optional<View> view) {
    if (view) {
      addView(store, s, cams[size_t(view->camera)], patternImage(96, 72, view->pattern), source);
      store.setSourceWeight(source, view->weight);
      views[source] = *view;
    } else {
      store.removeSource(source);
      views.erase(source);
    }
  };
  apply(1, View{0, 1});
  apply(2, View{1, 2});
  apply(4, View{3, 4});
  std::optional<ImageRepresentation> rep;
  {
    const reconstruct::Reconstructor lwr(store);
    rep = ImageRepresentation::bake(lwr);
    ASSERT_TRUE(rep);
  }
  int charts = 0;
  for (int c = 0; c < rep->chartCount(); ++c) charts += rep->chart(c).cells > 0;
  auto updateAndCompare = [&](const char* what) -> BakeStats {
    SCOPED_TRACE(what);
    const reconstruct::Reconstructor lwr(store);
    BakeStats stats;
    auto updated = ImageRepresentation::update(*rep, lwr, {}, {}, &stats);
    EXPECT_TRUE(updated);
    if (!updated) return stats;
    // From scratch, the views added in the opposite order.
    samples::SampleStore fresh(*s.atlas);
    for (auto it = views.rbegin(); it != views.rend(); ++it) {
      addView(fresh, s, cams[size_t(it->second.camera)], patternImage(96, 72, it->second.pattern),
              it->first);
      fresh.setSourceWeight(it->first, it->second.weight);
    }
    const reconstruct::Reconstructor freshLwr(fresh);
    const auto scratch = ImageRepresentation::bake(freshLwr);
    EXPECT_TRUE(scratch);
    if (scratch) expectSameBake(*updated, *scratch);
    EXPECT_EQ(stats.bakedCharts + stats.keptCharts, [&] {
      int n = 0;
      for (int c = 0; c < updated->chartCount(); ++c) n += updated->chart(c).cells > 0;
      return n;
    }());
    rep = std::move(updated);
    return stats;
  };

  apply(3, View{2, 3});
  const BakeStats added = updateAndCompare("a view added");
  EXPECT_GT(added.keptCharts, 0);
  EXPECT_GT(added.bakedCharts, 0);
  apply(1, View{0, 7});
  const BakeStats replaced = updateAndCompare("a view replaced");
  EXPECT_GT(replaced.keptCharts, 0);
  apply(2, View{1, 2, 0.0f});
  updateAndCompare("a view hidden");
  apply(3, std::nullopt);
  const BakeStats removed = updateAndCompare("a view removed");
  EXPECT_GT(removed.keptCharts, 0);
  // A dab: a disc 64 pixels across painted in a 640 x 480 view, as its own source.
  {
    io::ImageRGBA dab(640, 480);
    for (int y = 0; y < 480; ++y)
      for (int x = 0; x < 640; ++x) {
        float* p = dab.at(x, y);
        const bool inside = (x - 320) * (x - 320) + (y - 240) * (y - 240) <= 32 * 32;
        p[0] = 0.9f, p[1] = 0.2f, p[2] = 0.1f, p[3] = inside ? 1.0f : 0.0f;
      }
    addView(store, s, orbitCamera(s, 60, 15, 640, 480), dab, 9);
  }
  {
    SCOPED_TRACE("a dab");
    const reconstruct::Reconstructor lwr(store);
    BakeStats stats;
    const auto updated = ImageRepresentation::update(*rep, lwr, {}, {}, &stats);
    ASSERT_TRUE(updated);
    EXPECT_GT(stats.bakedCharts, 0);
    EXPECT_LT(stats.bakedCharts, charts / 20) << "of " << charts << " charts";
    std::printf("a dab: %d of %d charts baked again\n", stats.bakedCharts, charts);
    const auto scratch = ImageRepresentation::bake(lwr);
    ASSERT_TRUE(scratch);
    expectSameBake(*updated, *scratch);
  }
}

// Quality: one sample per direction at the imported views reproduces them (the least-squares fit
// is what makes it sharp: without it a lookup averages and interpolates twice), and with four
// samples per direction the views between them keep the look of LWR's blend.
TEST(ImageRepresentation, ReproducesImportedViewsAndFollowsLwrBetweenThem) {
  test::SurfaceScene s("fish.obj");
  samples::SampleStore store(*s.atlas);
  std::vector<camera::Camera> cams;
  std::vector<io::ImageRGBA> images;
  for (int i = 0; i < 5; ++i) {
    cams.push_back(i < 4 ? orbitCamera(s, -90 + 60 * i, 15, 160, 120)
                         : orbitCamera(s, 0, 80, 160, 120));
    images.push_back(patternImage(160, 120, i));
    addView(store, s, cams.back(), images.back(), samples::SourceId(i + 1));
  }
  const reconstruct::Reconstructor lwr(store);
  io::CompareOptions compare;
  compare.silhouetteMargin = 2;
  for (bool fit : {true, false}) {
    BakeOptions options;
    options.fitSamples = fit;
    BakeStats stats;
    const auto rep = ImageRepresentation::bake(lwr, options, {}, &stats);
    ASSERT_TRUE(rep);
    double worst = 1e9;
    for (size_t i = 0; i < cams.size(); ++i) {
      auto cmp = io::compareImages(renderImage(*rep, s, cams[i]), images[i], compare);
      ASSERT_TRUE(cmp.ok()) << cmp.error().message;
      worst = std::min(worst, cmp->psnr);
    }
    if (fit) {
      EXPECT_GE(worst, 35.0);
      // Measured: 0.0318 before the fit, 0.0221 after (with the per-chart pixel budget; 0.6 of
      // it under the global budget, which gave the well-sampled charts fewer cells).
      EXPECT_LT(stats.rmsAfterFit, 0.75 * stats.rmsBeforeFit);
    } else {
      EXPECT_LT(worst, 33.0) << "the fit is what reaches the threshold";
    }
  }
  BakeOptions blend;
  blend.reconstruct.samplesPerDirection = 4;
  const auto rep = ImageRepresentation::bake(lwr, blend);
  ASSERT_TRUE(rep);
  render::ReconstructionRenderOptions lwrOptions;
  lwrOptions.reconstruct.samplesPerDirection = 4;
  for (double azimuth : {-60.0, 0.0, 60.0}) {
    const camera::Camera between = orbitCamera(s, azimuth, 30, 160, 120);
    const auto reference = render::renderReconstruction(lwr, *s.scene, between, lwrOptions);
    auto cmp = io::compareImages(renderImage(*rep, s, between), *reference, compare);
    ASSERT_TRUE(cmp.ok());
    EXPECT_GE(cmp->psnr, 24.0) << "azimuth " << azimuth;
  }
}

}  // namespace
}  // namespace aspect::compress
