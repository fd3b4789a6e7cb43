#include "aspect/compress/image_representation_file.h"

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <fstream>
#include <random>

#include "aspect/capture/snapshot.h"
#include "test_scene.h"

namespace aspect::compress {
namespace {
namespace fs = std::filesystem;

io::ImageRGBA stripes(int w, int h) {
  io::ImageRGBA image(w, h);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      float* p = image.at(x, y);
      p[0] = (x / 4) % 2 ? 0.8f : 0.1f;
      p[1] = float(y) / h;
      p[2] = 0.4f;
      p[3] = 1.0f;
    }
  return image;
}

// One baked representation of the cube seen from two sides, shared by the tests.
struct Baked {
  test::SurfaceScene scene{"cube.obj"};
  samples::SampleStore store{*scene.atlas};
  std::optional<ImageRepresentation> rep;
  Baked() {
    const Bounds3 b = scene.scene->tessellation().bounds();
    int source = 1;
    for (const Vec3& dir : {Vec3(0.3, 0.4, 1.0), Vec3(-1.0, 0.2, -0.4)}) {
      const auto cam = camera::Camera::lookAt(b.center() + 1.5 * b.diagonal() * dir.normalized(),
                                              b.center(), Vec3::UnitY(), 40.0, 64, 48)
                           .value();
      auto captured = capture::captureSnapshot(*scene.atlas, *scene.scene, cam, stripes(64, 48),
                                               samples::SourceId(source), "view");
      EXPECT_TRUE(store.setSource(samples::SourceId(source++), captured.value()));
    }
    const reconstruct::Reconstructor lwr(store);
    BakeOptions options;
    options.layout.fixedCells = 5;
    options.layout.fixedDirections = 4;
    options.layout.pageSize = 60;  // several pages
    rep = ImageRepresentation::bake(lwr, options);
  }
};

Baked& baked() {
  static Baked b;
  return b;
}

fs::path freshDir(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / ("aspect-imagerep-" + name);
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

// The largest and the RMS difference between two representations' lookups over many random
// queries.
std::pair<double, double> differences(const ImageRepresentation& a, const ImageRepresentation& b) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const manifold::Atlas& atlas = a.atlas();
  double worst = 0.0, sum2 = 0.0;
  int count = 0;
  for (int i = 0; i < 4000; ++i) {
    const subd::PtexCoord p{
        int(unit(rng) * atlas.mesh().ptexFaceCount()) % atlas.mesh().ptexFaceCount(), unit(rng),
        unit(rng)};
    const auto e = atlas.surface().evaluate(p);
    Vec3 d = Vec3(unit(rng) - 0.5, unit(rng) - 0.5, unit(rng) - 0.5).normalized();
    if (d.dot(e.normal()) < 0) d = -d;
    const auto va = a.radiance(p, d), vb = b.radiance(p, d);
    EXPECT_EQ(va.has_value(), vb.has_value());
    if (!va || !vb) continue;
    worst = std::max(worst, (*va - *vb).cwiseAbs().maxCoeff());
    sum2 += (*va - *vb).squaredNorm() / 3.0;
    ++count;
  }
  EXPECT_GT(count, 1000);
  return {worst, std::sqrt(sum2 / std::max(count, 1))};
}

TEST(ImageRepresentationFile, RoundTripsInEveryFormat) {
  Baked& b = baked();
  ASSERT_TRUE(b.rep);
  ASSERT_GT(b.rep->pageCount(), 1);
  const fs::path dir = freshDir("roundtrip");
  struct Case {
    PixelFormat format;
    int quality;
    double largest, rms;  // tolerances of lookups in linear colour
  };
  // JPEG's 8 x 8 blocks straddle the 4 x 4 direction squares of neighbouring cells, so single
  // lookups can move far; on average they stay close.
  for (const Case& c :
       {Case{PixelFormat::Exr, 100, 2e-3, 1e-3}, Case{PixelFormat::Png, 100, 0.01, 4e-3},
        Case{PixelFormat::Jpeg, 95, 0.5, 0.03}}) {
    const fs::path layout = dir / (std::string("rep-") + extensionOf(c.format) + ".json");
    StoreOptions options;
    options.format = c.format;
    options.jpegQuality = c.quality;
    options.key = "samples-0123";
    ASSERT_TRUE(writeImageRepresentation(*b.rep, layout, options).ok());
    const auto info = readImageRepresentationInfo(layout);
    ASSERT_TRUE(info.ok()) << info.error().message;
    EXPECT_EQ(info->key, "samples-0123");
    EXPECT_EQ(info->format, c.format);
    EXPECT_EQ(int(info->pages.size()), b.rep->pageCount());
    auto back = readImageRepresentation(layout, *b.scene.atlas);
    ASSERT_TRUE(back.ok()) << back.error().message;
    for (int chart = 0; chart < b.rep->chartCount(); ++chart)
      EXPECT_EQ(back->emptyCells(chart), b.rep->emptyCells(chart));
    const auto [largest, rms] = differences(*b.rep, *back);
    EXPECT_LT(largest, c.largest) << extensionOf(c.format);
    EXPECT_LT(rms, c.rms) << extensionOf(c.format);
  }
}

TEST(ImageRepresentationFile, RefusesWhatItCannotTrust) {
  Baked& b = baked();
  ASSERT_TRUE(b.rep);
  const fs::path dir = freshDir("refusals");
  const fs::path layout = dir / "rep.json";
  ASSERT_TRUE(writeImageRepresentation(*b.rep, layout, {}).ok());
  const std::string good = [&] {
    std::ifstream in(layout);
    return std::string(std::istreambuf_iterator<char>(in), {});
  }();
  // Pages are named by their content's hash.
  const std::string pageName = nlohmann::json::parse(good)["pages"][0]["file"];
  EXPECT_TRUE(pageName.starts_with("rep-") && pageName.ends_with(".exr")) << pageName;
  auto writeLayout = [&](const std::string& text) {
    std::ofstream(layout, std::ios::trunc) << text;
  };
  auto refusal = [&]() {
    auto r = readImageRepresentation(layout, *b.scene.atlas);
    EXPECT_FALSE(r.ok());
    return r.ok() ? std::string() : r.error().message;
  };
  auto replaced = [&](const std::string& from, const std::string& to) {
    std::string s = good;
    const size_t at = s.find(from);
    EXPECT_NE(at, std::string::npos) << from;
    return s.replace(at, from.size(), to);
  };

  writeLayout("{");
  EXPECT_NE(refusal().find("malformed"), std::string::npos);
  writeLayout(R"({"format": "something else"})");
  EXPECT_NE(refusal().find("not an Aspect image representation"), std::string::npos);
  writeLayout(replaced(R"("version":1)", R"("version":2)"));
  EXPECT_NE(refusal().find("newer"), std::string::npos);
  writeLayout(replaced(R"("version":1)", R"("version":1,"extra":0)"));
  EXPECT_NE(refusal().find("unknown field"), std::string::npos);
  writeLayout(replaced(R"("charts":26)", R"("charts":25)"));
  EXPECT_NE(refusal().find("charts"), std::string::npos);
  writeLayout(replaced("\"file\":\"" + pageName, "\"file\":\"../" + pageName));
  EXPECT_NE(refusal().find("plain name"), std::string::npos);
  // Numbers of the wrong kind or out of range (the fuzzer's 1e56), which a plain conversion
  // would turn into undefined behaviour.
  writeLayout(replaced(R"("quality":100)", R"("quality":1e56)"));
  EXPECT_NE(refusal().find("\"quality\" must be an integer"), std::string::npos);
  writeLayout(replaced(R"("charts":26)", R"("charts":26.5)"));
  EXPECT_NE(refusal().find("\"charts\" must be an integer"), std::string::npos);
  const size_t firstTile = good.find(R"("tiles":[[)") + 10;
  writeLayout(std::string(good).replace(firstTile, good.find(',', firstTile) - firstTile, "1e56"));
  EXPECT_NE(refusal().find("a tile's cells must be an integer"), std::string::npos);
  writeLayout(replaced(R"("empty_cells":[])", R"("empty_cells":[[-1e300]])"));
  EXPECT_NE(refusal().find("\"empty_cells\" chart must be an integer"), std::string::npos);
  writeLayout(good);
  ASSERT_TRUE(readImageRepresentation(layout, *b.scene.atlas).ok());

  // Another mesh's atlas: the chart count differs.
  test::SurfaceScene torus("torus.obj");
  auto foreign = readImageRepresentation(layout, *torus.atlas);
  ASSERT_FALSE(foreign.ok());
  EXPECT_NE(foreign.error().message.find("charts"), std::string::npos);

  // A damaged page, then a truncated one, then a missing one.
  const fs::path page = dir / pageName;
  std::string bytes;
  {
    std::ifstream in(page, std::ios::binary);
    bytes.assign(std::istreambuf_iterator<char>(in), {});
  }
  std::string flipped = bytes;
  flipped[flipped.size() / 2] ^= 0x40;
  std::ofstream(page, std::ios::binary | std::ios::trunc) << flipped;
  EXPECT_NE(refusal().find("damaged"), std::string::npos);
  std::ofstream(page, std::ios::binary | std::ios::trunc) << bytes.substr(0, bytes.size() / 2);
  EXPECT_NE(refusal().find("damaged"), std::string::npos);
  fs::remove(page);
  EXPECT_NE(refusal().find("cannot open the file"), std::string::npos);

  StoreOptions badQuality;
  badQuality.format = PixelFormat::Jpeg;
  badQuality.jpegQuality = 101;
  const fs::path other = dir / "other.json";
  const Status s = writeImageRepresentation(*b.rep, other, badQuality);
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.error().message.find("quality"), std::string::npos);
  EXPECT_FALSE(fs::exists(other));
  for (const auto& e : fs::directory_iterator(dir))  // no page either
    EXPECT_FALSE(e.path().filename().string().starts_with("other")) << e.path();
}

}  // namespace
}  // namespace aspect::compress
