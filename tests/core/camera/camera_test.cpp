#include "aspect/camera/camera.h"

#include <gtest/gtest.h>

#include <unistd.h>
#include <Eigen/Geometry>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <random>
#include <string>
#include <vector>

namespace aspect::camera {
namespace {

using nlohmann::json;

Camera perspective() {
  return Camera::lookAt({3, 2, 5}, {0.2, -0.1, 0.3}, {0, 1, 0}, 40, 640, 480).value();
}

Camera orthographic() {
  return Camera::orthographicLookAt({-2, 4, 1}, {0.5, 0, -0.5}, {0, 0, 1}, 3.5, 300, 200).value();
}

Camera general() {
  Mat3 K;
  K << 812.5, 1.5, 331.0, 0, 790.25, 245.5, 0, 0, 1;
  const Mat3 R = Eigen::AngleAxisd(0.7, Vec3(0.3, -1.0, 0.4).normalized()).toRotationMatrix();
  return Camera::fromKRt(K, R, Vec3(0.4, -0.2, 6.0), 640, 500).value();
}

// Every pixel-space point through which a camera's ray passes projects back onto it.
void expectRaysProjectBack(const Camera& camera, uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> px(0.0, camera.width()), py(0.0, camera.height()),
      depth(0.01, 50.0);
  for (int i = 0; i < 2000; ++i) {
    const double x = px(rng), y = py(rng);
    const CameraRay ray = camera.ray(x, y);
    ASSERT_NEAR(ray.direction.norm(), 1.0, 1e-12);
    const double k = depth(rng);
    double d = 0.0;
    const auto p = camera.project(ray.origin + k * ray.direction, &d);
    ASSERT_TRUE(p.has_value());
    EXPECT_NEAR(p->x(), x, 1e-9);
    EXPECT_NEAR(p->y(), y, 1e-9);
    EXPECT_GT(d, 0.0);
  }
}

TEST(Camera, PerspectiveRaysProjectBackToTheirPixel) {
  expectRaysProjectBack(perspective(), 1);
}
TEST(Camera, OrthographicRaysProjectBackToTheirPixel) {
  expectRaysProjectBack(orthographic(), 2);
}
TEST(Camera, KRtRaysProjectBackToTheirPixel) {
  expectRaysProjectBack(general(), 3);
}

TEST(Camera, RaysStartAtTheEyeOrOnTheViewPlane) {
  const Camera p = perspective();
  EXPECT_LT((p.ray(10.5, 20.5).origin - Vec3(3, 2, 5)).norm(), 1e-12);
  const Camera o = orthographic();
  for (double x : {0.5, 150.0, 299.5}) {
    const CameraRay r = o.ray(x, 17.25);
    EXPECT_LT((r.direction - o.forward()).norm(), 1e-15);
    EXPECT_NEAR((r.origin - o.position()).dot(o.forward()), 0.0, 1e-12);
  }
  // The orthographic view is height_world tall.
  EXPECT_NEAR((o.ray(10, 0).origin - o.ray(10, 200).origin).norm(), 3.5, 1e-12);
}

TEST(Camera, LookAtConventions) {
  const Vec3 eye(3, 2, 5), target(0.2, -0.1, 0.3);
  const Camera c = perspective();
  const auto centre = c.project(target);
  ASSERT_TRUE(centre.has_value());
  EXPECT_NEAR(centre->x(), 320.0, 1e-9);
  EXPECT_NEAR(centre->y(), 240.0, 1e-9);
  EXPECT_LT((c.position() - eye).norm(), 1e-12);
  EXPECT_LT((c.forward() - (target - eye).normalized()).norm(), 1e-12);
  // World up goes toward smaller y, and the right of the view toward larger x.
  const Vec3 right = (target - eye).cross(Vec3::UnitY()).normalized();
  const auto above = c.project(target + 0.1 * Vec3::UnitY());
  const auto toRight = c.project(target + 0.1 * right);
  ASSERT_TRUE(above && toRight);
  EXPECT_LT(above->y(), centre->y());
  EXPECT_NEAR(above->x(), centre->x(), 1e-6 * 320);
  EXPECT_GT(toRight->x(), centre->x());
  EXPECT_NEAR(toRight->y(), centre->y(), 1e-9);
  // Vertical field of view: the top and bottom image edges are 20 degrees off the axis.
  const CameraRay top = c.ray(320, 0), bottom = c.ray(320, 480);
  EXPECT_NEAR(std::acos(top.direction.dot(bottom.direction)) * 180 / kPi, 40.0, 1e-9);
  // Square pixels.
  EXPECT_EQ(c.K()(0, 0), c.K()(1, 1));
  // Right-handed camera frame: x right, y down, z forward.
  EXPECT_NEAR(c.cameraFromWorldRotation().determinant(), 1.0, 1e-12);
  const Camera o = orthographic();
  const auto oc = o.project(Vec3(0.5, 0, -0.5));
  ASSERT_TRUE(oc.has_value());
  EXPECT_NEAR(oc->x(), 150.0, 1e-9);
  EXPECT_NEAR(oc->y(), 100.0, 1e-9);
  EXPECT_LT(o.project(Vec3(0.5, 0, 1.5))->y(), 100.0);  // world up (+z) is toward smaller y
}

TEST(Camera, BehindTheCameraDoesNotProject) {
  const Camera c = perspective();
  EXPECT_FALSE(c.project(c.position() - c.forward()).has_value());
  EXPECT_FALSE(c.project(c.position()).has_value());
  double depth = 0;
  EXPECT_TRUE(c.project(c.position() + 2.5 * c.forward(), &depth).has_value());
  EXPECT_NEAR(depth, 2.5, 1e-12);
  const Camera o = orthographic();
  EXPECT_FALSE(o.project(o.position() - 0.1 * o.forward()).has_value());
  EXPECT_TRUE(o.project(o.position() + 0.1 * o.forward()).has_value());
}

TEST(Camera, TransformsAreInverse) {
  const Camera c = general();
  const Vec3 X(0.3, -1.2, 2.0);
  EXPECT_LT((c.worldFromCamera() * (c.cameraFromWorld() * X) - X).norm(), 1e-12);
  EXPECT_LT((c.cameraFromWorld() * c.position()).norm(), 1e-12);
  EXPECT_LT((c.cameraFromWorld().linear() * c.forward() - Vec3::UnitZ()).norm(), 1e-12);
}

TEST(Camera, ResizedScalesIntrinsics) {
  for (const Camera& c : {perspective(), orthographic(), general()}) {
    const Camera r = c.resized(c.width() * 2, c.height() / 2);
    EXPECT_EQ(r.width(), c.width() * 2);
    EXPECT_EQ(r.height(), c.height() / 2);
    const Vec3 X = c.position() + 3.0 * c.forward() + Vec3(0.1, 0.2, -0.1);
    const auto a = c.project(X), b = r.project(X);
    ASSERT_TRUE(a && b);
    EXPECT_NEAR(b->x(), a->x() * 2, 1e-9);
    EXPECT_NEAR(b->y(), a->y() * (double(c.height() / 2) / c.height()), 1e-9);
    expectRaysProjectBack(r, 4);
  }
}

void expectSameCamera(const Camera& a, const Camera& b) {
  EXPECT_EQ(a.width(), b.width());
  EXPECT_EQ(a.height(), b.height());
  EXPECT_EQ(a.orthographic(), b.orthographic());
  EXPECT_LT((a.K() - b.K()).cwiseAbs().maxCoeff(), 1e-9 * a.K().cwiseAbs().maxCoeff());
  EXPECT_LT((a.cameraFromWorldRotation() - b.cameraFromWorldRotation()).cwiseAbs().maxCoeff(),
            1e-12);
  EXPECT_LT((a.cameraFromWorldTranslation() - b.cameraFromWorldTranslation()).norm(), 1e-12);
  for (double px : {0.5, 100.25}) {
    const CameraRay ra = a.ray(px, 33.5), rb = b.ray(px, 33.5);
    EXPECT_LT((ra.origin - rb.origin).norm(), 1e-10);
    EXPECT_LT((ra.direction - rb.direction).norm(), 1e-12);
  }
}

TEST(Camera, JsonRoundTrip) {
  const Camera resizedOrtho = orthographic().resized(500, 200);  // non-square pixels
  for (const Camera& c :
       {perspective(), orthographic(), general(), resizedOrtho, perspective().resized(333, 111)}) {
    const json j = c.toJson();
    // Through text, as a file would go.
    auto back = Camera::fromJson(json::parse(j.dump()), "round.json");
    ASSERT_TRUE(back.ok()) << back.error().message << "\n" << j.dump();
    expectSameCamera(c, *back);
  }
  // Cameras made by lookAt are written in the readable form.
  const json j = perspective().toJson();
  EXPECT_TRUE(j.contains("eye") && j.contains("fov_y_deg"));
  EXPECT_NEAR(j["fov_y_deg"].get<double>(), 40.0, 1e-12);
  EXPECT_TRUE(general().toJson().contains("K"));
}

TEST(Camera, ParsesEveryForm) {
  auto a = Camera::fromJson(
      json::parse(R"({"width": 640, "height": 480, "eye": [3, 2, 5], "target": [0.2, -0.1, 0.3],
                      "up": [0, 1, 0], "fov_y_deg": 40})"),
      "a.json");
  ASSERT_TRUE(a.ok()) << a.error().message;
  expectSameCamera(*a, perspective());

