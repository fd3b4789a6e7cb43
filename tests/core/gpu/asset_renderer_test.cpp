#include "aspect/gpu/asset_renderer.h"

#include <gtest/gtest.h>

#include <filesystem>

#include "aspect/asset/gltf_export.h"
#include "aspect/capture/snapshot.h"
#include "aspect/compress/wavelet_representation.h"
#include "aspect/gpu/headless_context.h"
#include "aspect/io/image_metrics.h"
#include "aspect/render/reconstruction_render.h"
#include "aspect/subd/corner_coordinates.h"
#include "test_scene.h"

namespace aspect::gpu {
namespace {

namespace fs = std::filesystem;

HeadlessContext* context() {
  static auto made = HeadlessContext::create();
  return made ? made->get() : nullptr;
}

#define REQUIRE_GL()                        \
  do {                                      \
    if (!context())                         \
      GTEST_SKIP() << "no OpenGL context: " \
                   << "EGL surfaceless";    \
    ASSERT_TRUE(context()->makeCurrent());  \
  } while (0)

io::ImageRGBA patternImage(int w, int h, int seed) {
  io::ImageRGBA image(w, h);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      float* p = image.at(x, y);
      const double u = double(x) / w, v = double(y) / h;
      p[0] = float(0.5 + 0.4 * std::sin(11.0 * u + seed + 5.0 * v));
      p[1] = float(0.5 + 0.4 * std::sin(9.0 * v * (1 + 0.1 * seed)));
      p[2] = float(0.5 + 0.3 * std::sin(0.2 * (x + 2 * y) + seed));
      p[3] = 1.0f;
    }
  return image;
}

// The fish seen from three sides, baked at a fixed small layout, exported with PNG pages.
struct ExportedFish {
  test::SurfaceScene s{"fish.obj"};
  samples::SampleStore store{*s.atlas};
  std::optional<compress::ImageRepresentation> rep;
  fs::path path = fs::temp_directory_path() / "aspect-asset-renderer-fish.glb";
  ExportedFish() {
    for (int i = 0; i < 3; ++i) {
      const camera::Camera cam = orbitCamera(s, -60 + 60 * i, 15, 160, 120);
      auto captured = capture::captureSnapshot(*s.atlas, *s.scene, cam, patternImage(160, 120, i),
                                               samples::SourceId(i + 1), "view");
      EXPECT_TRUE(captured.ok());
      EXPECT_TRUE(store.setSource(samples::SourceId(i + 1), *captured));
    }
    const reconstruct::Reconstructor lwr(store);
    compress::BakeOptions options;
    options.layout.fixedCells = 16;  // cells past half float's range
    options.layout.pageSize = 1024;  // several pages, of different sizes
    rep = compress::ImageRepresentation::bake(lwr, options);
    EXPECT_GT(rep->pageCount(), 1);
    asset::ExportOptions exportOptions;
    exportOptions.format = asset::PageFormat::Png;
    const drawable::ChartMesh mesh = drawable::ChartMesh::buildForDisplay(*s.atlas);
    EXPECT_TRUE(asset::exportGltf(*rep, mesh, path, exportOptions).ok());
  }
};

ExportedFish& fish() {
  static ExportedFish exported;
  return exported;
}

// The asset's own shader draws what the CPU looks up in the representation it was exported from
// (PNG pages: 8-bit sRGB, within half a code of the pixels). Half float in the shader's tables
// (GLSL ES samplers default to lowp) measured 22.7 dB here at 16 cells a chart.
TEST(AssetRenderer, DrawsWhatTheImageRepresentationLooksUp) {
  REQUIRE_GL();
  ExportedFish& f = fish();
  auto imported = asset::importGltf(f.path);
  ASSERT_TRUE(imported.ok()) << imported.error().message;
  EXPECT_GT(imported->cellCount, 65504);  // past half float's range
  auto renderer = AssetRenderer::create(*imported);
  ASSERT_TRUE(renderer.ok()) << renderer.error().message;
  for (double azimuth : {-30.0, 30.0}) {
    const camera::Camera cam = orbitCamera(f.s, azimuth, 10, 480, 360);
    auto drawn = (*renderer)->render(cam, AssetLook::ViewDependent);
    ASSERT_TRUE(drawn.ok()) << drawn.error().message;
    auto cpu = render::renderRadiance(
        [&](const subd::PtexCoord& p, const Vec3& d) { return f.rep->radiance(p, d); }, *f.s.scene,
        cam);
    ASSERT_TRUE(cpu);
    io::CompareOptions compare;
    compare.silhouetteMargin = 1;
    auto psnr = io::compareImages(*drawn, *cpu, compare);
    ASSERT_TRUE(psnr.ok()) << psnr.error().message;
    EXPECT_GE(psnr->psnr, 45.0) << "azimuth " << azimuth;
  }
}

// With its pages as a wavelet the asset draws what the CPU looks up in the wavelet's decoded
// representation.
TEST(AssetRenderer, AWaveletAssetDrawsTheWaveletsRepresentation) {
  REQUIRE_GL();
  ExportedFish& f = fish();
  asset::ExportOptions options;
  options.representation = asset::AssetRepresentation::Wavelet;
  options.wavelet.step = 0.03;
  const fs::path path = fs::temp_directory_path() / "aspect-asset-renderer-fish-wavelet.glb";
  const drawable::ChartMesh mesh = drawable::ChartMesh::buildForDisplay(*f.s.atlas);
  ASSERT_TRUE(asset::exportGltf(*f.rep, mesh, path, options).ok());
  auto imported = asset::importGltf(path);
  ASSERT_TRUE(imported.ok()) << imported.error().message;
  auto renderer = AssetRenderer::create(*imported);
  ASSERT_TRUE(renderer.ok()) << renderer.error().message;
  const auto wavelet = compress::WaveletRepresentation::compress(*f.rep, options.wavelet);
  ASSERT_TRUE(wavelet.ok());
  const compress::ImageRepresentation decoded = wavelet->decode();
  const camera::Camera cam = orbitCamera(f.s, 20, 10, 480, 360);
  auto drawn = (*renderer)->render(cam, AssetLook::ViewDependent);
  ASSERT_TRUE(drawn.ok()) << drawn.error().message;
  auto cpu = render::renderRadiance(
      [&](const subd::PtexCoord& p, const Vec3& d) { return decoded.radiance(p, d); }, *f.s.scene,
      cam);
  ASSERT_TRUE(cpu);
  io::CompareOptions compare;
  compare.silhouetteMargin = 1;
  auto psnr = io::compareImages(*drawn, *cpu, compare);
  ASSERT_TRUE(psnr.ok()) << psnr.error().message;
  EXPECT_GE(psnr->psnr, 45.0);
  fs::remove(path);
}

// What a plain glTF viewer shows: the base colour texture, the hemisphere mean of the function,
// against that mean evaluated on the CPU at every pixel's surface point.
TEST(AssetRenderer, BaseColourIsTheHemisphereMean) {
  REQUIRE_GL();
  ExportedFish& f = fish();
  auto imported = asset::importGltf(f.path);
  ASSERT_TRUE(imported.ok()) << imported.error().message;
  auto renderer = AssetRenderer::create(*imported);
  ASSERT_TRUE(renderer.ok()) << renderer.error().message;
  const asset::HemisphereMean mean(*f.rep);
  const mesh::ControlMesh& control = f.s.atlas->mesh();
  for (double azimuth : {-30.0, 30.0}) {
    const camera::Camera cam = orbitCamera(f.s, azimuth, 10, 480, 360);
    auto drawn = (*renderer)->render(cam, AssetLook::BaseColour);
    ASSERT_TRUE(drawn.ok()) << drawn.error().message;
    auto cpu = render::renderRadiance(
        [&](const subd::PtexCoord& p, const Vec3&) {
          return mean.at(subd::cornerFromPtex(control, p));
        },
        *f.s.scene, cam);
    ASSERT_TRUE(cpu);
    io::CompareOptions compare;
    compare.silhouetteMargin = 1;
    auto psnr = io::compareImages(*drawn, *cpu, compare);
    ASSERT_TRUE(psnr.ok()) << psnr.error().message;
    EXPECT_GE(psnr->psnr, 35.0) << "azimuth " << azimuth;
    // And it is not the view-dependent picture: the views' patterns differ.
    auto viewDependent = (*renderer)->render(cam, AssetLook::ViewDependent);
    ASSERT_TRUE(viewDependent.ok());
    EXPECT_LT(io::compareImages(*drawn, *viewDependent, compare)->psnr, psnr->psnr - 5.0);
  }
}

}  // namespace
}  // namespace aspect::gpu
