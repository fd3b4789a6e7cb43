#include "viewport/orbit_camera.h"

#include <gtest/gtest.h>

#include <cmath>

namespace aspect::editor {
namespace {

Bounds3 unitBox() {
  Bounds3 b;
  b.add(Vec3(-1, -1, -1));
  b.add(Vec3(1, 1, 1));
  return b;
}

TEST(OrbitCamera, FramingKeepsTheWholeModelInView) {
  OrbitCamera orbit;
  Bounds3 box = unitBox();
  box.min += Vec3(10, 0, 0);
  box.max += Vec3(10, 0, 0);
  orbit.frame(box);
  EXPECT_TRUE(orbit.pivot().isApprox(box.center()));
  const camera::Camera c = orbit.camera(800, 600);
  for (int corner = 0; corner < 8; ++corner) {
    const Vec3 p((corner & 1) ? box.max.x() : box.min.x(), (corner & 2) ? box.max.y() : box.min.y(),
                 (corner & 4) ? box.max.z() : box.min.z());
    const auto pixel = c.project(p);
    ASSERT_TRUE(pixel);
    EXPECT_GE(pixel->x(), 0.0);
    EXPECT_LE(pixel->x(), 800.0);
    EXPECT_GE(pixel->y(), 0.0);
    EXPECT_LE(pixel->y(), 600.0);
  }
}

TEST(OrbitCamera, OrbitTurnsAboutThePivotAndStopsShortOfThePoles) {
  OrbitCamera orbit;
  orbit.frame(unitBox());
  const double distance = (orbit.eye() - orbit.pivot()).norm();
  orbit.orbit(0.7, 0.2);
  EXPECT_NEAR((orbit.eye() - orbit.pivot()).norm(), distance, 1e-9);
  orbit.orbit(0.0, 10.0);
  EXPECT_LT(orbit.pitch(), 0.5 * kPi);
  EXPECT_GT(orbit.pitch(), 0.49 * kPi);
  // The camera still has a direction and an up: it looks at the pivot from above.
  const camera::Camera c = orbit.camera(640, 480);
  EXPECT_LT(c.forward().y(), -0.99);
  const auto centre = c.project(orbit.pivot());
  ASSERT_TRUE(centre);
  EXPECT_NEAR(centre->x(), 320.0, 1e-6);
  EXPECT_NEAR(centre->y(), 240.0, 1e-6);
}

TEST(OrbitCamera, PanMovesThePivotWithTheMouse) {
  OrbitCamera orbit;
  orbit.frame(unitBox());
  const Vec3 before = orbit.pivot();
  const camera::Camera c0 = orbit.camera(640, 480);
  orbit.pan(50.0, 20.0, 480);
  // The point that was under the pivot has moved right by 50 and down by 20 pixels on screen.
  const auto moved = orbit.camera(640, 480).project(before);
  ASSERT_TRUE(moved);
  EXPECT_NEAR(moved->x(), 320.0 + 50.0, 0.5);
  EXPECT_NEAR(moved->y(), 240.0 + 20.0, 0.5);
  EXPECT_TRUE(c0.forward().isApprox(orbit.camera(640, 480).forward()));
}

TEST(OrbitCamera, AxisViewsLookAlongTheAxes) {
  OrbitCamera orbit;
  const struct {
    Axis axis;
    Vec3 forward;
  } cases[] = {{Axis::Front, -Vec3::UnitZ()}, {Axis::Back, Vec3::UnitZ()},
               {Axis::Right, -Vec3::UnitX()}, {Axis::Left, Vec3::UnitX()},
               {Axis::Top, -Vec3::UnitY()},   {Axis::Bottom, Vec3::UnitY()}};
  for (const auto& c : cases) {
    orbit.lookAlong(c.axis, unitBox());
    EXPECT_GT(orbit.camera(640, 480).forward().dot(c.forward), 0.9999) << int(c.axis);
  }
}

TEST(OrbitCamera, ALockedViewIsShownExactlyFittedIntoTheViewport) {
  const camera::Camera view =
      camera::Camera::lookAt(Vec3(0.3, 4, 5), Vec3(0, 0.2, 0), Vec3(0, 0, -1), 44, 640, 480)
          .value();
  OrbitCamera orbit;
  orbit.lock(view, unitBox());
  EXPECT_TRUE(orbit.locked());
  // A wider viewport: the view's 640 x 480 picture scaled by 1.5 into 1200 x 720, centred.
  const camera::Camera shown = orbit.camera(1200, 720);
  for (const Vec3& p : {Vec3(0, 0, 0), Vec3(0.9, -0.4, 0.3), Vec3(-0.7, 0.8, -0.5)}) {
    const auto inView = view.project(p), onScreen = shown.project(p);
    ASSERT_TRUE(inView && onScreen);
    EXPECT_NEAR(onScreen->x(), 1.5 * inView->x() + (1200 - 960) / 2.0, 1e-6);
    EXPECT_NEAR(onScreen->y(), 1.5 * inView->y(), 1e-6);
  }
  // The first orbit keeps the eye and turns from the view's own direction.
  const Vec3 eye = orbit.eye();
  orbit.orbit(0.0, 0.0);
  EXPECT_FALSE(orbit.locked());
  EXPECT_TRUE(orbit.eye().isApprox(eye, 1e-9));
  EXPECT_GT(orbit.camera(640, 480).forward().dot(view.forward()), 0.99999);
}

TEST(OrbitCamera, AnimationEndsExactlyAtItsTarget) {
  OrbitCamera a, b;
  a.frame(unitBox());
  b.lookAlong(Axis::Right, unitBox());
  b.zoom(0.5);
  const OrbitCamera half = OrbitCamera::between(a, b, 0.5);
  EXPECT_GT(half.distance(), std::min(a.distance(), b.distance()) - 1e-12);
  EXPECT_LT(half.distance(), std::max(a.distance(), b.distance()) + 1e-12);
  const OrbitCamera end = OrbitCamera::between(a, b, 1.0);
  EXPECT_TRUE(end.eye().isApprox(b.eye()));
  // Yaw takes the short way round: from just below +pi to just above -pi is a small step.
  OrbitCamera c = a, d = a;
  c.orbit(kPi - 0.1 - c.yaw(), 0.0);
  d.orbit(-kPi + 0.1 - d.yaw(), 0.0);
  const OrbitCamera mid = OrbitCamera::between(c, d, 0.5);
  EXPECT_NEAR(std::abs(mid.yaw()), kPi, 1e-9);
}

// The zoom's limits follow the model's size: a model a nanometre or a million kilometres across
// can be seen from close up and from far away alike.
TEST(OrbitCamera, ZoomLimitsFollowTheModelsSize) {
  for (double size : {1e-9, 1.0, 1e9}) {
    const Bounds3 box{Vec3(-size, -size, -size), Vec3(size, size, size)};
    OrbitCamera orbit;
    orbit.frame(box);
    const double framed = orbit.distance();
    for (int i = 0; i < 200; ++i) orbit.zoom(0.5);
    EXPECT_LT(orbit.distance(), 0.01 * framed) << size;
    EXPECT_GT(orbit.distance(), 0.0) << size;
    EXPECT_GE(orbit.distance(), 1e-3 * size) << size;
    for (int i = 0; i < 400; ++i) orbit.zoom(2.0);
    EXPECT_GT(orbit.distance(), 1e4 * framed) << size;
    EXPECT_LE(orbit.distance(), 1e6 * 2.0 * size) << size;
  }
}

}  // namespace
}  // namespace aspect::editor