  auto o = Camera::fromJson(
      json::parse(R"({"width": 300, "height": 200, "eye": [-2, 4, 1], "target": [0.5, 0, -0.5],
                      "up": [0, 0, 1], "orthographic": true, "height_world": 3.5})"),
      "o.json");
  ASSERT_TRUE(o.ok()) << o.error().message;
  expectSameCamera(*o, orthographic());

  const Camera g = general();
  json k = {{"width", 640}, {"height", 500}};
  for (int r = 0; r < 3; ++r) {
    k["K"].push_back({g.K()(r, 0), g.K()(r, 1), g.K()(r, 2)});
    const Mat3& R = g.cameraFromWorldRotation();
    k["R"].push_back({R(r, 0), R(r, 1), R(r, 2)});
    k["t"].push_back(g.cameraFromWorldTranslation()(r));
  }
  auto kc = Camera::fromJson(k, "k.json");
  ASSERT_TRUE(kc.ok()) << kc.error().message;
  expectSameCamera(*kc, g);
}

TEST(Camera, DecomposesP) {
  const Camera g = general();
  Mat34 Rt;
  Rt << g.cameraFromWorldRotation(), g.cameraFromWorldTranslation();
  const Mat34 P = g.K() * Rt;
  // P is homogeneous: any non-zero scale, including a negative one, is the same camera.
  for (double scale : {1.0, 0.001, -3.0}) {
    auto c = Camera::fromP(scale * P, 640, 500);
    ASSERT_TRUE(c.ok()) << c.error().message;
    expectSameCamera(*c, g);
  }
  json j = {{"width", 640}, {"height", 500}};
  for (int r = 0; r < 3; ++r) j["P"].push_back({P(r, 0), P(r, 1), P(r, 2), P(r, 3)});
  auto c = Camera::fromJson(json::parse(j.dump()), "p.json");
  ASSERT_TRUE(c.ok()) << c.error().message;
  expectSameCamera(*c, g);
  expectRaysProjectBack(*c, 5);

  Mat34 singular = P;
  singular.row(2) = singular.row(0);
  auto s = Camera::fromP(singular, 640, 500);
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.error().message.find("singular"), std::string::npos) << s.error().message;
}

