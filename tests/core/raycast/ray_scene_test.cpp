#include "aspect/raycast/ray_scene.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <cstdio>
#include <filesystem>
#include <mutex>
#include <random>
#include <string>
#include <vector>

#include "aspect/manifold/atlas.h"
#include "test_meshes.h"

namespace aspect::raycast {
namespace {

struct World {
  subd::LimitSurface surface;
  RayScene scene;
};

World worldOf(const mesh::ControlMesh& mesh, const TessellationOptions& options = {}) {
  auto surface = subd::LimitSurface::create(mesh);
  EXPECT_TRUE(surface.ok()) << (surface.ok() ? "" : surface.error().message);
  auto scene = RayScene::create(Tessellation::build(*surface, options));
  EXPECT_TRUE(scene.ok()) << (scene.ok() ? "" : scene.error().message);
  return {std::move(surface).value(), std::move(scene).value()};
}

World worldOf(mesh::MeshData data) {
  return worldOf(test::build(std::move(data)));
}

Vec3 randomDirection(std::mt19937& rng) {
  std::normal_distribution<double> n;
  Vec3 d;
  do d = Vec3(n(rng), n(rng), n(rng));
  while (d.norm() < 1e-3);
  return d.normalized();
}

Vec3 triangleNormal(const Tessellation& t, int tri) {
  const auto& v = t.vertices();
  const auto& idx = t.triangles();
  auto p = [&](int k) {
    const uint32_t i = idx[3 * tri + k];
    return Vec3(v[3 * i], v[3 * i + 1], v[3 * i + 2]);
  };
  return (p(1) - p(0)).cross(p(2) - p(0)).normalized();
}

// Number of surface crossings along a ray (restarting just past each hit).
int crossings(const RayScene& scene, Vec3 origin, const Vec3& dir) {
  int n = 0;
  for (int guard = 0; guard < 1000; ++guard) {
    auto hit = scene.intersect({origin, dir});
    if (!hit) break;
    ++n;
    origin = hit->position + 1e-5 * dir;
  }
  return n;
}

// A point inside a closed surface: odd crossings along several random directions.
std::optional<Vec3> insidePoint(const RayScene& scene, const Bounds3& bounds) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  for (int attempt = 0; attempt < 2000; ++attempt) {
    const Vec3 p = attempt == 0
                       ? bounds.center()
                       : Vec3(bounds.min +
                              bounds.extent().cwiseProduct(Vec3(unit(rng), unit(rng), unit(rng))));
    bool inside = true;
    for (int k = 0; k < 7 && inside; ++k) inside = crossings(scene, p, randomDirection(rng)) % 2;
    if (inside) return p;
  }
  return std::nullopt;
}

void expectWatertight(const RayScene& scene, const Vec3& inside, const std::string& name) {
  std::mt19937 rng(3);
  int misses = 0;
  for (int i = 0; i < 100000; ++i) misses += !scene.intersect({inside, randomDirection(rng)});
  EXPECT_EQ(misses, 0) << name << ": rays from " << inside.transpose() << " escaped";
}

TEST(RayScene, RaysFromInsideClosedSurfacesAlwaysHit) {
  expectWatertight(worldOf(test::cubeData()).scene, Vec3::Zero(), "cube");
  expectWatertight(worldOf(test::torusData(12, 8, 2.0, 0.7)).scene, Vec3(2.0, 0, 0), "torus");
  {
    World pyramid = worldOf(test::pyramidData());
    auto p = insidePoint(pyramid.scene, pyramid.surface.mesh().bounds());
    ASSERT_TRUE(p);
    expectWatertight(pyramid.scene, *p, "pyramid");
  }
  expectWatertight(worldOf(test::pentagonalPrismData()).scene, Vec3::Zero(), "pentagonal prism");
  for (const std::string& name : test::closedExamples()) {
    World w = worldOf(test::loadExample(name));
    auto p = insidePoint(w.scene, w.surface.mesh().bounds());
    ASSERT_TRUE(p) << name << ": no inside point found";
    expectWatertight(w.scene, *p, name);
  }
}

// Rays from a sphere around the mesh toward random points of its bounding box.
std::vector<Ray> outsideRays(const Bounds3& b, int count, uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::vector<Ray> rays;
  for (int i = 0; i < count; ++i) {
    const Vec3 origin = b.center() + 1.5 * b.diagonal() * randomDirection(rng);
    const Vec3 target = b.min + b.extent().cwiseProduct(Vec3(unit(rng), unit(rng), unit(rng)));
    rays.push_back({origin, (target - origin).normalized()});
  }
  return rays;
}

void expectHitsOnTheSurface(const World& w, const std::string& name) {
  const Tessellation& t = w.scene.tessellation();
  const double scale = w.surface.mesh().bounds().diagonal();
  int hits = 0, refinedCount = 0;
  double worst = 0, worstRefined = 0, worstOnRay = 0;
  for (const Ray& ray : outsideRays(w.surface.mesh().bounds(), 5000, 5)) {
    auto hit = w.scene.intersect(ray);
    if (!hit) continue;
    ++hits;
    EXPECT_GT(hit->t, 0.0);
    EXPECT_LT((hit->position - (ray.origin + hit->t * ray.direction)).norm(), 1e-12 * scale);
    EXPECT_EQ(hit->ptex.face, t.param(hit->triangle).ptexFace);
    worst = std::max(worst, (hit->position - w.surface.position(hit->ptex)).norm());
    // First hits from outside are front faces; the limit normal agrees.
    const Vec3 n = triangleNormal(t, hit->triangle);
    EXPECT_LT(n.dot(ray.direction), 0.0) << name;
    EXPECT_GT(n.dot(w.surface.evaluate(hit->ptex).normal()), 0.0) << name;

    const SurfaceHit refined = refineToLimit(w.surface, ray, *hit);
    if (refined.t == hit->t) continue;  // not converged: returned unchanged
    ++refinedCount;
    EXPECT_EQ(refined.ptex.face, hit->ptex.face);
    EXPECT_EQ(refined.triangle, hit->triangle);
    worstRefined =
        std::max(worstRefined, (refined.position - w.surface.position(refined.ptex)).norm());
    const Vec3 toPoint = refined.position - ray.origin;
    worstOnRay =
        std::max(worstOnRay, (toPoint - toPoint.dot(ray.direction) * ray.direction).norm());
  }
  EXPECT_GT(hits, 1000) << name;
  // The tolerance, plus the float rounding of Embree's t.
  EXPECT_LE(worst, t.tolerance() + 1e-6 * scale) << name;
  // Newton converges for (nearly) every hit; those that do are exact.
  EXPECT_GE(refinedCount, hits * 99 / 100) << name;
  EXPECT_LT(worstRefined, 1e-9 * scale) << name;
  EXPECT_LT(worstOnRay, 1e-9 * scale) << name;
}

TEST(RayScene, HitsLieOnTheLimitSurfaceAndRefineOntoIt) {
  expectHitsOnTheSurface(worldOf(test::cubeData()), "cube");
  expectHitsOnTheSurface(worldOf(test::torusData(12, 8)), "torus");
  expectHitsOnTheSurface(worldOf(test::pyramidData()), "pyramid");
  expectHitsOnTheSurface(worldOf(test::pentagonalPrismData()), "pentagonal prism");
  for (const std::string& name : test::closedExamples())
    expectHitsOnTheSurface(worldOf(test::loadExample(name)), name);
}

TEST(RayScene, RefineToLimitKeepsAHitItCannotImprove) {
  World w = worldOf(test::cubeData());
  const Ray ray{Vec3(0, 0, 5), Vec3(0, 0, -1)};
  auto hit = w.scene.intersect(ray);
  ASSERT_TRUE(hit);
  // A ray that does not pass near the hit: Newton cannot converge inside the ptex face.
  const Ray elsewhere{Vec3(20, 0, 5), Vec3(0, 0, -1)};
  const SurfaceHit same = refineToLimit(w.surface, elsewhere, *hit);
  EXPECT_EQ(same.t, hit->t);
  EXPECT_EQ(same.ptex.u, hit->ptex.u);
  EXPECT_EQ(same.ptex.v, hit->ptex.v);
  // No steps at all: unchanged unless already converged.
  const SurfaceHit zero = refineToLimit(w.surface, ray, *hit, 0);
  EXPECT_EQ(zero.t, hit->t);
}

TEST(RayScene, OccludedAgreesWithIntersect) {
  World w = worldOf(test::torusData(12, 8));
  int agree = 0, total = 0;
  for (Ray ray : outsideRays(w.surface.mesh().bounds(), 2000, 9)) {
    auto hit = w.scene.intersect(ray);
    agree += hit.has_value() == w.scene.occluded(ray);
    ++total;
    if (hit) {  // a segment that ends before the hit is not occluded
      ray.tFar = 0.99 * hit->t;
      EXPECT_FALSE(w.scene.occluded(ray));
      EXPECT_FALSE(w.scene.intersect(ray));
    }
  }
  EXPECT_EQ(agree, total);
}

TEST(RayScene, PacketsMatchSingleRaysAndCoverEveryPixelOnce) {
  World w = worldOf(test::torusData(12, 8));
  // Not a multiple of the tile size, so edge tiles are partial.
  const camera::Camera cam = camera::framingCamera(w.surface.mesh().bounds(), 203, 117);
  std::vector<int> covered(size_t(cam.width()) * cam.height(), 0);
  std::vector<std::optional<SurfaceHit>> image(covered.size());
  std::mutex mutex;
  int tiles = 0;
  const bool finished = w.scene.castImage(cam, [&](const TileHits& tile) {
    EXPECT_EQ(tile.hits.size(), size_t(tile.rect.width()) * tile.rect.height());
    EXPECT_LE(tile.rect.width(), 16);
    EXPECT_LE(tile.rect.height(), 16);
    std::lock_guard lock(mutex);
    ++tiles;
    for (int y = tile.rect.y0; y < tile.rect.y1; ++y)
      for (int x = tile.rect.x0; x < tile.rect.x1; ++x) {
        const size_t i = size_t(y) * cam.width() + x;
        ++covered[i];
        image[i] = tile.hits[size_t(y - tile.rect.y0) * tile.rect.width() + (x - tile.rect.x0)];
      }
    return true;
  });
  EXPECT_TRUE(finished);
  EXPECT_EQ(tiles, 13 * 8);
  for (int c : covered) ASSERT_EQ(c, 1);

  int64_t hits = 0, sameTriangle = 0;
  for (int y = 0; y < cam.height(); ++y)
    for (int x = 0; x < cam.width(); ++x) {
      const camera::CameraRay r = cam.ray(x + 0.5, y + 0.5);
      const auto single = w.scene.intersect({r.origin, r.direction});
      const auto& packet = image[size_t(y) * cam.width() + x];
      ASSERT_EQ(single.has_value(), packet.has_value()) << x << ", " << y;
      if (!single) continue;
      ++hits;
      sameTriangle += single->triangle == packet->triangle;
      EXPECT_NEAR(single->t, packet->t, 1e-5) << x << ", " << y;
      EXPECT_LT((single->position - packet->position).norm(), 1e-4);
      if (single->triangle == packet->triangle) {
        // The same triangle: the same surface parameter (barycentrics differ by float rounding).
        EXPECT_EQ(single->ptex.face, packet->ptex.face) << x << ", " << y;
        EXPECT_NEAR(single->ptex.u, packet->ptex.u, 1e-5) << x << ", " << y;
        EXPECT_NEAR(single->ptex.v, packet->ptex.v, 1e-5) << x << ", " << y;
      }
    }
  EXPECT_GT(hits, cam.width() * cam.height() / 20);
  // Packet and single-ray kernels may break ties on shared edges differently, nothing more.
  EXPECT_GE(sameTriangle, hits - hits / 1000);
  EXPECT_EQ(w.scene.castImageRaw(cam), hits);
}

TEST(RayScene, OrthographicImagesWork) {
  World w = worldOf(test::cubeData());
  auto cam = camera::Camera::orthographicLookAt({0, 0, 5}, {0, 0, 0}, {0, 1, 0}, 4.0, 64, 64);
  ASSERT_TRUE(cam.ok());
  const int64_t hits = w.scene.castImageRaw(*cam);
  // The limit of the cube is a rounded shape inside [-1, 1]^3: it covers less than the
  // control cube's 32 x 32 pixels but most of a disc of radius ~0.8 * 16 pixels.
  EXPECT_GT(hits, 400);
  EXPECT_LT(hits, 32 * 32);
}

TEST(RayScene, CancellingStopsTheImage) {
  World w = worldOf(test::cubeData());
  const camera::Camera cam = camera::framingCamera(w.surface.mesh().bounds(), 512, 512);
  std::atomic<int> calls{0};
  const bool finished = w.scene.castImage(cam, [&](const TileHits&) {
    ++calls;
    return false;
  });
  EXPECT_FALSE(finished);
  EXPECT_GE(calls.load(), 1);
  EXPECT_LT(calls.load(), 32 * 32 / 4);  // far fewer than the 1024 tiles
}

TEST(RayScene, OpenGridBoundaryAndHoles) {
  World grid = worldOf(test::gridData(4));
  EXPECT_TRUE(grid.scene.intersect({Vec3(0.5, 0.5, 1), Vec3(0, 0, -1)}));
  EXPECT_TRUE(grid.scene.intersect({Vec3(0.5, 0.5, -1), Vec3(0, 0, 1)}));  // from below too
  EXPECT_FALSE(grid.scene.intersect({Vec3(1.5, 0.5, 1), Vec3(0, 0, -1)}));
  EXPECT_FALSE(grid.scene.intersect({Vec3(-0.01, 0.5, 1), Vec3(0, 0, -1)}));

  mesh::MeshData data = test::cubeData();
  data.holes = {1};  // the top face (z = 1)
  World open = worldOf(test::build(data));
  // Straight up from the centre through the hole: nothing. Down: the bottom.
  EXPECT_FALSE(open.scene.intersect({Vec3::Zero(), Vec3(0, 0, 1)}));
  EXPECT_TRUE(open.scene.intersect({Vec3::Zero(), Vec3(0, 0, -1)}));
  // From above through the hole the ray meets the inside (the back) of the bottom face.
  auto inside = open.scene.intersect({Vec3(0, 0, 5), Vec3(0, 0, -1)});
  ASSERT_TRUE(inside);
  EXPECT_LT(inside->position.z(), 0.0);
  EXPECT_LT(triangleNormal(open.scene.tessellation(), inside->triangle).z(), 0.0);
}

mesh::ControlMesh creasedCube() {
  auto m = mesh::readObj(test::assetPath("meshes/creased_cube.obj"));
  EXPECT_TRUE(m.ok()) << (m.ok() ? "" : m.error().message);
  EXPECT_FALSE(m->creases().empty());
  return std::move(m).value();
}

// Infinitely sharp creases: the tessellation stays watertight and on the surface.
TEST(RayScene, CreasedMeshesAreWatertightAndOnTheSurface) {
  World w = worldOf(creasedCube());
  auto p = insidePoint(w.scene, w.surface.mesh().bounds());
  ASSERT_TRUE(p);
  expectWatertight(w.scene, *p, "creased cube");
  expectHitsOnTheSurface(w, "creased cube");
}

// Hits map on to the atlas: every hit lies in one to three charts, and each of them maps its
// (s, t) back to the hit's surface point, within the tessellation's tolerance of the hit.
TEST(RayScene, HitsMapOnToAtlasCharts) {
  for (const char* name : {"cube.obj", "fish.obj"}) {
    World w = worldOf(test::loadExample(name));
    const manifold::Atlas atlas = manifold::Atlas::create(w.surface);
    const double scale = w.surface.mesh().bounds().diagonal();
    const double tolerance = w.scene.tessellation().tolerance() + 1e-6 * scale;
    int hits = 0;
    double worst = 0.0;
    for (const Ray& ray : outsideRays(w.surface.mesh().bounds(), 3000, 21)) {
      auto hit = w.scene.intersect(ray);
      if (!hit) continue;
      ++hits;
      const manifold::ChartPoints charts = atlas.chartsAt(hit->ptex);
      ASSERT_GE(charts.count, 1) << name;
      ASSERT_LE(charts.count, 3) << name;
      double weights = 0.0;
      for (const manifold::ChartPoint& c : charts) {
        auto back = atlas.ptexFromChart(c.chart, c.st);
        ASSERT_TRUE(back.has_value()) << name << " chart " << c.chart;
        const double d = (w.surface.position(*back) - hit->position).norm();
        EXPECT_LE(d, tolerance) << name << " chart " << c.chart;
        worst = std::max(worst, d);
        weights += c.weight;
      }
      EXPECT_NEAR(weights, 1.0, 1e-12) << name;
    }
    EXPECT_GT(hits, 500) << name;
    std::printf("%s: %d hits, worst chart point %.3g from the hit (tolerance %.3g)\n", name, hits,
                worst, tolerance);
  }
}

TEST(RayScene, MovedScenesKeepWorking) {
  World w = worldOf(test::cubeData());
  RayScene moved = std::move(w.scene);
  EXPECT_TRUE(moved.intersect({Vec3(0, 0, 5), Vec3(0, 0, -1)}));
  RayScene other = std::move(worldOf(test::torusData(12, 8)).scene);
  other = std::move(moved);
  EXPECT_TRUE(other.intersect({Vec3(0, 0, 5), Vec3(0, 0, -1)}));
}

}  // namespace
}  // namespace aspect::raycast
