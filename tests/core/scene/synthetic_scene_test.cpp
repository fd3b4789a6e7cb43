#include "aspect/scene/synthetic_scene.h"

#include <gtest/gtest.h>

#include <cmath>

#include "aspect/capture/snapshot.h"
#include "aspect/directions/icosahedral_bins.h"
#include "aspect/directions/octahedral.h"
#include "test_scene.h"

namespace aspect::scene {
namespace {

// A flat square [-1, 1]^2 in the z = 0 plane, facing +z (an open grid: its limit surface is
// the plane itself).
test::SurfaceScene flatSquare() {
  mesh::MeshData d = test::gridData(4);
  for (Vec3& p : d.positions) p = Vec3(2 * p.x() - 1, 2 * p.y() - 1, 0);
  return test::SurfaceScene(test::build(std::move(d)));
}

Panel emitterPanel(const Vec3& origin, const Vec3& edgeU, const Vec3& edgeV, const Vec3& radiance,
                   int samples) {
  Panel p;
  p.name = "light";
  p.kind = Panel::Kind::Emitter;
  p.origin = origin;
  p.edgeU = edgeU;
  p.edgeV = edgeV;
  p.colour = radiance;
  p.lightSamples = samples;
  return p;
}

Material matte(const Vec3& albedo) {
  Material m;
  m.name = "matte";
  m.diffuse = albedo;
  return m;
}

Material perfectMirror() {
  Material m;
  m.name = "mirror";
  m.specular = Vec3::Ones();
  return m;
}

// Irradiance at p (normal n) from a uniform Lambertian polygon of radiance 1: Lambert's closed
// form, E = 1/2 sum_i angle(a_i, a_i+1) n . normalize(a_i x a_i+1), a_i = v_i - p.
double polygonIrradiance(const std::vector<Vec3>& polygon, const Vec3& p, const Vec3& n) {
  double sum = 0.0;
  for (size_t i = 0; i < polygon.size(); ++i) {
    const Vec3 a = (polygon[i] - p).normalized();
    const Vec3 b = (polygon[(i + 1) % polygon.size()] - p).normalized();
    const double angle = std::acos(std::clamp(a.dot(b), -1.0, 1.0));
    sum += angle * n.dot(a.cross(b).normalized());
  }
  return 0.5 * std::abs(sum);
}

TEST(SyntheticScene, DiffusePlaneUnderOneLightMatchesLambertsFormula) {
  const test::SurfaceScene s = flatSquare();
  EnvironmentDescription room;
  const Vec3 corner(-0.3, -0.2, 2.0), edgeU(0.6, 0, 0), edgeV(0, 0.5, 0);
  Panel light = emitterPanel(corner, edgeV, edgeU, Vec3(10, 5, 2), 32);  // faces -z
  ASSERT_LT(light.normal().z(), 0);
  room.panels.push_back(light);
  const Vec3 albedo(0.8, 0.5, 0.25);
  auto scene = SyntheticScene::create(*s.limit, *s.scene, matte(albedo), room);
  ASSERT_TRUE(scene.ok()) << scene.error().message;
  const std::vector<Vec3> polygon = {corner, corner + edgeU, corner + edgeU + edgeV,
                                     corner + edgeV};
  for (const Vec3& p : {Vec3(0, 0, 0), Vec3(0.5, -0.4, 0), Vec3(-0.8, 0.7, 0)}) {
    const double e = polygonIrradiance(polygon, p, Vec3::UnitZ());
    for (const Vec3& eye : {Vec3(0, 0, 1), Vec3(0.6, 0.0, 0.8), Vec3(-0.3, 0.9, 0.3)}) {
      const Vec3 radiance = scene->radiance(p, Vec3::UnitZ(), eye.normalized());
      for (int c = 0; c < 3; ++c)
        EXPECT_NEAR(radiance[c], albedo[c] * light.colour[c] * e / kPi,
                    2e-3 * albedo[c] * light.colour[c] * e / kPi)
            << "point " << p.transpose() << " channel " << c;
    }
  }
}

TEST(SyntheticScene, ShadowsBlockTheLightAndAmbientStays) {
  const test::SurfaceScene s = flatSquare();
  EnvironmentDescription room;
  room.ambientIrradiance = 0.25;
  room.panels.push_back(
      emitterPanel(Vec3(-0.1, -0.1, 2.0), Vec3(0, 0.2, 0), Vec3(0.2, 0, 0), Vec3(50, 50, 50), 4));
  Panel blocker;  // a diffuse card halfway up, wider than the light seen from the centre
  blocker.name = "card";
  blocker.origin = Vec3(-0.2, -0.2, 1.0);
  blocker.edgeU = Vec3(0.4, 0, 0);
  blocker.edgeV = Vec3(0, 0.4, 0);
  room.panels.push_back(blocker);
  auto scene = SyntheticScene::create(*s.limit, *s.scene, matte(Vec3::Constant(0.5)), room);
  ASSERT_TRUE(scene.ok()) << scene.error().message;
  const Vec3 shadowed = scene->radiance(Vec3::Zero(), Vec3::UnitZ(), Vec3::UnitZ());
  EXPECT_NEAR(shadowed.x(), 0.5 * 0.25 / kPi, 1e-12) << "only the ambient reaches the centre";
  const Vec3 lit = scene->radiance(Vec3(0.9, 0.9, 0), Vec3::UnitZ(), Vec3::UnitZ());
  EXPECT_GT(lit.x(), 2.0 * shadowed.x()) << "the card's shadow does not reach the corner";
}

// Where a ray from `origin` along `d` crosses the plane z = h.
Vec3 hitPlaneZ(const Vec3& origin, const Vec3& d, double h) {
  return origin + (h - origin.z()) / d.z() * d;
}

TEST(SyntheticScene, MirrorReflectsAKnownEnvironment) {
  const test::SurfaceScene s = flatSquare();
  // A checkered emitter filling the sky above the mirror, facing down: 8 x 8 world units,
  // squares of 1.
  EnvironmentDescription room;
  Panel sky = emitterPanel(Vec3(-4, -4, 3), Vec3(0, 8, 0), Vec3(8, 0, 0), Vec3(2, 1, 0.5), 1);
  sky.pattern = Pattern::Checker;
  sky.patternRepeat = Vec2(4, 4);
  ASSERT_LT(sky.normal().z(), 0);
  room.panels.push_back(sky);
  auto scene = SyntheticScene::create(*s.limit, *s.scene, perfectMirror(), room);
  ASSERT_TRUE(scene.ok()) << scene.error().message;

  const auto cam =
      camera::Camera::lookAt(Vec3(0.5, -2.0, 1.6), Vec3(0, 0, 0), Vec3::UnitZ(), 50, 64, 48);
  ASSERT_TRUE(cam.ok());
  auto image = scene->render(*cam);
  ASSERT_TRUE(image.has_value());
  int checked = 0, lit = 0;
  for (int y = 0; y < 48; ++y)
    for (int x = 0; x < 64; ++x) {
      const float* pixel = image->at(x, y);
      if (pixel[3] < 1.0f) continue;
      const camera::CameraRay ray = cam->ray(x + 0.5, y + 0.5);
      const Vec3 p = hitPlaneZ(ray.origin, ray.direction, 0.0);
      const Vec3 reflected(ray.direction.x(), ray.direction.y(), -ray.direction.z());
      const Vec3 q = hitPlaneZ(p, reflected, 3.0);
      // The checker's value at q, away from its edges (where the tessellated mirror's tiny
      // error could pick the other square).
      const double u = (q.y() + 4) / 8 * 4, v = (q.x() + 4) / 8 * 4;  // pattern coordinates
      const double fu = 2 * u - std::floor(2 * u), fv = 2 * v - std::floor(2 * v);
      if (std::min({fu, 1 - fu, fv, 1 - fv}) < 0.05) continue;
      const bool inside = std::abs(q.x()) < 4 && std::abs(q.y()) < 4;
      const Vec3 expected = inside ? Vec3(sky.colourAt(u / 4, v / 4)) : Vec3::Zero();
      for (int c = 0; c < 3; ++c) EXPECT_NEAR(pixel[c], expected[c], 1e-3) << x << " " << y;
      ++checked;
      lit += expected.x() > 0;
    }
  EXPECT_GT(checked, 500);
  EXPECT_GT(lit, 100);
  EXPECT_LT(lit, checked - 100) << "both colours of the checker are seen";
}

TEST(SyntheticScene, TheObjectSeesItselfInReflections) {
  // A mirror torus under a uniform sky. On the ring's inner wall, looking so that the mirror
  // direction crosses the hole and climbs, the reflection is the other side of the ring; only
  // after bouncing there does it reach the sky. So one bounce gives black and several give the
  // sky's radiance, exactly (perfect mirrors lose nothing).
  const test::SurfaceScene s("torus.obj");  // around the y axis, hole radius 0.6
  EnvironmentDescription room;
  room.panels.push_back(
      emitterPanel(Vec3(-50, 5, -50), Vec3(100, 0, 0), Vec3(0, 0, 100), Vec3::Ones(), 1));
  ASSERT_LT(room.panels[0].normal().y(), 0);
  const auto inner = s.scene->intersect({Vec3::Zero(), Vec3::UnitX()});
  ASSERT_TRUE(inner.has_value());
  const subd::LimitPoint at = s.limit->evaluate(inner->ptex);
  const Vec3 p = at.P, n = at.normal();  // the inner equator: normal -x
  ASSERT_GT(n.dot(-Vec3::UnitX()), 0.999);
  const Vec3 mirror = Vec3(-1, 0.12, 0).normalized();  // across the hole, climbing
  const Vec3 outgoing = 2 * mirror.dot(n) * n - mirror;
  SceneOptions one;
  one.maxDepth = 1;
  auto shallow = SyntheticScene::create(*s.limit, *s.scene, perfectMirror(), room, one);
  ASSERT_TRUE(shallow.ok());
  EXPECT_EQ(shallow->radiance(p, n, outgoing), Vec3::Zero());
  SceneOptions deep;
  deep.maxDepth = 6;
  auto full = SyntheticScene::create(*s.limit, *s.scene, perfectMirror(), room, deep);
  ASSERT_TRUE(full.ok());
  const Vec3 seen = full->radiance(p, n, outgoing);
  EXPECT_NEAR(seen.x(), 1.0, 1e-9);
  EXPECT_NEAR(seen.z(), 1.0, 1e-9);
}

TEST(SyntheticScene, MaterialsBehaveAsNamed) {
  const test::SurfaceScene s("cube.obj");
  auto plasticScene = SyntheticScene::create(*s.limit, *s.scene, plastic());
  auto metalScene = SyntheticScene::create(*s.limit, *s.scene, metal());
  auto texturedScene = SyntheticScene::create(*s.limit, *s.scene, textured());
  ASSERT_TRUE(plasticScene.ok() && metalScene.ok() && texturedScene.ok());
  // A point on the object's side facing the windows (at z = -7), its normal toward them.
  const raycast::Ray ray{Vec3(0, 0, -5), Vec3(0, 0, 1)};
  const auto hit = s.scene->intersect(ray);
  ASSERT_TRUE(hit.has_value());
  const subd::LimitPoint at = s.limit->evaluate(hit->ptex);
  const Vec3 p = at.P, n = at.normal();
  // The mirror direction of this outgoing direction points at the right window's centre.
  const Vec3 window = (Vec3(2.5, 0.6, -6.99) - p).normalized();
  const Vec3 towardWindowHighlight = 2 * window.dot(n) * n - window;
  const Vec3 elsewhere = (n + Vec3(0.0, -0.6, 0.0)).normalized();

  // Textured: diffuse, so the same from every direction, and different from point to point.
  const Vec3 t1 = texturedScene->radiance(p, n, towardWindowHighlight);
  EXPECT_NEAR((t1 - texturedScene->radiance(p, n, elsewhere)).norm(), 0.0, 1e-12);
  const Vec3 other = s.limit->evaluate({hit->ptex.face, 0.5 * hit->ptex.u, hit->ptex.v}).P;
  EXPECT_GT((textureColour(p) - textureColour(other)).norm(), 1e-3);

  // Plastic: the window's highlight where the mirror direction meets it.
  const Vec3 highlight = plasticScene->radiance(p, n, towardWindowHighlight);
  const Vec3 plain = plasticScene->radiance(p, n, elsewhere);
  EXPECT_GT(highlight.sum(), plain.sum() + 0.3);
  // Metal: mirror-like, so toward the highlight it returns most of the window's radiance (15,
  // times the brass reflectance, blurred a little by the roughness); high dynamic range.
  const Vec3 metalHighlight = metalScene->radiance(p, n, towardWindowHighlight);
  EXPECT_GT(metalHighlight.y(), 5.0);
  EXPECT_LT(metalScene->radiance(p, n, elsewhere).y(), 2.0);
}

TEST(SyntheticScene, ImagesAreTheRadianceAtEachPixelsHit) {
  const test::SurfaceScene s("cube.obj");
  auto scene = SyntheticScene::create(*s.limit, *s.scene, plastic());
  ASSERT_TRUE(scene.ok());
  const auto cam =
      camera::Camera::lookAt(Vec3(0.8, 0.6, 3.0), Vec3::Zero(), Vec3::UnitY(), 35, 48, 36);
  ASSERT_TRUE(cam.ok());
  SynthRenderStats stats;
  auto image = scene->render(*cam, {}, {}, &stats);
  ASSERT_TRUE(image.has_value());
  EXPECT_EQ(stats.rays, 48 * 36);
  int checked = 0;
  for (int y = 0; y < 36; y += 3)
    for (int x = 0; x < 48; x += 3) {
      const camera::CameraRay r = cam->ray(x + 0.5, y + 0.5);
      const auto hit = s.scene->intersect({r.origin, r.direction});
      EXPECT_EQ(image->at(x, y)[3], hit ? 1.0f : 0.0f) << x << " " << y;
      if (!hit) continue;
      const subd::LimitPoint at = s.limit->evaluate(hit->ptex);
      const Vec3 expected = scene->radiance(at.P, at.normal(), -r.direction);
      for (int c = 0; c < 3; ++c) EXPECT_FLOAT_EQ(image->at(x, y)[c], float(expected[c]));
      ++checked;
    }
  EXPECT_GT(checked, 30);
  // Deterministic: the same picture twice.
  auto again = scene->render(*cam);
  ASSERT_TRUE(again.has_value());
  EXPECT_EQ(again->pixels, image->pixels);
}

TEST(SyntheticScene, UniformCaptureCoversEveryChartWithTheScenesRadiance) {
  const test::SurfaceScene s("cube.obj");
  auto scene = SyntheticScene::create(*s.limit, *s.scene, metal());
  ASSERT_TRUE(scene.ok());
  capture::UniformOptions options;
  options.pointsPerSide = 3;
  options.directionFrequency = 2;
  auto samples = capture::captureUniform(*s.atlas, scene->uniformRadiance(), 7, options);
  ASSERT_TRUE(samples.ok()) << samples.error().message;
  const directions::IcosahedralBins bins(options.directionFrequency);
  std::vector<int> perChart(s.atlas->chartCount(), 0);
  for (const samples::Sample& sample : *samples) ++perChart[sample.chart];
  for (int c = 0; c < s.atlas->chartCount(); ++c) EXPECT_GT(perChart[c], 0) << "chart " << c;
  // Each sample is the scene's radiance at its point toward its direction.
  for (size_t i = 0; i < samples->size(); i += 97) {
    const samples::Sample& sample = (*samples)[i];
    const auto e = s.atlas->embed(int(sample.chart), Vec2(sample.s, sample.t));
    ASSERT_TRUE(e.has_value());
    // The direction exactly: the bin centre the stored (32-bit octahedral) one rounds.
    const Vec3 d = bins.centre(bins.nearest(directions::decodeOctahedral(sample.direction)));
    const Vec3 expected = scene->radiance(e->position, e->normal, d);
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(sample.rgb[c], expected[c], 1e-5 * (1 + expected[c]));
  }
}

TEST(SyntheticScene, SnapshotsOfItsImagesCarryTheRadiance) {
  const test::SurfaceScene s("cube.obj");
  auto scene = SyntheticScene::create(*s.limit, *s.scene, textured());
  ASSERT_TRUE(scene.ok());
  const auto cam =
      camera::Camera::lookAt(Vec3(-1.0, 1.2, 2.8), Vec3::Zero(), Vec3::UnitY(), 35, 40, 30);
  auto image = scene->render(*cam);
  ASSERT_TRUE(image.has_value());
  auto samples = capture::captureSnapshot(*s.atlas, *s.scene, *cam, *image, 1, "synthetic");
  ASSERT_TRUE(samples.ok()) << samples.error().message;
  // Textured is diffuse: each sample equals the scene's radiance at its own point (the image
  // stays float in memory, so nothing is rounded on the way).
  for (size_t i = 0; i < samples->size(); i += 13) {
    const samples::Sample& sample = (*samples)[i];
    const auto e = s.atlas->embed(int(sample.chart), Vec2(sample.s, sample.t));
    ASSERT_TRUE(e.has_value());
    const Vec3 expected = scene->radiance(e->position, e->normal, e->normal);
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(sample.rgb[c], expected[c], 1e-4);
  }
}

TEST(SyntheticScene, RefusesBadRoomsAndMaterials) {
  const test::SurfaceScene s = flatSquare();
  EnvironmentDescription room;
  Panel flat;
  flat.name = "sliver";
  flat.edgeV = flat.edgeU;  // zero area
  room.panels.push_back(flat);
  auto bad = SyntheticScene::create(*s.limit, *s.scene, plastic(), room);
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.error().message.find("'sliver'"), std::string::npos) << bad.error().message;
  EXPECT_NE(bad.error().message.find("zero area"), std::string::npos);

  EnvironmentDescription dark;
  dark.ambientIrradiance = -1;
  EXPECT_FALSE(SyntheticScene::create(*s.limit, *s.scene, plastic(), dark).ok());
  Material negative = plastic();
  negative.diffuse.x() = -0.1;
  auto m = SyntheticScene::create(*s.limit, *s.scene, negative, EnvironmentDescription{});
  ASSERT_FALSE(m.ok());
  EXPECT_NE(m.error().message.find("plastic"), std::string::npos);
  EXPECT_FALSE(materialByName("glass").ok());
  EXPECT_NE(materialByName("glass").error().message.find("plastic, metal or textured"),
            std::string::npos);
}

}  // namespace
}  // namespace aspect::scene
