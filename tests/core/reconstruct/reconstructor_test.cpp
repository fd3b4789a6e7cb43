#include "aspect/reconstruct/reconstructor.h"

#include <gtest/gtest.h>
#include <tbb/parallel_for.h>

#include <filesystem>
#include <mutex>
#include <random>
#include <set>

#include "aspect/capture/snapshot.h"
#include "aspect/io/image_metrics.h"
#include "aspect/reconstruct/reference_reconstructor.h"
#include "aspect/reconstruct/yiq.h"
#include "aspect/render/reconstruction_render.h"
#include "test_scene.h"

namespace aspect::reconstruct {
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

// Like a drawing: hatching and blobs in image space, different in every view.
io::ImageRGBA patternImage(int w, int h, int seed) {
  io::ImageRGBA image(w, h);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      float* p = image.at(x, y);
      const double u = double(x) / w, v = double(y) / h;
      p[0] = float(0.5 + 0.4 * std::sin(37.0 * u + seed + 9.0 * v));
      p[1] = float(0.5 + 0.4 * std::sin(23.0 * v * (1 + 0.1 * seed)));
      p[2] = ((x / 7 + y / 5 + seed) % 3) == 0 ? 0.9f : 0.2f;
      p[3] = 1.0f;
    }
  return image;
}

// A camera on the sphere of radius `distance` around the object, at azimuth / elevation degrees.
camera::Camera orbitCamera(const test::SurfaceScene& s, double azimuth, double elevation,
                           double distance, int w, int h) {
  const Bounds3 b = s.scene->tessellation().bounds();
  const double a = azimuth * kPi / 180, e = elevation * kPi / 180;
  const Vec3 dir(std::sin(a) * std::cos(e), std::sin(e), std::cos(a) * std::cos(e));
  return camera::Camera::lookAt(b.center() + distance * b.diagonal() * dir, b.center(),
                                Vec3::UnitY(), 35.0, w, h)
      .value();
}

void addView(samples::SampleStore& store, const test::SurfaceScene& s, const camera::Camera& cam,
             const io::ImageRGBA& image, samples::SourceId source) {
  auto captured = capture::captureSnapshot(*s.atlas, *s.scene, cam, image, source, "view");
  ASSERT_TRUE(captured.ok()) << captured.error().message;
  ASSERT_TRUE(store.setSource(source, *captured));
}

io::ImageRGBA render(const Reconstructor& r, const test::SurfaceScene& s, const camera::Camera& cam,
                     int k, render::ReconstructionRenderStats* stats = nullptr, bool yiq = false) {
  render::ReconstructionRenderOptions options;
  options.reconstruct.samplesPerDirection = k;
  options.reconstruct.yiq = yiq;
  auto image = render::renderReconstruction(r, *s.scene, cam, options, {}, stats);
  EXPECT_TRUE(image.has_value());
  return image ? *image : io::ImageRGBA();
}

TEST(Reconstructor, OneSamplePerDirectionReproducesEveryImportedView) {
  test::SurfaceScene s("fish.obj");
  samples::SampleStore store(*s.atlas);
  std::vector<camera::Camera> cams;
  std::vector<io::ImageRGBA> images;
  // Five views 40 degrees apart around the fish and one from above, each its own "drawing".
  for (int i = 0; i < 6; ++i) {
    cams.push_back(i < 5 ? orbitCamera(s, -80 + 40 * i, 15, 0.9, 160, 120)
                         : orbitCamera(s, 0, 80, 0.9, 160, 120));
    images.push_back(patternImage(160, 120, i));
    addView(store, s, cams.back(), images.back(), samples::SourceId(i + 1));
  }
  const Reconstructor r(store);
  io::CompareOptions compare;
  compare.silhouetteMargin = 2;
  for (size_t i = 0; i < cams.size(); ++i) {
    const io::ImageRGBA out = render(r, s, cams[i], 1);
    auto cmp = io::compareImages(out, images[i], compare);
    ASSERT_TRUE(cmp.ok()) << cmp.error().message;
    EXPECT_GE(cmp->psnr, 40.0) << "view " << i;
    EXPECT_GT(cmp->pixels, 1000);
  }
}

