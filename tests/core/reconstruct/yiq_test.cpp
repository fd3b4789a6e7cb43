#include "aspect/reconstruct/yiq.h"

#include <gtest/gtest.h>

namespace aspect::reconstruct {
namespace {

TEST(Yiq, WhiteHasNoChromaAndUnitIntensity) {
  const Vec3 w = rgbToYiq(Vec3::Ones());
  EXPECT_NEAR(w.x(), 1.0, 1e-6);
  EXPECT_NEAR(w.y(), 0.0, 1e-5);
  EXPECT_NEAR(w.z(), 0.0, 1e-5);
}

TEST(Yiq, RoundTrips) {
  for (const Vec3& c :
       {Vec3(1, 0, 0), Vec3(0, 1, 0), Vec3(0, 0, 1), Vec3(0.2, 0.7, 0.4), Vec3(3.5, 0.1, 12.0)})
    EXPECT_NEAR((yiqToRgb(rgbToYiq(c)) - c).norm(), 0.0, 1e-12);
}

TEST(Yiq, IntensityIsRec601Luma) {
  EXPECT_NEAR(rgbToYiq(Vec3(1, 0, 0)).x(), 0.299, 1e-12);
  EXPECT_NEAR(rgbToYiq(Vec3(0, 1, 0)).x(), 0.587, 1e-12);
  EXPECT_NEAR(rgbToYiq(Vec3(0, 0, 1)).x(), 0.114, 1e-12);
}

}  // namespace
}  // namespace aspect::reconstruct