TEST(Camera, FromKRtRefusesInvalidInput) {
  const Camera g = general();
  const Mat3 K = g.K(), R = g.cameraFromWorldRotation();
  const Vec3 t = g.cameraFromWorldTranslation();
  EXPECT_TRUE(Camera::fromKRt(K, R, t, 640, 500).ok());
  EXPECT_FALSE(Camera::fromKRt(K, -R, t, 640, 500).ok());        // det -1
  EXPECT_FALSE(Camera::fromKRt(K, 1.01 * R, t, 640, 500).ok());  // not orthonormal
  Mat3 lower = K;
  lower(1, 0) = 3;
  EXPECT_FALSE(Camera::fromKRt(lower, R, t, 640, 500).ok());
  Mat3 negative = K;
  negative(0, 0) = -800;
  EXPECT_FALSE(Camera::fromKRt(negative, R, t, 640, 500).ok());
  Mat3 nanK = K;
  nanK(0, 2) = std::nan("");
  EXPECT_FALSE(Camera::fromKRt(nanK, R, t, 640, 500).ok());
  EXPECT_FALSE(
      Camera::fromKRt(K, R, Vec3(0, std::numeric_limits<double>::infinity(), 0), 640, 500).ok());
  EXPECT_FALSE(Camera::fromKRt(K, R, t, 0, 500).ok());
  EXPECT_FALSE(Camera::fromKRt(K, R, t, 640, kMaxImageSize + 1).ok());
  // Slightly off rotations (as printed by other tools) are accepted and made exact.
  Mat3 noisy = R;
  noisy(0, 0) += 3e-7;
  auto c = Camera::fromKRt(K, noisy, t, 640, 500);
  ASSERT_TRUE(c.ok());
  const Mat3& exact = c->cameraFromWorldRotation();
  EXPECT_LT((exact * exact.transpose() - Mat3::Identity()).cwiseAbs().maxCoeff(), 1e-14);
}