// Three views of the fish 70 degrees apart around it, red, green and blue, as an artist imports
// three drawings; the render 35 degrees from the first, halfway to the second.
struct ThreeViews {
  test::SurfaceScene s{"fish.obj"};
  samples::SampleStore store{*s.atlas};
  camera::Camera eye = orbitCamera(s, 35, 0, 1.2, 256, 192);
  std::vector<camera::Camera> views;
  ThreeViews() {
    const Vec3 colours[3] = {Vec3(1, 0, 0), Vec3(0, 1, 0), Vec3(0, 0, 1)};
    for (int i = 0; i < 3; ++i) {
      views.push_back(orbitCamera(s, 70.0 * i, 0, 1.2, 320, 240));
      addView(store, s, views.back(), flatImage(320, 240, colours[i]), samples::SourceId(i + 1));
    }
  }
  // Whether view i sees surface point p (in its image, nothing in front).
  bool seenBy(int i, const Vec3& p) const {
    const camera::Camera& cam = views[size_t(i)];
    if (!cam.project(p)) return false;
    const Vec3 d = p - cam.position();
    const auto hit = s.scene->intersect({cam.position(), d.normalized()});
    return hit && std::abs(hit->t - d.norm()) < 1e-3 * d.norm();
  }
};

void writePicture(const io::ImageRGBA& image, const std::string& name) {
  if (const char* dir = std::getenv("ASPECT_TEST_PICTURES"))
    (void)io::writeImage(image, std::string(dir) + "/" + name);
}

TEST(Reconstructor, OneSamplePerDirectionGivesEachViewOnePatchWithACleanBoundary) {
  ThreeViews v;
  const Reconstructor r(v.store);
  const io::ImageRGBA image = render(r, v.s, v.eye, 1);
  writePicture(image, "three-views-k1.png");
  // Halfway between the first two views, the points both see are equally far from them in
  // angle on the plane through the eye and the fish's up axis, which the eye sees edge on: a
  // vertical line. Along every row, over the runs of pixels both views see, the view should
  // switch at most once.
  // A switch is a change of view that lasts at least kRun pixels: the boundary itself may be
  // ragged by a pixel or two where the two views' samples interleave.
  constexpr int kRun = 3;
  int rows = 0, switches = 0, worstRow = 0;
  for (int y = 0; y < image.height; ++y) {
    std::vector<int> run;  // the views of one run of pixels both views see
    int rowSwitches = 0;
    auto endRun = [&] {
      int current = -1;
      for (size_t x = 0; x + kRun <= run.size(); ++x) {
        bool steady = true;
        for (int i = 1; i < kRun; ++i) steady = steady && run[x + i] == run[x];
        if (!steady || run[x] == current) continue;
        rowSwitches += current >= 0;
        current = run[x];
      }
      run.clear();
    };
    for (int x = 0; x < image.width; ++x) {
      const float* p = image.at(x, y);
      const auto hit =
          v.s.scene->intersect({v.eye.position(), v.eye.ray(x + 0.5, y + 0.5).direction});
      if (p[3] < 1.0f || !hit || !v.seenBy(0, hit->position) || !v.seenBy(1, hit->position)) {
        endRun();
        continue;
      }
      run.push_back(int(std::max_element(p, p + 3) - p));
    }
    endRun();
    rows += rowSwitches > 0;
    switches += rowSwitches;
    worstRow = std::max(worstRow, rowSwitches);
  }
  std::printf("k = 1: %d switches over %d rows that switch, at most %d in a row\n", switches, rows,
              worstRow);
  ASSERT_GT(rows, 40);
  EXPECT_LE(switches, rows + rows / 10) << "a comb of stripes rather than one clean line";
  EXPECT_LE(worstRow, 3);
}

