#include "aspect/render/unstructured_lumigraph.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "test_scene.h"

namespace aspect::render {
namespace {

constexpr int kW = 64, kH = 48;

double degrees(double d) {
  return d * kPi / 180.0;
}

camera::Camera lookFrom(const Vec3& eye, const Vec3& target) {
  return camera::Camera::lookAt(eye, target, Vec3::UnitY(), 30.0, kW, kH).value();
}

// `direction` turned by `deg` degrees about the y axis (toward +x for positive angles from +z).
Vec3 turned(const Vec3& direction, double deg) {
  return Eigen::AngleAxisd(degrees(deg), Vec3::UnitY()) * direction;
}

// A camera around the surface's centre, `deg` degrees about y from +z, 1.5 diagonals away.
camera::Camera around(const test::SurfaceScene& s, double deg) {
  const Bounds3 b = s.scene->tessellation().bounds();
  return lookFrom(b.center() + 1.5 * b.diagonal() * turned(Vec3::UnitZ(), deg), b.center());
}

io::ImageRGBA flat(const Vec3& colour) {
  io::ImageRGBA image(kW, kH);
  for (int i = 0; i < kW * kH; ++i) {
    for (int c = 0; c < 3; ++c) image.pixels[4 * i + c] = float(colour[c]);
    image.pixels[4 * i + 3] = 1.0f;
  }
  return image;
}

Vec3 pattern(const Vec3& p) {
  return Vec3(0.5 + 0.5 * std::sin(4 * p.x() + 1), 0.5 + 0.5 * std::sin(4 * p.y() + 2),
              0.5 + 0.5 * std::sin(4 * p.z() + 3));
}

// What `camera` sees of the surface painted with pattern(); alpha is coverage (0 or 1, from the
// pixel centre's ray) and the background is yellow, so any of it bleeding in shows.
io::ImageRGBA patterned(const raycast::RayScene& scene, const camera::Camera& camera) {
  io::ImageRGBA image(camera.width(), camera.height());
  for (size_t i = 0; i < image.pixels.size(); i += 4) {
    image.pixels[i + 0] = image.pixels[i + 1] = 1.0f;
    image.pixels[i + 2] = image.pixels[i + 3] = 0.0f;
  }
  scene.castImage(camera, [&](const raycast::TileHits& tile) {
    for (int y = tile.rect.y0; y < tile.rect.y1; ++y)
      for (int x = tile.rect.x0; x < tile.rect.x1; ++x) {
        const auto& hit =
            tile.hits[size_t(y - tile.rect.y0) * tile.rect.width() + (x - tile.rect.x0)];
        if (!hit) continue;
        const Vec3 c = pattern(hit->position);
        float* p = image.at(x, y);
        for (int i = 0; i < 3; ++i) p[i] = float(c[i]);
        p[3] = 1.0f;
      }
    return true;
  });
  return image;
}

Vec3 rgb(const io::ImageRGBA& image, int x, int y) {
  const float* p = image.at(x, y);
  return Vec3(p[0], p[1], p[2]);
}

io::ImageRGBA render(const test::SurfaceScene& s, const std::vector<LumigraphView>& views,
                     const camera::Camera& camera, const LumigraphOptions& options = {},
                     LumigraphStats* stats = nullptr) {
  auto image = renderUnstructuredLumigraph(*s.scene, views, camera, options, {}, stats);
  EXPECT_TRUE(image.has_value());
  return image ? std::move(*image) : io::ImageRGBA(camera.width(), camera.height());
}

// The surface point the centre ray of pixel (x, y) hits first.
Vec3 hitAt(const test::SurfaceScene& s, const camera::Camera& camera, int x, int y) {
  const camera::CameraRay r = camera.ray(x + 0.5, y + 0.5);
  raycast::Ray ray;
  ray.origin = r.origin;
  ray.direction = r.direction;
  const auto hit = s.scene->intersect(ray);
  EXPECT_TRUE(hit.has_value());
  return hit ? hit->position : Vec3::Zero();
}

// Buehler's penalty of an input camera centre `c` for the novel centre `d` at `p`, written out
// from the paper (radians + weight x world units).
double penalty(const Vec3& p, const Vec3& c, const Vec3& d, double resolutionWeight) {
  const double angle =
      std::acos(std::clamp((c - p).normalized().dot((d - p).normalized()), -1.0, 1.0));
  return angle + resolutionWeight * std::max(0.0, (p - c).norm() - (p - d).norm());
}

// Buehler's blend of `colours` by `penalties`, written out independently of the renderer.
Vec3 expectedBlend(const std::vector<double>& penalties, const std::vector<Vec3>& colours, int k) {
  std::vector<double> sorted = penalties;
  std::sort(sorted.begin(), sorted.end());
  const double threshold = sorted[std::min<size_t>(size_t(k), sorted.size()) - 1];
  Vec3 sum = Vec3::Zero();
  double total = 0.0;
  for (size_t i = 0; i < penalties.size(); ++i) {
    const double w = penalties[i] < threshold ? 1.0 - penalties[i] / threshold : 0.0;
    sum += w * colours[i];
    total += w;
  }
  if (total == 0.0)  // one camera, or all tied: the best alone
    return colours[size_t(std::min_element(penalties.begin(), penalties.end()) -
                          penalties.begin())];
  return sum / total;
}

void expectWeights(const std::vector<double>& penalties, int k, LumigraphBlend blend,
                   const std::vector<double>& expected) {
  const std::vector<double> w = lumigraphWeights(penalties, k, blend);
  ASSERT_EQ(w.size(), expected.size());
  for (size_t i = 0; i < w.size(); ++i)
    EXPECT_NEAR(w[i], expected[i], 1e-12) << "weight " << i << ", k " << k;
}

TEST(UnstructuredLumigraph, WeightsAreBuehlersRampBelowTheKthPenalty) {
  const auto buehler = LumigraphBlend::Buehler;
  // k = 4: threshold 0.4 (the 4th best), which gets 0 like everything after it; 1 - p / 0.4.
  expectWeights({0.1, 0.2, 0.3, 0.4, 0.5}, 4, buehler,
                {0.75 / 1.5, 0.5 / 1.5, 0.25 / 1.5, 0.0, 0.0});
  // Order does not matter.
  expectWeights({0.5, 0.3, 0.1, 0.4, 0.2}, 4, buehler,
                {0.0, 0.25 / 1.5, 0.75 / 1.5, 0.0, 0.5 / 1.5});
  // Fewer candidates than k: the worst one sets the threshold.
  expectWeights({0.3, 0.1, 0.2}, 4, buehler, {0.0, (2.0 / 3) / 1.0, (1.0 / 3) / 1.0});
  // k = 2 and k = 1: the best alone.
  expectWeights({0.3, 0.1, 0.2}, 2, buehler, {0.0, 1.0, 0.0});
  expectWeights({0.3, 0.1, 0.2}, 1, buehler, {0.0, 1.0, 0.0});
  // One candidate; two, one better; ties at the threshold share.
  expectWeights({0.7}, 4, buehler, {1.0});
  expectWeights({0.2, 0.6}, 4, buehler, {1.0, 0.0});
  expectWeights({0.2, 0.2}, 4, buehler, {0.5, 0.5});
  expectWeights({0.2, 0.2, 0.2}, 2, buehler, {0.5, 0.5, 0.0});
  EXPECT_TRUE(lumigraphWeights({}, 4).empty());

  // At an epipole (penalty 0) Buehler's ramp still gives the other views weight...
  expectWeights({0.0, 0.1, 0.2, 0.4}, 4, buehler, {1.0 / 2.25, 0.75 / 2.25, 0.5 / 2.25, 0.0});
  // ...the epipole-consistent ramp (divided by the penalty) gives the epipole view all of it,
  const auto epipole = LumigraphBlend::EpipoleConsistent;
  expectWeights({0.0, 0.1, 0.2, 0.4}, 4, epipole, {1.0, 0.0, 0.0, 0.0});
  expectWeights({0.3, 0.0, 0.0}, 4, epipole, {0.0, 0.5, 0.5});
  // and elsewhere is (1 - p / t) / p normalised.
  expectWeights({0.1, 0.2, 0.4}, 4, epipole, {0.75, 0.25, 0.0});
}

TEST(UnstructuredLumigraph, AnInputCameraReproducesItsViewAmongOthers) {
  test::SurfaceScene s("cube.obj");
  const camera::Camera front = around(s, 0), left = around(s, -20), right = around(s, 45);
  const io::ImageRGBA frontImage = patterned(*s.scene, front);
  const io::ImageRGBA red = flat(Vec3(1, 0, 0)), blue = flat(Vec3(0, 0, 1));
  const std::vector<LumigraphView> views = {{&left, &red}, {&front, &frontImage}, {&right, &blue}};

  // Largest colour difference where the input is covered, and alpha must match everywhere.
  auto maxError = [&](const io::ImageRGBA& image) {
    double worst = 0.0;
    for (int y = 0; y < kH; ++y)
      for (int x = 0; x < kW; ++x) {
        EXPECT_EQ(image.at(x, y)[3], frontImage.at(x, y)[3]) << x << " " << y;
        if (frontImage.at(x, y)[3] > 0.0f)
          worst = std::max(worst, (rgb(image, x, y) - rgb(frontImage, x, y)).cwiseAbs().maxCoeff());
      }
    return worst;
  };

  LumigraphOptions options;
  options.blend = LumigraphBlend::EpipoleConsistent;
  LumigraphStats stats;
  const io::ImageRGBA exact = render(s, views, front, options, &stats);
  EXPECT_LT(maxError(exact), 1e-4);
  EXPECT_EQ(stats.holes, 0);
  EXPECT_GT(stats.hits, 500);

  // Buehler's ramp with k = 2 uses the best view alone: exact too.
  options.blend = LumigraphBlend::Buehler;
  options.k = 2;
  EXPECT_LT(maxError(render(s, views, front, options)), 1e-4);

  // With the default k = 4 the nearer side view keeps a weight at the epipole and shows.
  options.k = 4;
  EXPECT_GT(maxError(render(s, views, front, options)), 0.1);
}

TEST(UnstructuredLumigraph, OrthographicCamerasAreRaysAlongTheirAxis) {
  test::SurfaceScene s("cube.obj");
  const Bounds3 b = s.scene->tessellation().bounds();
  const camera::Camera front =
      camera::Camera::orthographicLookAt(b.center() + 2.0 * b.diagonal() * Vec3::UnitZ(),
                                         b.center(), Vec3::UnitY(), 1.2 * b.diagonal(), kW, kH)
          .value();
  const camera::Camera side = around(s, 20);
  const io::ImageRGBA frontImage = patterned(*s.scene, front);
  const io::ImageRGBA red = flat(Vec3(1, 0, 0));
  const std::vector<LumigraphView> views = {{&side, &red}, {&front, &frontImage}};
  LumigraphOptions options;
  options.blend = LumigraphBlend::EpipoleConsistent;
  LumigraphStats stats;
  const io::ImageRGBA image = render(s, views, front, options, &stats);
  EXPECT_EQ(stats.holes, 0);
  EXPECT_GT(stats.hits, 300);
  double worst = 0.0;
  for (int y = 0; y < kH; ++y)
    for (int x = 0; x < kW; ++x)
      if (frontImage.at(x, y)[3] > 0.0f)
        worst = std::max(worst, (rgb(image, x, y) - rgb(frontImage, x, y)).cwiseAbs().maxCoeff());
  EXPECT_LT(worst, 1e-4) << "the orthographic view reproduces itself";

  // From behind, the orthographic front view sees none of it (its rays are blocked).
  render(s, views, around(s, 180), options, &stats);
  EXPECT_EQ(stats.holes, stats.hits);
}

TEST(UnstructuredLumigraph, BlendWeightsFollowThePenaltiesAndKLimitsTheViews) {
  test::SurfaceScene s("cube.obj");
  const camera::Camera novel = around(s, 5);
  // In order of angle from the novel view: 10, 25, 40 and 65 degrees.
  const std::vector<camera::Camera> cameras = {around(s, 15), around(s, -20), around(s, 45),
                                               around(s, -60)};
  const std::vector<Vec3> colours = {Vec3(1, 0, 0), Vec3(0, 1, 0), Vec3(0, 0, 1), Vec3(1, 1, 1)};
  std::vector<io::ImageRGBA> images;
  for (const Vec3& c : colours) images.push_back(flat(c));
  std::vector<LumigraphView> views;
  for (size_t i = 0; i < cameras.size(); ++i) views.push_back({&cameras[i], &images[i]});

  const int x = kW / 2 + 3, y = kH / 2 - 2;
  const Vec3 p = hitAt(s, novel, x, y);
  LumigraphOptions options;
  std::vector<double> penalties;
  for (const camera::Camera& c : cameras)
    penalties.push_back(penalty(p, c.position(), novel.position(), options.resolutionWeight));
  ASSERT_TRUE(std::is_sorted(penalties.begin(), penalties.end()));
  EXPECT_GT(std::abs(penalties[0] - degrees(10)), 1e-3) << "the point is not at the centre";

  for (int k = 1; k <= 5; ++k) {
    options.k = k;
    const io::ImageRGBA image = render(s, views, novel, options);
    const Vec3 got = rgb(image, x, y);
    const Vec3 want = expectedBlend(penalties, colours, k);
    EXPECT_NEAR((got - want).cwiseAbs().maxCoeff(), 0.0, 1e-5)
        << "k " << k << ": " << got.transpose() << " vs " << want.transpose();
    // k - 1 views contribute (of the 4 there are): red, then green, then blue.
    const int contributing = std::max(1, std::min(k, 4) - 1);
    EXPECT_GT(got.x(), 0.1) << k;
    EXPECT_EQ(got.y() > 1e-6, contributing >= 2) << k;
    EXPECT_EQ(got.z() > 1e-6, contributing >= 3) << k;
  }
}

TEST(UnstructuredLumigraph, AViewWhoseSightOfThePointIsBlockedContributesNothing) {
  // A blob at the origin and a small one between it and camera B: B is nearer the novel view in
  // angle than C but cannot see the middle of the big blob.
  mesh::MeshData data = test::cubeData();
  const Vec3 b = 8.0 * turned(Vec3::UnitZ(), 25), c = 8.0 * turned(Vec3::UnitZ(), -40);
  const Vec3 front(0, 0, 0.8);  // about where the novel view's centre ray meets the big blob
  const Vec3 occluder = front + 0.45 * (b - front);
  const size_t n = data.positions.size();
  for (size_t i = 0; i < n; ++i) data.positions.push_back(occluder + 0.35 * data.positions[i]);
  const size_t faceVertices = data.faceVertices.size();
  for (size_t i = 0; i < faceVertices; ++i)
    data.faceVertices.push_back(data.faceVertices[i] + int(n));
  data.faceSizes.insert(data.faceSizes.end(), data.faceSizes.begin(), data.faceSizes.end());
  test::SurfaceScene s(test::build(data));
  test::SurfaceScene alone("cube.obj");

  const camera::Camera novel = lookFrom(Vec3(0, 0, 8), Vec3::Zero());
  const camera::Camera camB = lookFrom(b, Vec3::Zero()), camC = lookFrom(c, Vec3::Zero());
  const io::ImageRGBA red = flat(Vec3(1, 0, 0)), green = flat(Vec3(0, 1, 0));
  const std::vector<LumigraphView> views = {{&camB, &red}, {&camC, &green}};

  // Without the small blob B sees the middle and, nearer in angle, wins it.
  EXPECT_NEAR((rgb(render(alone, views, novel), kW / 2, kH / 2) - Vec3(1, 0, 0)).norm(), 0, 1e-6);

  const io::ImageRGBA image = render(s, views, novel);
  EXPECT_NEAR((rgb(image, kW / 2, kH / 2) - Vec3(0, 1, 0)).norm(), 0, 1e-6);
  int reds = 0, greens = 0;
  for (int y = 0; y < kH; ++y)
    for (int x = 0; x < kW; ++x) {
      if (image.at(x, y)[3] == 0.0f) continue;
      const Vec3 p = hitAt(s, novel, x, y);
      if (p.norm() > 1.2) continue;  // the small blob
      // Whether B's sight line to p is blocked, by the first hit along it.
      raycast::Ray ray;
      ray.origin = b;
      ray.direction = (p - b).normalized();
      const auto first = s.scene->intersect(ray);
      ASSERT_TRUE(first.has_value());
      const bool blocked = first->t < (p - b).norm() - 1e-3;
      const Vec3 got = rgb(image, x, y);
      if (blocked) {
        EXPECT_LT(got.x(), 1e-6) << x << " " << y << " uses the blocked view";
      }
      reds += got.x() == 1.0 && got.y() == 0.0;
      greens += got.x() == 0.0 && got.y() == 1.0;
    }
  EXPECT_GT(reds, 20) << "B still sees the rim";
  EXPECT_GT(greens, 20) << "the small blob hides the middle from B";
}

TEST(UnstructuredLumigraph, AViewOfTheOtherSideOfAnOpenSurfaceContributesNothing) {
  // An open sheet in z = 0: the camera below sees the same points, but their other side.
  test::SurfaceScene s(test::build(test::gridData(4)));
  const Vec3 centre(0.5, 0.5, 0.0);
  const camera::Camera novel = lookFrom(centre + Vec3(0, 0, 3), centre);
  const camera::Camera below = lookFrom(centre + Vec3(0.3, 0, -3), centre);
  const camera::Camera above = lookFrom(centre + 3.0 * turned(Vec3::UnitZ(), 50), centre);
  const io::ImageRGBA red = flat(Vec3(1, 0, 0)), green = flat(Vec3(0, 1, 0));

  LumigraphStats stats;
  const std::vector<LumigraphView> fromBelow = {{&below, &red}};
  render(s, fromBelow, novel, {}, &stats);
  EXPECT_GT(stats.hits, 200);
  EXPECT_EQ(stats.holes, stats.hits);

  // A view from the novel view's side still counts, and alone.
  const std::vector<LumigraphView> both = {{&below, &red}, {&above, &green}};
  const io::ImageRGBA image = render(s, both, novel, {}, &stats);
  EXPECT_EQ(stats.holes, 0);
  EXPECT_NEAR((rgb(image, kW / 2, kH / 2) - Vec3(0, 1, 0)).norm(), 0, 1e-6);
}

TEST(UnstructuredLumigraph, UnseenSurfaceIsAHoleAndAlphaIsCoverage) {
  test::SurfaceScene s("cube.obj");
  const camera::Camera front = around(s, 0);
  // Only the right half of the front view counts; the left half is red under alpha 0.
  io::ImageRGBA image = flat(Vec3(0, 1, 0));
  for (int y = 0; y < kH; ++y)
    for (int x = 0; x < kW / 2; ++x) {
      float* p = image.at(x, y);
      p[0] = 1.0f;
      p[1] = p[2] = p[3] = 0.0f;
    }
  const std::vector<LumigraphView> views = {{&front, &image}};
  LumigraphOptions options;
  options.supersampling = 2;
  LumigraphStats stats;
  const io::ImageRGBA out = render(s, views, front, options, &stats);
  EXPECT_EQ(stats.rays, long(kW) * kH * 4);
  EXPECT_GT(stats.holes, 100);
  EXPECT_LT(stats.holes, stats.hits);

  // Alpha is the fraction of the 2 x 2 rays of each pixel that hit.
  const camera::Camera fine = front.resized(2 * kW, 2 * kH);
  int partial = 0, checkedRows = 0;
  for (int y = 0; y < kH; ++y) {
    for (int x = 0; x < kW; ++x) {
      int hits = 0;
      for (int j = 0; j < 2; ++j)
        for (int i = 0; i < 2; ++i) {
          const camera::CameraRay r = fine.ray(2 * x + i + 0.5, 2 * y + j + 0.5);
          raycast::Ray ray;
          ray.origin = r.origin;
          ray.direction = r.direction;
          hits += s.scene->intersect(ray).has_value();
        }
      EXPECT_EQ(out.at(x, y)[3], 0.25f * hits) << x << " " << y;
      partial += hits > 0 && hits < 4;
    }
    // Either side of the alpha edge, on fully covered pixels: the hole colour, then pure green
    // (the red under alpha 0 one pixel left does not bleed in).
    if (out.at(kW / 2 - 1, y)[3] == 1.0f && out.at(kW / 2, y)[3] == 1.0f) {
      ++checkedRows;
      EXPECT_NEAR((rgb(out, kW / 2 - 1, y) - options.holeColour).norm(), 0, 1e-6) << y;
      EXPECT_NEAR((rgb(out, kW / 2, y) - Vec3(0, 1, 0)).norm(), 0, 1e-6) << y;
    }
  }
  EXPECT_GT(partial, 10) << "antialiased silhouette";
  EXPECT_GT(checkedRows, 10);

  // From behind, the front view's centre cannot see anything that is hit: all holes, even
  // though every hit projects inside the front image.
  options.supersampling = 1;
  const io::ImageRGBA back = render(s, views, around(s, 180), options, &stats);
  EXPECT_GT(stats.hits, 500);
  EXPECT_EQ(stats.holes, stats.hits);
  for (int y = 0; y < kH; ++y)
    for (int x = 0; x < kW; ++x)
      if (back.at(x, y)[3] > 0.0f) {
        EXPECT_NEAR((rgb(back, x, y) - options.holeColour).norm(), 0, 1e-6) << x << " " << y;
      }
}

TEST(UnstructuredLumigraph, TheCloserOfTwoViewsAtTheSameAngleWins) {
  test::SurfaceScene s("cube.obj");
  const camera::Camera novel = lookFrom(Vec3(0, 0, 6), Vec3::Zero());
  const int x = kW / 2, y = kH / 2;
  const Vec3 p = hitAt(s, novel, x, y);
  const Vec3 toNovel = (novel.position() - p).normalized();
  const double novelDistance = (novel.position() - p).norm();
  const io::ImageRGBA red = flat(Vec3(1, 0, 0)), green = flat(Vec3(0, 1, 0)),
                      blue = flat(Vec3(0, 0, 1));
  // The red view 3 units from p, the green one 12, both 25 degrees from the novel ray (on either
  // side); blue further round at the novel view's distance, so that three views are candidates.
  for (double side : {1.0, -1.0}) {
    const camera::Camera nearCam = lookFrom(p + 3.0 * turned(toNovel, 25 * side), p);
    const camera::Camera farCam = lookFrom(p + 12.0 * turned(toNovel, -25 * side), p);
    const camera::Camera other = lookFrom(p + novelDistance * turned(toNovel, 55 * side), p);
    const std::vector<LumigraphView> views = {{&farCam, &green}, {&nearCam, &red}, {&other, &blue}};

    const Vec3 got = rgb(render(s, views, novel), x, y);
    EXPECT_GT(got.x(), 0.3) << side;
    EXPECT_EQ(got.y(), 0.0) << side << ": the far view's resolution penalty puts it last";

    // Without the resolution term the two are tied and share equally.
    LumigraphOptions options;
    options.resolutionWeight = 0.0;
    const Vec3 tied = rgb(render(s, views, novel, options), x, y);
    EXPECT_GT(tied.x(), 0.2) << side;
    EXPECT_NEAR(tied.x(), tied.y(), 1e-5) << side;
  }
}

TEST(UnstructuredLumigraph, CanBeCancelled) {
  test::SurfaceScene s("cube.obj");
  const camera::Camera front = around(s, 0);
  const io::ImageRGBA image = flat(Vec3(0, 1, 0));
  const std::vector<LumigraphView> views = {{&front, &image}};
  int calls = 0;
  auto out =
      renderUnstructuredLumigraph(*s.scene, views, front, {}, [&](double) { return ++calls < 2; });
  EXPECT_FALSE(out.has_value());
  EXPECT_GE(calls, 2);
}

}  // namespace
}  // namespace aspect::render