TEST(Camera, LookAtRefusesDegenerateViews) {
  EXPECT_FALSE(Camera::lookAt({1, 1, 1}, {1, 1, 1}, {0, 1, 0}, 40, 64, 64).ok());
  EXPECT_FALSE(Camera::lookAt({0, 0, 0}, {0, 5, 0}, {0, 1, 0}, 40, 64, 64).ok());
  EXPECT_FALSE(Camera::lookAt({0, 0, 0}, {0, 5, 0}, {0, 0, 0}, 40, 64, 64).ok());
  EXPECT_FALSE(Camera::lookAt({0, 0, 5}, {0, 0, 0}, {0, 1, 0}, 0, 64, 64).ok());
  EXPECT_FALSE(Camera::lookAt({0, 0, 5}, {0, 0, 0}, {0, 1, 0}, 180, 64, 64).ok());
  EXPECT_FALSE(Camera::lookAt({0, 0, 5}, {0, 0, 0}, {0, 1, 0}, 40, -1, 64).ok());
  EXPECT_FALSE(Camera::lookAt({0, 0, std::nan("")}, {0, 0, 0}, {0, 1, 0}, 40, 64, 64).ok());
  EXPECT_FALSE(Camera::orthographicLookAt({0, 0, 5}, {0, 0, 0}, {0, 1, 0}, 0, 64, 64).ok());
  EXPECT_TRUE(Camera::lookAt({0, 0, 5}, {0, 0, 0}, {0, 1, 0}, 179, 64, 64).ok());
}

struct Refusal {
  const char* json;
  const char* field;  // must appear (quoted) in the message
};