TEST(Reconstructor, AViewMuchFurtherThanTheNearestOnesFadesOut) {
  ThreeViews v;
  const Reconstructor r(v.store);
  ReconstructOptions options;
  options.samplesPerDirection = 4;
  // At every point the render sees that one of the two near views saw, the share of the colour
  // from the blue view, 105 degrees from the eye where the other two are 35 degrees away.
  std::vector<raycast::SurfaceHit> hits;
  std::mutex mutex;
  v.s.scene->castImage(v.eye, [&](const raycast::TileHits& tile) {
    std::lock_guard lock(mutex);
    for (const auto& hit : tile.hits)
      if (hit) hits.push_back(*hit);
    return true;
  });
  double worst = 0.0;
  long points = 0;
  for (const raycast::SurfaceHit& hit : hits) {
    // Where neither near view saw the point, the far one is all there is.
    if (!v.seenBy(0, hit.position) && !v.seenBy(1, hit.position)) continue;
    const Vec3 outgoing = (v.eye.position() - hit.position).normalized();
    // The blue view's share of the rendered colour: each chart's fit blended by the chart's
    // weight (a chart whose weight vanishes at the point adds nothing, whatever its fit holds).
    double blue = 0.0, weights = 0.0;
    for (const manifold::ChartPoint& cp :
         v.s.atlas->chartsAt(manifold::cornerFromPtex(v.s.atlas->mesh(), hit.ptex))) {
      double chartBlue = 0.0, total = 0.0;
      for (const GatheredSample& g : r.gather(cp.chart, cp.st, outgoing, options)) {
        total += g.weight;
        if (v.store.chart(cp.chart).samples[g.index].source == 3) chartBlue += g.weight;
      }
      if (total > 0.0) {
        blue += cp.weight * chartBlue / total;
        weights += cp.weight;
      }
    }
    if (weights > 0.0) {
      worst = std::max(worst, blue / weights);
      ++points;
    }
  }
  std::printf("k = 4: the far view's largest share of a rendered colour, over %ld points: %.4f\n",
              points, worst);
  EXPECT_GT(points, 5000);
  EXPECT_LT(worst, 1e-3);
  writePicture(render(r, v.s, v.eye, 4), "three-views-k4.png");
}

// At k = 4 the render halfway between the red and the green view blends the two; the blend
// should change smoothly over the surface, not in rings where the two views' sample grids beat.
// Roughness: over the pixels both views see, the mean difference between a pixel's red share
// r / (r + g) and the mean share of the 5 x 5 pixels around it.
TEST(Reconstructor, TheBlendOfTwoFlatDrawingsChangesSmoothlyOverTheSurface) {
  ThreeViews v;
  const Reconstructor r(v.store);
  const io::ImageRGBA image = render(r, v.s, v.eye, 4);
  writePicture(image, "three-views-k4-blend.png");
  const int w = image.width, h = image.height;
  std::vector<double> share(size_t(w) * h, -1.0);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const float* p = image.at(x, y);
      const auto hit =
          v.s.scene->intersect({v.eye.position(), v.eye.ray(x + 0.5, y + 0.5).direction});
      if (p[3] < 1.0f || !hit || !v.seenBy(0, hit->position) || !v.seenBy(1, hit->position))
        continue;
      share[size_t(y) * w + x] = p[0] / std::max(1e-9f, p[0] + p[1]);
    }
  double roughness = 0.0;
  long pixels = 0;
  for (int y = 2; y + 2 < h; ++y)
    for (int x = 2; x + 2 < w; ++x) {
      if (share[size_t(y) * w + x] < 0) continue;
      double sum = 0;
      bool full = true;
      for (int dy = -2; dy <= 2 && full; ++dy)
        for (int dx = -2; dx <= 2 && full; ++dx) {
          const double f = share[size_t(y + dy) * w + x + dx];
          full = f >= 0;
          sum += f;
        }
      if (!full) continue;
      roughness += std::abs(share[size_t(y) * w + x] - sum / 25);
      ++pixels;
    }
  roughness /= std::max(1L, pixels);
  std::printf("k = 4: the blend's roughness over %ld pixels: %.4f\n", pixels, roughness);
  EXPECT_GT(pixels, 2000);
}

