// A wavelet representation's stored form. Its body is deflated, so that the fuzzer's bytes reach
// the body's reader (a mutation of deflated bytes almost always just fails zlib's checksum), the
// input is the body: the target deflates it behind the stored form's header, as serialize()
// does. A representation parse() accepts must decode, and its lookups read only its own tiles.

#include <zlib.h>

#include <memory>

#include "aspect/capture/snapshot.h"
#include "aspect/compress/wavelet_representation.h"
#include "aspect/raycast/ray_scene.h"
#include "aspect/util/check.h"
#include "fuzz_support.h"

namespace aspect::fuzz {
namespace {

void putVarint(std::string& out, uint64_t v) {
  while (v >= 0x80) {
    out.push_back(char(uint8_t(v) | 0x80));
    v >>= 7;
  }
  out.push_back(char(uint8_t(v)));
}

// The stored form around a body: "ASPW", version 1, the body's size, the body deflated.
std::string storedForm(std::string_view body) {
  std::string out("ASPW");
  putVarint(out, 1);
  putVarint(out, body.size());
  uLongf size = compressBound(uLong(body.size()));
  std::string deflated(size, '\0');
  ASPECT_CHECK(compress2(reinterpret_cast<Bytef*>(deflated.data()), &size,
                         reinterpret_cast<const Bytef*>(body.data()), uLong(body.size()),
                         1) == Z_OK);
  deflated.resize(size);
  return out + deflated;
}

// The body of a stored form serialize() wrote.
std::string bodyOf(const std::string& stored) {
  size_t at = 5;  // "ASPW", version 1
  uint64_t size = 0;
  for (int shift = 0;; shift += 7) {
    const uint8_t b = uint8_t(stored[at++]);
    size |= uint64_t(b & 0x7f) << shift;
    if (!(b & 0x80)) break;
  }
  std::string body(size, '\0');
  uLongf produced = uLongf(size);
  ASPECT_CHECK(uncompress(reinterpret_cast<Bytef*>(body.data()), &produced,
                          reinterpret_cast<const Bytef*>(stored.data() + at),
                          uLong(stored.size() - at)) == Z_OK);
  return body;
}

struct WaveletFixture {
  std::unique_ptr<subd::LimitSurface> surface;
  std::unique_ptr<manifold::Atlas> atlas;
  std::vector<std::string> bodies;

  WaveletFixture() {
    silenceLog();
    auto mesh = mesh::parseObj(std::string(kCubeObj), "cube.obj").value();
    surface = std::make_unique<subd::LimitSurface>(subd::LimitSurface::create(mesh).value());
    atlas = std::make_unique<manifold::Atlas>(manifold::Atlas::create(*surface));
    const auto scene = raycast::RayScene::create(raycast::Tessellation::build(*surface)).value();
    samples::SampleStore store(*atlas);
    const auto camera =
        camera::Camera::lookAt(Vec3(1.2, 1.6, 4.0), Vec3::Zero(), Vec3::UnitY(), 40.0, 48, 36);
    io::ImageRGBA image(48, 36);
    for (int y = 0; y < 36; ++y)
      for (int x = 0; x < 48; ++x) {
        float* p = image.at(x, y);
        p[0] = float(x) / 48, p[1] = float(y) / 36, p[2] = 0.5f, p[3] = 1.0f;
      }
    ASPECT_CHECK(store.setSource(
        1, capture::captureSnapshot(*atlas, scene, camera.value(), image, 1, "view").value()));
    const reconstruct::Reconstructor lwr(store);
    compress::BakeOptions options;
    options.layout.fixedCells = 3;
    options.layout.fixedDirections = 2;
    options.layout.pageSize = 24;  // several pages
    options.fitIterations = 2;
    const auto rep = compress::ImageRepresentation::bake(lwr, options);
    ASPECT_CHECK(rep.has_value());
    for (compress::Wavelet wavelet : {compress::Wavelet::Haar, compress::Wavelet::Cdf53}) {
      compress::WaveletOptions wo;
      wo.wavelet = wavelet;
      wo.step = 0.02;
      bodies.push_back(
          bodyOf(compress::WaveletRepresentation::compress(*rep, wo).value().serialize()));
    }
  }
};

const WaveletFixture& fixture() {
  static const WaveletFixture f;
  return f;
}

}  // namespace

std::vector<std::string> waveletFixtureSeeds() {
  return fixture().bodies;
}

bool waveletTarget(Bytes input) {
  const WaveletFixture& f = fixture();
  auto parsed =
      compress::WaveletRepresentation::parse(storedForm(asText(input)), *f.atlas, "fuzz.wavelet");
  if (!parsed) return refused(parsed.error(), "fuzz.wavelet");
  const compress::ImageRepresentation rep = parsed->decode();
  ASPECT_CHECK(rep.chartCount() == f.atlas->chartCount());
  for (int chart = 0; chart < rep.chartCount(); ++chart)
    if (rep.chart(chart).cells > 0)
      for (const Vec3& d : {Vec3(0, 0, 1), Vec3(0.6, 0.8, 0), Vec3(0, -1, 0)})
        if (auto c = rep.radianceInChart(chart, Vec2(0.5, 0.5), d))
          ASPECT_CHECK(c->allFinite() && c->minCoeff() >= 0.0);
  return true;
}

}  // namespace aspect::fuzz
