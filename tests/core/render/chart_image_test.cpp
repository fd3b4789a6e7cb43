#include "aspect/render/chart_image.h"

#include <gtest/gtest.h>

#include "aspect/io/image_metrics.h"
#include "test_meshes.h"

namespace aspect::render {
namespace {

struct CubeScene {
  CubeScene()
      : limit(std::move(subd::LimitSurface::create(test::loadExample("cube.obj"))).value()),
        atlas(manifold::Atlas::create(limit)),
        scene(std::move(raycast::RayScene::create(raycast::Tessellation::build(limit))).value()) {}
  subd::LimitSurface limit;
  manifold::Atlas atlas;
  raycast::RayScene scene;
};

TEST(ChartImage, CoversTheSurfaceAndShowsSeveralCharts) {
  CubeScene s;
  const camera::Camera cam = camera::framingCamera(s.scene.tessellation().bounds(), 96, 72);
  auto image = renderChartImage(s.atlas, s.scene, cam);
  ASSERT_TRUE(image.has_value());
  ASSERT_EQ(image->width, 96);
  int covered = 0, partial = 0;
  std::vector<Vec3> colours;
  for (int y = 0; y < image->height; ++y)
    for (int x = 0; x < image->width; ++x) {
      const float* p = image->at(x, y);
      if (p[3] > 0.999f)
        ++covered;
      else if (p[3] > 0.001f)
        ++partial;  // antialiased silhouette
      if (p[3] > 0.999f) colours.emplace_back(p[0], p[1], p[2]);
    }
  EXPECT_GT(covered, 96 * 72 / 10);  // a sphere framed with a margin in a 4:3 picture
  EXPECT_GT(partial, 20);
  EXPECT_EQ(image->at(0, 0)[3], 0.0f);  // the corner is background
  // Many distinct colours: charts and their blends, not one flat tint.
  std::sort(colours.begin(), colours.end(), [](const Vec3& a, const Vec3& b) {
    return std::lexicographical_compare(a.data(), a.data() + 3, b.data(), b.data() + 3);
  });
  int distinct = 0;
  for (size_t i = 1; i < colours.size(); ++i)
    distinct += (colours[i] - colours[i - 1]).norm() > 0.02;
  EXPECT_GT(distinct, 50);
}

TEST(ChartImage, NeighbouringChartsGetDifferentColours) {
  CubeScene s;
  const mesh::ControlMesh& m = s.limit.mesh();
  for (int e = 0; e < m.edgeCount(); ++e) {
    const Vec3 edge = chartColour(s.atlas, s.atlas.edgeChart(e));
    for (int k = 0; k < 2; ++k) {
      const Vec3 vertex = chartColour(s.atlas, s.atlas.vertexChart(m.edgeVertex(e, k)));
      EXPECT_GT((edge - vertex).norm(), 0.05);
    }
  }
}

TEST(ChartImage, CancellationStops) {
  CubeScene s;
  const camera::Camera cam = camera::framingCamera(s.scene.tessellation().bounds(), 200, 200);
  auto image = renderChartImage(s.atlas, s.scene, cam, {}, [](double) { return false; });
  EXPECT_FALSE(image.has_value());
}

// Geometry anywhere and at any scale: the cube moved far from the origin or scaled, seen by the
// camera moved and scaled with it, gives the picture of the cube at the origin.
TEST(ChartImage, TheCubeLooksTheSameAnywhereAndAtAnyScale) {
  auto picture = [](const test::Placement& placement) {
    auto limit = subd::LimitSurface::create(test::build(test::placed(test::cubeData(), placement)));
    EXPECT_TRUE(limit.ok());
    const manifold::Atlas atlas = manifold::Atlas::create(*limit);
    auto scene = raycast::RayScene::create(raycast::Tessellation::build(*limit));
    EXPECT_TRUE(scene.ok());
    const camera::Camera cam =
        camera::Camera::lookAt(placement.offset + placement.scale * Vec3(2.2, 1.6, 3.1),
                               placement.offset, Vec3::UnitY(), 40.0, 160, 120)
            .value();
    ChartImageOptions options;
    options.supersampling = 2;
    return renderChartImage(atlas, *scene, cam, options).value();
  };
  const io::ImageRGBA atOrigin = picture({});
  int covered = 0;  // (two empty pictures would compare equal)
  for (int y = 0; y < atOrigin.height; ++y)
    for (int x = 0; x < atOrigin.width; ++x) covered += atOrigin.at(x, y)[3] > 0.5f;
  ASSERT_GT(covered, atOrigin.width * atOrigin.height / 8);
  for (const test::Placement& placement : test::distantPlacements()) {
    const auto compared = io::compareImages(atOrigin, picture(placement));
    ASSERT_TRUE(compared.ok());
    EXPECT_GT(compared->psnr, 40.0) << placement.scale << " " << placement.offset.transpose();
  }
}

}  // namespace
}  // namespace aspect::render