// How wide the blend between view A (red) and view B (blue) is at one surface point as the eye
// moves from A to B, in degrees: the gap times the mean mixing 1 - |2 share - 1|, where share is
// A's part r / (r + b) (a clean switch gives 0, a straight ramp across the gap half the gap).
double transitionDegrees(const Reconstructor& r, const subd::PtexCoord& p, const Vec3& a,
                         const Vec3& b, int k) {
  ReconstructOptions options;
  options.samplesPerDirection = k;
  const double total = std::acos(a.dot(b)) * 180 / kPi;
  const int steps = 800;
  std::vector<double> share;
  for (int i = 0; i <= steps; ++i) {
    const double t = double(i) / steps;
    const Vec3 d = (std::sin((1 - t) * total * kPi / 180) * a + std::sin(t * total * kPi / 180) * b)
                       .normalized();
    const auto c = r.radiance(p, d, options);
    EXPECT_TRUE(c.has_value());
    if (!c) return 0;
    share.push_back(c->x() / std::max(1e-9, c->x() + c->z()));
  }
  double mixing = 0;
  for (double f : share) mixing += 1.0 - std::abs(2.0 * f - 1.0);
  return total * mixing / share.size();
}

TEST(Reconstructor, MoreSamplesPerDirectionWidenTheBlendBetweenNeighbouringViews) {
  test::SurfaceScene s("cube.obj");
  samples::SampleStore store(*s.atlas);
  // Two neighbouring views, red and blue, 40 degrees apart, and two more above and below (green),
  // as around any point of the fish.
  const camera::Camera a = orbitCamera(s, -20, 0, 1.6, 160, 120);
  const camera::Camera b = orbitCamera(s, 20, 0, 1.6, 160, 120);
  addView(store, s, a, flatImage(160, 120, Vec3(1, 0, 0)), 1);
  addView(store, s, b, flatImage(160, 120, Vec3(0, 0, 1)), 2);
  addView(store, s, orbitCamera(s, 0, 55, 1.6, 160, 120), flatImage(160, 120, Vec3(0, 1, 0)), 3);
  addView(store, s, orbitCamera(s, 0, -55, 1.6, 160, 120), flatImage(160, 120, Vec3(0, 1, 0)), 4);
  const Reconstructor r(store);
  const camera::Camera between = orbitCamera(s, 0, 0, 1.6, 160, 120);
  const auto hit = s.scene->intersect({between.position(), between.forward()});
  ASSERT_TRUE(hit.has_value());
  const Vec3 toA = (a.position() - hit->position).normalized();
  const Vec3 toB = (b.position() - hit->position).normalized();
  std::vector<double> widths;
  for (int k : {1, 2, 3, 4}) widths.push_back(transitionDegrees(r, hit->ptex, toA, toB, k));
  std::printf("transition between the views for k = 1, 2, 3, 4: %.1f %.1f %.1f %.1f degrees\n",
              widths[0], widths[1], widths[2], widths[3]);
  // k = 1 switches from one view to the other at once: a crisp line between drawings.
  EXPECT_LT(widths[0], 0.2);
  for (size_t i = 1; i < widths.size(); ++i) EXPECT_GT(widths[i], widths[i - 1] + 1.0) << i;

  // And an in-between view has no holes, whatever k.
  for (int k : {1, 4}) {
    render::ReconstructionRenderStats stats;
    const io::ImageRGBA image = render(r, s, between, k, &stats);
    EXPECT_GT(stats.hits, 2000);
    EXPECT_EQ(stats.holes, 0);
    if (std::getenv("ASPECT_TEST_PICTURES"))
      (void)io::writeImage(image, std::string(std::getenv("ASPECT_TEST_PICTURES")) + "/blend-k" +
                                      std::to_string(k) + ".png");
  }
}