TEST(Camera, JsonRefusesEveryMalformedField) {
  const std::string base = R"("width": 64, "height": 48, )";
  const std::string look = R"("eye": [0, 0, 5], "target": [0, 0, 0], "up": [0, 1, 0], )";
  const std::string krt =
      R"("K": [[100, 0, 32], [0, 100, 24], [0, 0, 1]], "R": [[1, 0, 0], [0, 1, 0], [0, 0, 1]], )";
  const std::vector<std::pair<std::string, std::string>> cases = {
      {base + look + R"("fov_y_deg": 0)", "fov_y_deg"},
      {base + look + R"("fov_y_deg": 180)", "fov_y_deg"},
      {base + look + R"("fov_y_deg": "40")", "fov_y_deg"},
      {base + look + R"("fov_y_deg": null)", "fov_y_deg"},
      {base + look.substr(0, look.size() - 2), "fov_y_deg"},  // missing
      {R"("height": 48, )" + look + R"("fov_y_deg": 40)", "width"},
      {R"("width": 0, "height": 48, )" + look + R"("fov_y_deg": 40)", "width"},
      {R"("width": 64.5, "height": 48, )" + look + R"("fov_y_deg": 40)", "width"},
      {R"("width": 64, "height": 16385, )" + look + R"("fov_y_deg": 40)", "height"},
      {R"("width": 64, "height": -3, )" + look + R"("fov_y_deg": 40)", "height"},
      {R"("width": 64, "height": "48", )" + look + R"("fov_y_deg": 40)", "height"},
      {base + R"("eye": [0, 0], "target": [0, 0, 0], "up": [0, 1, 0], "fov_y_deg": 40)", "eye"},
      {base + R"("eye": [0, 0, 0], "target": [0, 0, 0], "up": [0, 1, 0], "fov_y_deg": 40)",
       "target"},
      {base + R"("eye": [0, 0, 5], "target": [0, 0, 0], "up": [0, 0, 2], "fov_y_deg": 40)", "up"},
      {base + R"("eye": [0, 0, 5], "target": [0, 0, 0], "up": [0, 0, 0], "fov_y_deg": 40)", "up"},
      {base + R"("eye": [0, 0, 5], "target": [0, "a", 0], "up": [0, 1, 0], "fov_y_deg": 40)",
       "target"},
      {base + R"("eye": [0, 0, 5], "up": [0, 1, 0], "fov_y_deg": 40)", "target"},
      {base + look + R"("orthographic": true, "height_world": -1)", "height_world"},
      {base + look + R"("orthographic": true)", "height_world"},
      {base + look + R"("orthographic": true, "height_world": 2, "fov_y_deg": 40)", "fov_y_deg"},
      {base + look + R"("orthographic": "yes", "height_world": 2)", "orthographic"},
      {base + look + R"("fov_y_deg": 40, "height_world": 2)", "height_world"},
      {base + look + R"("fov_y_deg": 40, "fov": 40)", "fov"},
      {base + krt + R"("t": [0, 0, 5], "eye": [0, 0, 5])", "K"},
      {base + krt + R"("t": [0, 0])", "t"},
      {base + krt.substr(0, krt.find("\"R\"")) + R"("t": [0, 0, 5])", "R"},
      {base +
           R"("K": [[100, 0, 32], [0, 100, 24], [0, 0, 1]], "R": [[1, 0, 0], [0, 1, 0], [0, 0, -1]], "t": [0, 0, 5])",
       "R"},
      {base +
           R"("K": [[100, 0, 32], [0, 100, 24], [0, 0, 1]], "R": [[1, 0, 0], [0, 2, 0], [0, 0, 1]], "t": [0, 0, 5])",
       "R"},
      {base +
           R"("K": [[100, 0, 32], [5, 100, 24], [0, 0, 1]], "R": [[1, 0, 0], [0, 1, 0], [0, 0, 1]], "t": [0, 0, 5])",
       "K"},
      {base +
           R"("K": [[-100, 0, 32], [0, 100, 24], [0, 0, 1]], "R": [[1, 0, 0], [0, 1, 0], [0, 0, 1]], "t": [0, 0, 5])",
       "K"},
      {base +
           R"("K": [[100, 0, 32], [0, 100, 24]], "R": [[1, 0, 0], [0, 1, 0], [0, 0, 1]], "t": [0, 0, 5])",
       "K"},
      {base + R"("P": [[100, 0, 32, 0], [0, 100, 24, 0], [0, 0, 1]])", "P"},
      {base + R"("P": [[100, 0, 32, 0], [0, 100, 24, 0], [0, 0, 0, 1]])", "P"},
      {base + R"("P": [[100, 0, 32, 0], [0, 100, 24, 0], [0, 0, 1, 5]], "orthographic": true)",
       "orthographic"},
  };
  for (const auto& [body, field] : cases) {
    const std::string text = "{" + body + "}";
    auto c = Camera::fromJson(json::parse(text), "cam.json");
    ASSERT_FALSE(c.ok()) << "accepted: " << text;
    const std::string& m = c.error().message;
    EXPECT_EQ(m.rfind("cam.json: ", 0), 0u) << m;
    EXPECT_NE(m.find("\"" + field + "\""), std::string::npos) << "for " << text << ": " << m;
  }
  // Not an object, no form at all.
  EXPECT_FALSE(Camera::fromJson(json::array(), "cam.json").ok());
  auto none = Camera::fromJson(json::parse(R"({"width": 4, "height": 4})"), "cam.json");
  ASSERT_FALSE(none.ok());
  EXPECT_EQ(none.error().message.rfind("cam.json: ", 0), 0u);
  // A non-finite number built in code (JSON text cannot hold one).
  json j = json::parse("{" + base + look + R"("fov_y_deg": 40})");
  j["fov_y_deg"] = std::nan("");
  auto nanFov = Camera::fromJson(j, "cam.json");
  ASSERT_FALSE(nanFov.ok());
  EXPECT_EQ(nanFov.error().message,
            "cam.json: field \"fov_y_deg\" must be a number of degrees between 0.001 and 179");
}

