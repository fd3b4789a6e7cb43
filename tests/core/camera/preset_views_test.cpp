#include "aspect/camera/preset_views.h"

#include <gtest/gtest.h>

#include "test_scene.h"

namespace aspect::camera {
namespace {

// On the fish, the presets are the report's nine drawings' cameras (examples/fish-views): the
// same directions and roll, the same centre, and fields of view that frame it alike.
TEST(PresetViews, OnTheFishTheyAreTheCamerasOfItsNineDrawings) {
  test::SurfaceScene fish("fish.obj");
  const auto& xyz = fish.scene->tessellation().vertices();
  const std::vector<PresetView> views =
      presetViews(xyz, fish.scene->tessellation().frame(), 640, 480);
  ASSERT_EQ(views.size(), 9u);
  for (size_t i = 0; i < views.size(); ++i) {
    const PresetView& view = views[i];
    EXPECT_EQ(view.name, presetViewNames()[i]);
    const Camera drawn =
        Camera::load(test::examplePath("fish-views") / (view.name + ".camera.json")).value();
    EXPECT_LT((view.camera.position() - drawn.position()).norm(), 0.1) << view.name;
    EXPECT_GT(view.camera.forward().dot(drawn.forward()), 0.99999) << view.name;
    // The same roll: the image's up agrees (rows of R are the camera's axes in world space).
    const Vec3 down = view.camera.cameraFromWorldRotation().row(1);
    const Vec3 drawnDown = drawn.cameraFromWorldRotation().row(1);
    EXPECT_GT(down.dot(drawnDown), 0.99999) << view.name;
    // Focal lengths within 2%: the drawings' fields of view were rounded up to 0.1 degree.
    EXPECT_NEAR(view.camera.K()(1, 1) / drawn.K()(1, 1), 1.0, 0.02) << view.name;
    EXPECT_EQ(view.camera.width(), 640);
    EXPECT_EQ(view.camera.height(), 480);
  }
}

// Any model is framed, wherever it lies: every point projects into the frame, and the widest
// spans 75% of it.
TEST(PresetViews, EveryPointOfAnyModelIsInFrameAndTheModelFillsThreeQuarters) {
  const std::vector<float> box = {10, 20, 30, 14, 20, 30, 10, 22, 30, 10, 20, 31,
                                  14, 22, 31, 14, 20, 31, 10, 22, 31, 14, 22, 30};
  LocalFrame frame;  // the points are box in this frame
  frame.origin = Vec3(1e9, -2e9, 5e8);
  frame.unit = 0.25;
  const std::vector<PresetView> views = presetViews(box, frame, 800, 600);
  ASSERT_EQ(views.size(), 9u);
  for (const PresetView& view : views) {
    double widest = 0.0;
    for (size_t i = 0; i < box.size(); i += 3) {
      auto p = view.camera.project(frame.toWorld(Vec3(box[i], box[i + 1], box[i + 2])));
      ASSERT_TRUE(p) << view.name;
      const double dx = std::abs(p->x() - 400.0) / 400.0, dy = std::abs(p->y() - 300.0) / 300.0;
      EXPECT_LE(dx, 0.75 + 1e-6) << view.name;
      EXPECT_LE(dy, 0.75 + 1e-6) << view.name;
      widest = std::max({widest, dx, dy});
    }
    EXPECT_NEAR(widest, 0.75, 1e-6) << view.name;
  }
  EXPECT_TRUE(presetViews({}, LocalFrame{}, 640, 480).empty());
}

}  // namespace
}  // namespace aspect::camera