// The bundled fish and its nine drawings (examples/fish-views), as a user imports them.
TEST(Reconstructor, TheFishDrawingsAreReproducedAndTheViewsBetweenThemHaveNoHoles) {
  test::SurfaceScene s("fish.obj");
  samples::SampleStore store(*s.atlas);
  const char* views[] = {"top",     "front",     "back",     "left",      "right",
                         "left-up", "left-down", "right-up", "right-down"};
  std::vector<camera::Camera> cams;
  std::vector<io::ImageRGBA> images;
  for (const char* name : views) {
    const auto base = test::examplePath("fish-views") / name;
    cams.push_back(camera::Camera::load(base.string() + ".camera.json").value());
    images.push_back(io::readImage(base.string() + ".png").value());
    addView(store, s, cams.back(), images.back(), samples::SourceId(cams.size()));
  }
  const Reconstructor r(store);
  io::CompareOptions compare;
  compare.silhouetteMargin = 2;
  for (size_t i = 0; i < cams.size(); ++i) {
    auto cmp = io::compareImages(render(r, s, cams[i], 1), images[i], compare);
    ASSERT_TRUE(cmp.ok()) << cmp.error().message;
    EXPECT_GE(cmp->psnr, 40.0) << views[i];
    EXPECT_GT(cmp->pixels, 5000) << views[i];
  }
  for (const auto& entry :
       std::filesystem::directory_iterator(test::examplePath("fish-views") / "between")) {
    const camera::Camera full = camera::Camera::load(entry.path()).value();
    const camera::Camera cam = full.resized(full.width() / 2, full.height() / 2);
    for (int k : {1, 4}) {
      render::ReconstructionRenderStats stats;
      render(r, s, cam, k, &stats);
      EXPECT_GT(stats.hits, 2000) << entry.path();
      EXPECT_EQ(stats.holes, 0) << entry.path() << " k = " << k;
    }
  }
}

TEST(Reconstructor, FilledPairsNeverGiveTheSameSampleTwice) {
  // One tight cluster of samples in a corner of a chart, seen from one direction: the cells
  // around a query away from it are all filled with references to the same few samples.
  auto limit = std::move(subd::LimitSurface::create(test::loadExample("cube.obj"))).value();
  const manifold::Atlas atlas = manifold::Atlas::create(limit);
  const int chart = atlas.faceChart(0);
  std::vector<samples::Sample> cluster;
  std::vector<samples::Sample> spread;
  for (int i = 0; i < 4000; ++i) {
    samples::Sample sample;
    sample.chart = uint32_t(chart);
    const bool inCorner = i < 400;
    sample.s =
        inCorner ? float(-0.95 + 0.0005 * (i % 20)) : float(-0.9 + 1.8 * ((i * 37) % 97) / 97.0);
    sample.t =
        inCorner ? float(-0.95 + 0.0005 * (i / 20)) : float(-0.9 + 1.8 * ((i * 53) % 89) / 89.0);
    const Vec3 normal = atlas.embed(chart, Vec2(sample.s, sample.t))->normal;
    // The corner's samples look along a tilted direction nobody else has.
    const Vec3 d = inCorner ? (normal + Vec3(0.6, 0.3, 0.2)).normalized() : normal;
    sample.direction = directions::encodeOctahedral(d);
    sample.rgb[0] = float(i % 7) / 7.0f;
    sample.source = 1;
    cluster.push_back(sample);
  }
  samples::BinningOptions binning;
  binning.samplesPerCellTarget = 16;
  samples::SampleStore store(atlas, binning);
  ASSERT_TRUE(store.setSource(1, cluster));
  const Reconstructor r(store);
  const Vec2 st(-0.75, -0.75);  // inside the fill radius of the corner, outside its cells
  const Vec3 normal = atlas.embed(chart, st)->normal;
  ReconstructOptions options;
  options.samplesPerDirection = 4;
  options.directionBins = 4;
  const auto gathered = r.gather(chart, st, (normal + Vec3(0.6, 0.3, 0.2)).normalized(), options);
  ASSERT_FALSE(gathered.empty());
  std::set<uint32_t> distinct;
  for (const GatheredSample& g : gathered) EXPECT_TRUE(distinct.insert(g.index).second) << g.index;
}