// Cameras that used to pass validation and then abort inside Embree (a NaN or huge ray) or
// mislead: each is refused naming the field the user wrote and the limit.
TEST(Camera, RefusesCamerasWhoseRaysCannotBeTraced) {
  const std::string base = R"("width": 64, "height": 48, )";
  const std::string look = R"("target": [0, 0, 0], "up": [0, 1, 0], )";
  const std::string R = R"("R": [[1, 0, 0], [0, 1, 0], [0, 0, 1]], )";
  const std::vector<std::pair<std::string, std::string>> cases = {
      {R"("eye": [0, 0, 5], )" + look + R"("fov_y_deg": 1e-300)",
       "cam.json: field \"fov_y_deg\" must be between 0.001 and 179 degrees (got 1e-300)"},
      {R"("eye": [0, 0, 5], )" + look + R"("fov_y_deg": 5e-324)",
       "cam.json: field \"fov_y_deg\" must be between 0.001 and 179 degrees (got 4.941e-324)"},
      {R"("eye": [0, 0, 5], )" + look + R"("fov_y_deg": 179.5)",
       "cam.json: field \"fov_y_deg\" must be between 0.001 and 179 degrees (got 179.5)"},
      {R"("eye": [0, 0, 2e18], )" + look + R"("fov_y_deg": 40)",
       "cam.json: field \"eye\" must be within 1e16 of the origin (got a distance of 2e18)"},
      {R"("eye": [0, 0, 1e300], )" + look + R"("fov_y_deg": 40)",
       "cam.json: field \"eye\" must be within 1e16 of the origin (got a distance of 1e300)"},
      {R"("eye": [0, 0, 5], "target": [0, 0, -1e300], "up": [0, 1, 0], "fov_y_deg": 40)",
       "cam.json: field \"target\" must be within 1e16 of the origin (got a distance of "
       "1e300)"},
      {R"("eye": [0, 0, 5], )" + look + R"("orthographic": true, "height_world": 1e300)",
       "cam.json: field \"height_world\" must be between 1e-20 and 1e16 (got 1e300)"},
      {R"("eye": [0, 0, 5], )" + look + R"("orthographic": true, "height_world": 1e-300)",
       "cam.json: field \"height_world\" must be between 1e-20 and 1e16 (got 1e-300)"},
      {R"("eye": [0, 0, 5], )" + look + R"("orthographic": true, "height_world": 9e15)",
       "cam.json: field \"height_world\" must make the view between 1e-20 and 1e16 wide "
       "(height_world x width / height = 1.2e16)"},
      {R"("K": [[1e-300, 0, 32], [0, 1e-300, 24], [0, 0, 1]], )" + R + R"("t": [0, 0, 5])",
       "cam.json: field \"K\" must give a field of view between 0.001 and 179 degrees "
       "(K[0][0] = 1e-300 gives 180 across the width)"},
      {R"("K": [[100, 0, 32], [0, 1e300, 24], [0, 0, 1]], )" + R + R"("t": [0, 0, 5])",
       "cam.json: field \"K\" must give a field of view between 0.001 and 179 degrees "
       "(K[1][1] = 1e300 gives 2.75e-297 down the height)"},
      {R"("K": [[100, 0, 1e300], [0, 100, 24], [0, 0, 1]], )" + R + R"("t": [0, 0, 5])",
       "cam.json: field \"K\" must put the principal point within 100 image sizes of the "
       "image's centre (K[0][2] = 1e300 is 1.563e298 widths away)"},
      {R"("K": [[100, 1e300, 32], [0, 100, 24], [0, 0, 1]], )" + R + R"("t": [0, 0, 5])",
       "cam.json: field \"K\" must have a skew K[0][1] no larger than K[0][0] (K[0][1] = "
       "1e300, K[0][0] = 100)"},
      {R"("K": [[100, 0, 32], [0, 100, 24], [0, 0, 1]], )" + R + R"("t": [0, 0, 2e18])",
       "cam.json: field \"t\" puts the eye 2e18 from the origin; it must be within 1e16"},
      {R"("orthographic": true, "K": [[1e-300, 0, 32], [0, 1e-300, 24], [0, 0, 1]], )" + R +
           R"("t": [0, 0, 5])",
       "cam.json: field \"K\" must give an orthographic view between 1e-20 and 1e16 world "
       "units across (K[0][0] = 1e-300 gives 6.4e301 across the width)"},
      {R"("P": [[1e8, 0, 32, 0], [0, 1e8, 24, 0], [0, 0, 1, 5]])",
       "cam.json: field \"P\" must give a field of view between 0.001 and 179 degrees (its "
       "K[0][0] = 1e8 gives 3.667e-5 across the width)"},
      {R"("P": [[100, 0, 32, 0], [0, 100, 24, 0], [0, 0, 1, 2e18]])",
       "cam.json: field \"P\" puts the eye 2.154e18 from the origin; it must be within 1e16"},
  };
  for (const auto& [body, message] : cases) {
    const std::string text = "{" + base + body + "}";
    auto c = Camera::fromJson(json::parse(text), "cam.json");
    ASSERT_FALSE(c.ok()) << "accepted: " << text;
    EXPECT_EQ(c.error().message, message) << text;
  }
}

