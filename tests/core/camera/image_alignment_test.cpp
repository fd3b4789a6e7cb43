#include "aspect/camera/image_alignment.h"

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

namespace aspect::camera {
namespace {

Camera frontCamera() {
  return Camera::lookAt(Vec3(0.3, 0.2, 5), Vec3(0, 0, 0), Vec3::UnitY(), 40.0, 640, 480).value();
}

// Where a world point lands before and after, for the point the camera puts at `pixel`.
Vec2 movedPixel(const Camera& camera, const ImageAlignment& alignment, const Vec2& pixel) {
  const CameraRay ray = camera.ray(pixel.x(), pixel.y());
  const Vec3 world = ray.origin + 3.0 * ray.direction;
  const Camera moved = aligned(camera, alignment).value();
  return moved.project(world).value();
}

// Moving the image over the model by M, the image's pixel p lies over what the camera showed at
// M p: the new camera shows that surface point at p, so every surface point moves by M^-1.
TEST(ImageAlignment, ShiftScaleAndTurnMoveTheModelUnderTheImageTheOtherWay) {
  const Camera camera = frontCamera();
  const Vec2 centre(320, 240);
  ImageAlignment shift;
  shift.offset = Vec2(12, -7);
  EXPECT_LT((movedPixel(camera, shift, Vec2(100, 50)) - Vec2(88, 57)).norm(), 1e-6);

  ImageAlignment twice;  // the image twice as large: the model half as large under it
  twice.scale = 2.0;
  EXPECT_LT((movedPixel(camera, twice, Vec2(300, 250)) - Vec2(310, 245)).norm(), 1e-6);
  EXPECT_LT((movedPixel(camera, twice, centre) - centre).norm(), 1e-6);

  // The image a quarter turn counter-clockwise as seen: the model turns clockwise under it, so
  // right of the centre goes below it (y is down).
  ImageAlignment turn;
  turn.rotationDegrees = 90.0;
  EXPECT_LT((movedPixel(camera, turn, centre + Vec2(50, 0)) - (centre + Vec2(0, 50))).norm(), 1e-6);

  // All three at once, about the centre: M = shift after turn after scale, undone in reverse.
  ImageAlignment all;
  all.offset = Vec2(5, 6);
  all.scale = 0.5;
  all.rotationDegrees = 90.0;
  // (40, 0) - offset = (35, -6); turned back (clockwise as seen) (6, 35); scaled back (12, 70).
  EXPECT_LT((movedPixel(camera, all, centre + Vec2(40, 0)) - (centre + Vec2(12, 70))).norm(), 1e-6);
  // The image stays the camera's size and the eye stays where it was (the camera only turns
  // and zooms: a 2D motion of the picture is one of the camera's intrinsics and roll).
  const Camera moved = aligned(camera, all).value();
  EXPECT_EQ(moved.width(), 640);
  EXPECT_LT((moved.position() - camera.position()).norm(), 1e-9);
}

TEST(ImageAlignment, NoAlignmentKeepsTheCameraAndBadOnesAreRefused) {
  const Camera camera = frontCamera();
  const Camera same = aligned(camera, {}).value();
  EXPECT_EQ(same.toJson(), camera.toJson());
  ImageAlignment flat;
  flat.scale = 0.0;
  EXPECT_FALSE(aligned(camera, flat).ok());
  ImageAlignment nan;
  nan.offset = Vec2(NAN, 0);
  EXPECT_FALSE(aligned(camera, nan).ok());
  const Camera ortho =
      Camera::orthographicLookAt(Vec3(0, 0, 5), Vec3(0, 0, 0), Vec3::UnitY(), 3.0, 64, 48).value();
  ImageAlignment shift;
  shift.offset = Vec2(1, 0);
  auto refused = aligned(ortho, shift);
  ASSERT_FALSE(refused.ok());
  EXPECT_NE(refused.error().message.find("orthographic"), std::string::npos);
}

}  // namespace
}  // namespace aspect::camera