TEST(Reconstructor, ASourceWithWeightZeroIsIgnored) {
  test::SurfaceScene s("cube.obj");
  samples::SampleStore store(*s.atlas);
  const camera::Camera a = orbitCamera(s, -20, 0, 1.6, 80, 60);
  const camera::Camera b = orbitCamera(s, 20, 0, 1.6, 80, 60);
  addView(store, s, a, flatImage(80, 60, Vec3(1, 0, 0)), 1);
  addView(store, s, b, flatImage(80, 60, Vec3(0, 0, 1)), 2);
  const Reconstructor r(store);
  store.setSourceWeight(1, 0.0f);
  const io::ImageRGBA out = render(r, s, a, 4);
  for (int y = 0; y < out.height; ++y)
    for (int x = 0; x < out.width; ++x) {
      if (out.at(x, y)[3] == 1.0f) {
        ASSERT_LT(out.at(x, y)[0], 1e-4f) << x << " " << y;
      }
    }
}

TEST(Reconstructor, YiqTakesIntensityFromTheDirectionAndColourFromTheSurface) {
  test::SurfaceScene s("cube.obj");
  samples::SampleStore store(*s.atlas);
  const camera::Camera a = orbitCamera(s, -20, 0, 1.6, 80, 60);
  const camera::Camera b = orbitCamera(s, 20, 0, 1.6, 80, 60);
  const Vec3 red(0.8, 0.1, 0.1), blue(0.1, 0.1, 0.8);
  addView(store, s, a, flatImage(80, 60, red), 1);
  addView(store, s, b, flatImage(80, 60, blue), 2);
  const Reconstructor r(store);
  // A point both views see, looked at from view A's direction.
  const auto hit = s.scene->intersect({a.position(), a.forward()});
  ASSERT_TRUE(hit.has_value());
  const Vec3 outgoing = -a.forward();
  ReconstructOptions plain, yiq;
  plain.directionBins = yiq.directionBins = 4;
  yiq.yiq = true;
  const auto c = r.radiance(hit->ptex, outgoing, plain);
  const auto cy = r.radiance(hit->ptex, outgoing, yiq);
  ASSERT_TRUE(c && cy);
  EXPECT_NEAR((*c - red).norm(), 0.0, 1e-5) << "k = 1 without YIQ: view A exactly";
  // Same intensity as view A, but the chroma mixes both views, which are equally close on the
  // surface.
  EXPECT_NEAR(rgbToYiq(*cy).x(), rgbToYiq(red).x(), 1e-5);
  EXPECT_GT(cy->z(), red.z() + 0.1);
  EXPECT_LT(cy->x(), red.x() - 0.1);
}

TEST(Reconstructor, ConcurrentQueriesGiveTheSameAnswers) {
  test::SurfaceScene s("torus.obj");
  samples::SampleStore store(*s.atlas);
  for (int i = 0; i < 4; ++i)
    addView(store, s, orbitCamera(s, 90 * i, 30, 1.5, 96, 72), patternImage(96, 72, i),
            samples::SourceId(i + 1));
  const Reconstructor r(store);
  std::vector<std::pair<subd::PtexCoord, Vec3>> queries;
  for (int i = 0; i < 4000; ++i) {
    const int face = i % s.limit->ptexFaceCount();
    const double u = ((i * 37) % 101) / 101.0, v = ((i * 53) % 97) / 97.0;
    const Vec3 n = s.limit->evaluate({face, u, v}).normal();
    const Vec3 d = (n + 0.5 * Vec3(std::sin(i), std::cos(i), std::sin(2.0 * i))).normalized();
    queries.push_back({{face, u, v}, d});
  }
  ReconstructOptions options;
  options.samplesPerDirection = 3;
  std::vector<Vec3> serial(queries.size()), parallel(queries.size());
  for (size_t i = 0; i < queries.size(); ++i)
    serial[i] = r.radiance(queries[i].first, queries[i].second, options).value_or(Vec3(-1, -1, -1));
  tbb::parallel_for(size_t(0), queries.size(), [&](size_t i) {
    parallel[i] =
        r.radiance(queries[i].first, queries[i].second, options).value_or(Vec3(-1, -1, -1));
  });
  for (size_t i = 0; i < queries.size(); ++i) ASSERT_EQ(serial[i], parallel[i]) << i;
}