// Embree asserts that no ray origin or direction coordinate exceeds 1.844e18 (FLT_LARGE);
// cameras at every limit at once still stay inside, with finite unit directions.
TEST(Camera, CamerasAtTheLimitsMakeTraceableRays) {
  const double far = kMaxEyeDistance / std::sqrt(3.0) * (1 - 1e-12);
  const Vec3 eye(far, -far, far), target(-far, far, -far);
  std::vector<Camera> cameras;
  for (auto [w, h] : {std::pair{kMaxImageSize, 1}, {1, kMaxImageSize}, {640, 480}}) {
    for (double fov : {kMinFovDegrees, kMaxFovDegrees})
      cameras.push_back(Camera::lookAt(eye, target, Vec3::UnitY(), fov, w, h).value());
    const double tallest = kMaxViewSize * std::min(1.0, double(h) / w);
    for (double view : {kMinViewSize * std::max(1.0, double(h) / w), tallest})
      cameras.push_back(Camera::orthographicLookAt(eye, target, Vec3::UnitY(), view, w, h).value());
    const Mat3 R = Eigen::AngleAxisd(0.3, Vec3(1, 2, 3).normalized()).toRotationMatrix();
    const Vec3 t = -R * eye;
    const double offset = kMaxPrincipalPointOffset * (1 - 1e-9);
    // Widest field of view, principal point as far off as allowed, largest skew.
    const double fx = 0.5 * w / std::tan(0.5 * kMaxFovDegrees * kPi / 180) * (1 + 1e-9);
    const double fy = 0.5 * h / std::tan(0.5 * kMaxFovDegrees * kPi / 180) * (1 + 1e-9);
    Mat3 K;
    K << fx, fx, 0.5 * w - offset * w, 0, fy, 0.5 * h + offset * h, 0, 0, 1;
    cameras.push_back(Camera::fromKRt(K, R, t, w, h).value());
    // Orthographic: the largest view with its centre off by as much.
    const double largest = kMaxViewSize * (1 - 1e-9);
    auto ortho = Camera::fromJson(json{{"width", w},
                                       {"height", h},
                                       {"orthographic", true},
                                       {"K",
                                        {{w / largest, 0.0, 0.5 * w + offset * w},
                                         {0.0, h / largest, 0.5 * h - offset * h},
                                         {0.0, 0.0, 1.0}}},
                                       {"R",
                                        {{R(0, 0), R(0, 1), R(0, 2)},
                                         {R(1, 0), R(1, 1), R(1, 2)},
                                         {R(2, 0), R(2, 1), R(2, 2)}}},
                                       {"t", {t.x(), t.y(), t.z()}}},
                                  "ortho.json");
    ASSERT_TRUE(ortho.ok()) << ortho.error().message;
    cameras.push_back(*ortho);
  }
  constexpr float kEmbreeLargest = 1.844e18f;
  for (const Camera& c : cameras)
    for (double px : {0.0, 0.5 * c.width(), double(c.width())})
      for (double py : {0.0, 0.5 * c.height(), double(c.height())}) {
        const CameraRay r = c.ray(px, py);
        ASSERT_NEAR(r.direction.norm(), 1.0, 1e-12);
        for (int i = 0; i < 3; ++i) {
          const float o = float(r.origin[i]), d = float(r.direction[i]);
          ASSERT_TRUE(std::isfinite(o) && std::abs(o) <= kEmbreeLargest) << r.origin.transpose();
          ASSERT_TRUE(std::isfinite(d)) << r.direction.transpose();
        }
      }
}

TEST(Camera, LoadNamesTheFile) {
  const auto dir =
      std::filesystem::temp_directory_path() / ("aspect_camera_test_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const auto good = dir / "good.json", bad = dir / "bad.json";
  std::ofstream(good) << perspective().toJson().dump(2);
  std::ofstream(bad) << "{\"width\": 3,";
  auto c = Camera::load(good);
  ASSERT_TRUE(c.ok()) << c.error().message;
  expectSameCamera(*c, perspective());
  auto b = Camera::load(bad);
  ASSERT_FALSE(b.ok());
  EXPECT_EQ(b.error().message.rfind(bad.string() + ": ", 0), 0u) << b.error().message;
  const auto huge = dir / "huge.json";
  std::ofstream(huge) << R"({"width": 8, "height": 8, "eye": [0, 0, 1e999], "target": [0, 0, 0],
                             "up": [0, 1, 0], "fov_y_deg": 40})";
  auto h = Camera::load(huge);
  ASSERT_FALSE(h.ok());
  EXPECT_EQ(h.error().message.rfind(huge.string() + ": ", 0), 0u) << h.error().message;
  auto missing = Camera::load(dir / "missing.json");
  ASSERT_FALSE(missing.ok());
  EXPECT_NE(missing.error().message.find("missing.json"), std::string::npos);
  std::filesystem::remove_all(dir);
}

TEST(Camera, ParsesTextInMemoryLikeAFile) {
  auto c = Camera::parse(perspective().toJson().dump(), "memory");
  ASSERT_TRUE(c.ok()) << c.error().message;
  expectSameCamera(*c, perspective());
  auto b = Camera::parse("{\"width\": 3,", "memory");
  ASSERT_FALSE(b.ok());
  EXPECT_EQ(b.error().message.rfind("memory: invalid JSON: ", 0), 0u) << b.error().message;
  auto f = Camera::parse(R"({"width": 0})", "memory");
  ASSERT_FALSE(f.ok());
  EXPECT_EQ(f.error().message.rfind("memory: field \"width\"", 0), 0u) << f.error().message;
}