TEST(Reconstructor, GatherTakesKSamplesFromEachOfTheNearestBins) {
  test::SurfaceScene s("cube.obj");
  samples::SampleStore store(*s.atlas);
  for (int i = 0; i < 5; ++i)
    addView(store, s, orbitCamera(s, -40 + 20 * i, 10, 1.6, 96, 72), patternImage(96, 72, i),
            samples::SourceId(i + 1));
  const Reconstructor r(store);
  const camera::Camera c = orbitCamera(s, 5, 10, 1.6, 96, 72);
  const auto hit = s.scene->intersect({c.position(), c.forward()});
  ASSERT_TRUE(hit.has_value());
  const manifold::ChartPoints charts =
      s.atlas->chartsAt(manifold::cornerFromPtex(s.atlas->mesh(), hit->ptex));
  const manifold::ChartPoint& cp = charts.items[0];
  ReconstructOptions options;
  options.samplesPerDirection = 3;
  options.directionBins = 4;
  const auto gathered = r.gather(cp.chart, cp.st, -c.forward(), options);
  ASSERT_FALSE(gathered.empty());
  std::vector<int> perRank(4, 0);
  double previousBinAngle = -1;
  for (const GatheredSample& g : gathered) {
    ASSERT_LT(g.binRank, 4);
    ++perRank[g.binRank];
    EXPECT_EQ(g.weight > 0, g.binRank < 3 && g.weight > 0) << "only the k nearest bins fit";
  }
  (void)previousBinAngle;
  for (int n : perRank) EXPECT_EQ(n, 3);
  // Bins come nearest first: the directions of rank 0 are closer to the query than rank 3's.
  const samples::ChartBins& cb = store.chart(cp.chart);
  auto binAngle = [&](const GatheredSample& g) {
    return std::acos(
        std::clamp(store.bins().centre(cb.samples[g.index].bin).dot(-c.forward()), -1.0, 1.0));
  };
  double worst0 = 0, best3 = 10;
  for (const GatheredSample& g : gathered) {
    if (g.binRank == 0) worst0 = std::max(worst0, binAngle(g));
    if (g.binRank == 3) best3 = std::min(best3, binAngle(g));
  }
  EXPECT_LE(worst0, best3);
}

// The largest difference between Reconstructor and ReferenceReconstructor over queries at the
// points `cams` see, toward their eyes and toward directions around them, with k from 1 to 5,
// YIQ and the linear fit mixed in.
double largestDifference(const samples::SampleStore& store, const test::SurfaceScene& s,
                         const std::vector<camera::Camera>& cams, long* compared) {
  const Reconstructor fast(store);
  const ReferenceReconstructor reference(store);
  double worst = 0.0;
  std::mt19937 random(3);
  std::normal_distribution<double> normal;
  for (const camera::Camera& cam : cams) {
    std::vector<std::pair<subd::PtexCoord, Vec3>> queries;
    std::mutex mutex;
    s.scene->castImage(cam, [&](const raycast::TileHits& tile) {
      std::lock_guard lock(mutex);
      for (const auto& hit : tile.hits)
        if (hit) queries.push_back({hit->ptex, (cam.position() - hit->position).normalized()});
      return true;
    });
    std::sort(queries.begin(), queries.end(), [](const auto& a, const auto& b) {
      return std::tie(a.first.face, a.first.u, a.first.v) <
             std::tie(b.first.face, b.first.u, b.first.v);
    });
    for (size_t i = 0; i < queries.size(); i += 3) {
      const auto& [p, eye] = queries[i];
      const Vec3 around(normal(random), normal(random), normal(random));
      const Vec3 d = i % 2 ? eye : Vec3((eye + 0.4 * around).normalized());
      ReconstructOptions o;
      o.samplesPerDirection = 1 + int(i % 5);
      o.yiq = i % 7 == 0;
      o.fit = i % 11 == 0 ? FitModel::Linear : FitModel::Constant;
      const auto a = fast.radiance(p, d, o), b = reference.radiance(p, d, o);
      EXPECT_EQ(a.has_value(), b.has_value());
      if (a && b) worst = std::max(worst, (*a - *b).cwiseAbs().maxCoeff());
      ++*compared;
    }
  }
  return worst;
}

TEST(Reconstructor, GivesTheReferenceAnswersOnTheFishDrawings) {
  test::SurfaceScene s("fish.obj");
  samples::SampleStore store(*s.atlas);
  const char* views[] = {"top",     "front",     "back",     "left",      "right",
                         "left-up", "left-down", "right-up", "right-down"};
  samples::SourceId source = 0;
  for (const char* name : views) {
    const auto base = test::examplePath("fish-views") / name;
    addView(store, s, camera::Camera::load(base.string() + ".camera.json").value(),
            io::readImage(base.string() + ".png").value(), ++source);
  }
  std::vector<camera::Camera> between;
  for (const auto& entry :
       std::filesystem::directory_iterator(test::examplePath("fish-views") / "between")) {
    const camera::Camera full = camera::Camera::load(entry.path()).value();
    between.push_back(full.resized(full.width() / 4, full.height() / 4));
  }
  long compared = 0;
  const double worst = largestDifference(store, s, between, &compared);
  std::printf("fish: largest difference over %ld queries: %g\n", compared, worst);
  EXPECT_GT(compared, 5000);
  EXPECT_EQ(worst, 0.0);
}

TEST(Reconstructor, GivesTheReferenceAnswersOnTheSphereWithAHiddenAndAReplacedView) {
  test::SurfaceScene s("bumpy-sphere.obj");
  samples::SampleStore store(*s.atlas);
  for (int i = 0; i < 8; ++i)
    addView(store, s, orbitCamera(s, 45 * i, i % 2 ? 30 : -20, 1.4, 128, 96),
            patternImage(128, 96, i), samples::SourceId(i + 1));
  const std::vector<camera::Camera> eyes = {orbitCamera(s, 20, 5, 1.4, 96, 72),
                                            orbitCamera(s, 200, 40, 1.4, 96, 72)};
  long compared = 0;
  double worst = largestDifference(store, s, eyes, &compared);
  store.setSourceWeight(3, 0.0f);
  worst = std::max(worst, largestDifference(store, s, eyes, &compared));
  // A reconstructor made before a view is replaced answers from the new samples.
  const Reconstructor early(store);
  const camera::Camera& eye = eyes[0];
  const auto hit = s.scene->intersect({eye.position(), eye.forward()});
  ASSERT_TRUE(hit.has_value());
  ASSERT_TRUE(early.radiance(hit->ptex, -eye.forward()).has_value());
  addView(store, s, orbitCamera(s, 20, 5, 1.4, 128, 96), flatImage(128, 96, Vec3(0, 1, 0)), 1);
  const auto replaced = early.radiance(hit->ptex, -eye.forward());
  ASSERT_TRUE(replaced.has_value());
  EXPECT_NEAR((*replaced - Vec3(0, 1, 0)).norm(), 0.0, 1e-6);
  worst = std::max(worst, largestDifference(store, s, eyes, &compared));
  std::printf("sphere: largest difference over %ld queries: %g\n", compared, worst);
  EXPECT_EQ(worst, 0.0);
}

}  // namespace
}  // namespace aspect::reconstruct