// /dev/zero used to be read without end; a camera file is small, so the limit is 1 MiB.
TEST(Camera, LoadRefusesDevicesAndFilesPastTheLimit) {
  auto zero = Camera::load("/dev/zero");
  ASSERT_FALSE(zero.ok());
  EXPECT_EQ(zero.error().message, "/dev/zero: is a device, not a camera file");
  const auto padded = std::filesystem::temp_directory_path() /
                      ("aspect_camera_padded_" + std::to_string(::getpid()) + ".json");
  std::ofstream(padded) << perspective().toJson().dump() << std::string(1 << 20, ' ');
  auto p = Camera::load(padded);
  std::filesystem::remove(padded);
  ASSERT_FALSE(p.ok());
  EXPECT_NE(p.error().message.find("too large"), std::string::npos) << p.error().message;
  EXPECT_NE(p.error().message.find("a camera file may have at most 1 MiB"), std::string::npos)
      << p.error().message;
}

TEST(Camera, FramingCameraSeesTheWholeBoundingSphere) {
  Bounds3 b;
  b.add({-1, -2, 0.5});
  b.add({3, 1, 2});
  for (auto [w, h] : {std::pair{512, 512}, {800, 300}, {200, 600}}) {
    const Camera c = framingCamera(b, w, h);
    EXPECT_EQ(c.width(), w);
    EXPECT_EQ(c.height(), h);
    const auto centre = c.project(b.center());
    ASSERT_TRUE(centre);
    EXPECT_NEAR(centre->x(), w / 2.0, 1e-9);
    EXPECT_NEAR(centre->y(), h / 2.0, 1e-9);
    // Above, in front and to the right of the centre.
    const Vec3 toEye = c.position() - b.center();
    EXPECT_GT(toEye.x(), 0);
    EXPECT_GT(toEye.y(), 0);
    EXPECT_GT(toEye.z(), 0);
    // Every point of the bounding sphere projects inside the image, with a margin, and fills it.
    const double r = 0.5 * b.diagonal();
    std::mt19937 rng(6);
    std::normal_distribution<double> n;
    double minX = w, maxX = 0, minY = h, maxY = 0;
    for (int i = 0; i < 20000; ++i) {
      const Vec3 p = b.center() + r * Vec3(n(rng), n(rng), n(rng)).normalized();
      const auto q = c.project(p);
      ASSERT_TRUE(q);
      minX = std::min(minX, q->x());
      maxX = std::max(maxX, q->x());
      minY = std::min(minY, q->y());
      maxY = std::max(maxY, q->y());
    }
    EXPECT_GT(minX, 0);
    EXPECT_LT(maxX, w);
    EXPECT_GT(minY, 0);
    EXPECT_LT(maxY, h);
    EXPECT_GT(std::max((maxX - minX) / w, (maxY - minY) / h), 0.7);
  }
  // An empty box still gives a usable camera.
  EXPECT_EQ(framingCamera(Bounds3{}, 64, 64).width(), 64);
}

// Any box a mesh can have (coordinates within 1e15) is framed: tiny, far from the origin, or
// both; the view used to be refused as "target" equal to "eye" and abort.
TEST(Camera, FramingCameraFramesTinyAndFarSurfaces) {
  auto box = [](const Vec3& centre, double size) {
    Bounds3 b;
    b.add(centre - Vec3::Constant(0.5 * size));
    b.add(centre + Vec3::Constant(0.5 * size));
    return b;
  };
  for (const Bounds3& b :
       {box(Vec3::Zero(), 2e-15), box(Vec3(1e14, 0, 0), 2), box(Vec3(1e14, 0, 0), 1e-3),
        box(Vec3(-1e15, 1e15, 1e15), 1e-9), box(Vec3::Zero(), 2e15), box(Vec3(3, 4, 5), 1e-300)}) {
    const Camera c = framingCamera(b, 80, 60);
    double depth = 0.0;
    const auto centre = c.project(b.center(), &depth);
    ASSERT_TRUE(centre) << b.center().transpose();
    EXPECT_GT(depth, 0.0);
    // Far from the origin, double rounding of the eye moves the picture by a few hundredths.
    EXPECT_NEAR(centre->x(), 40.0, 0.1) << b.center().transpose();
    EXPECT_NEAR(centre->y(), 30.0, 0.1) << b.center().transpose();
  }
}

}  // namespace
}  // namespace aspect::camera
