#include <gtest/gtest.h>

#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>

#include "aspect/raycast/tessellation.h"
#include "aspect/util/hash.h"
#include "test_meshes.h"

namespace aspect::raycast {
namespace {

namespace fs = std::filesystem;

struct TessellationFile : ::testing::Test {
  fs::path dir = fs::temp_directory_path() /
                 ("aspect-tessellation-file-" +
                  std::to_string(::testing::UnitTest::GetInstance()->random_seed()) + "-" +
                  ::testing::UnitTest::GetInstance()->current_test_info()->name());
  void SetUp() override {
    fs::remove_all(dir);
    fs::create_directories(dir);
  }
  void TearDown() override { fs::remove_all(dir); }

  static std::string bytesOf(const fs::path& p) {
    std::ifstream in(p, std::ios::binary);
    return {std::istreambuf_iterator<char>(in), {}};
  }
  static void writeBytes(const fs::path& p, const std::string& bytes) {
    std::ofstream(p, std::ios::binary) << bytes;
  }
  // The bytes with their trailing checksum made right again, as a careless writer would.
  static std::string resealed(std::string bytes) {
    const uint64_t sum = fnv1a(kFnvOffsetBasis, bytes.data(), bytes.size() - 8);
    std::memcpy(bytes.data() + bytes.size() - 8, &sum, 8);
    return bytes;
  }
};

subd::LimitSurface surfaceOf(mesh::MeshData data) {
  auto s = subd::LimitSurface::create(test::build(std::move(data)));
  EXPECT_TRUE(s.ok());
  return std::move(s).value();
}

TEST_F(TessellationFile, ReadsBackWhatWasWritten) {
  // The prism: n-gons (spokes, centres), characteristic-map warps and stitched faces.
  const auto prism = surfaceOf(test::pentagonalPrismData());
  const Tessellation t = Tessellation::build(prism);
  const uint64_t key = Tessellation::keyOf(prism);
  const fs::path path = dir / "prism.bin";
  ASSERT_TRUE(t.write(path, key).ok());
  auto back = Tessellation::read(path, prism, key);
  ASSERT_TRUE(back.ok()) << back.error().message;
  EXPECT_EQ(back->vertices(), t.vertices());
  EXPECT_EQ(back->triangles(), t.triangles());
  ASSERT_EQ(back->triangleCount(), t.triangleCount());
  for (int i = 0; i < t.triangleCount(); ++i) {
    const TriangleParam &a = t.param(i), &b = back->param(i);
    EXPECT_EQ(a.ptexFace, b.ptexFace);
    EXPECT_EQ(a.warpCorner, b.warpCorner);
    EXPECT_EQ(a.warpP, b.warpP);
    EXPECT_EQ(a.warpQ, b.warpQ);
    for (int k = 0; k < 3; ++k) {
      EXPECT_EQ(a.u[k], b.u[k]);
      EXPECT_EQ(a.v[k], b.v[k]);
    }
  }
  EXPECT_EQ(back->segmentsPerEdge(), t.segmentsPerEdge());
  for (int e = 0; e < prism.mesh().edgeCount(); ++e)
    EXPECT_EQ(back->segmentsOnEdge(e), t.segmentsOnEdge(e));
  EXPECT_EQ(back->tolerance(), t.tolerance());
  EXPECT_EQ(back->frame().origin, t.frame().origin);
  EXPECT_EQ(back->frame().unit, t.frame().unit);
  EXPECT_EQ(back->bounds().min, t.bounds().min);
  EXPECT_EQ(back->bounds().max, t.bounds().max);
  // The same tessellation writes the same bytes (no padding or stale memory in the file).
  const fs::path again = dir / "again.bin";
  ASSERT_TRUE(back->write(again, key).ok());
  EXPECT_EQ(bytesOf(again), bytesOf(path));
  // Nothing but the two files is left behind.
  int files = 0;
  for ([[maybe_unused]] const auto& entry : fs::directory_iterator(dir)) ++files;
  EXPECT_EQ(files, 2);
}

TEST_F(TessellationFile, TheKeyFollowsTheMeshAndTheOptions) {
  const auto cube = surfaceOf(test::cubeData());
  const uint64_t key = Tessellation::keyOf(cube);
  EXPECT_EQ(Tessellation::keyOf(surfaceOf(test::cubeData())), key);
  mesh::MeshData moved = test::cubeData();
  moved.positions[0].x() += 1e-9;
  EXPECT_NE(Tessellation::keyOf(surfaceOf(moved)), key);
  mesh::MeshData holed = test::cubeData();
  holed.holes = {1};
  EXPECT_NE(Tessellation::keyOf(surfaceOf(holed)), key);
  mesh::MeshData creased = test::cubeData();
  creased.creases = {{0, 1, 2.0f}};
  EXPECT_NE(Tessellation::keyOf(surfaceOf(creased)), key);
  TessellationOptions finer;
  finer.relativeTolerance = 1e-4;
  EXPECT_NE(Tessellation::keyOf(cube, finer), key);
  subd::LimitSurfaceOptions coarse;
  coarse.approxLevelSmooth = coarse.approxLevelSharp = 4;
  auto other = subd::LimitSurface::create(test::build(test::cubeData()), coarse);
  ASSERT_TRUE(other.ok());
  EXPECT_NE(Tessellation::keyOf(*other), key);
}

TEST_F(TessellationFile, StaleAndDamagedFilesAreRefusedByName) {
  const auto cube = surfaceOf(test::cubeData());
  const Tessellation t = Tessellation::build(cube);
  const uint64_t key = Tessellation::keyOf(cube);
  const fs::path path = dir / "cube.bin";
  ASSERT_TRUE(t.write(path, key).ok());
  const std::string good = bytesOf(path);
  auto refusal = [&](const std::string& bytes, uint64_t readKey = 0) {
    writeBytes(path, bytes);
    auto r = Tessellation::read(path, cube, readKey ? readKey : key);
    return r.ok() ? std::string("accepted") : r.error().message;
  };
  auto says = [&](const std::string& message, const std::string& what) {
    EXPECT_NE(message.find(path.string()), std::string::npos) << message;
    EXPECT_NE(message.find(what), std::string::npos) << message;
  };
  says(refusal(good, key + 1), "stale");
  // For another mesh with the same key (impossible unless the hash collides): its counts differ.
  const auto prism = surfaceOf(test::pentagonalPrismData());
  {
    writeBytes(path, good);
    auto r = Tessellation::read(path, prism, key);
    ASSERT_FALSE(r.ok());
    says(r.error().message, "damaged");
  }
  std::string flipped = good;
  flipped[good.size() / 2] ^= 0x10;
  says(refusal(flipped), "checksum mismatch");
  says(refusal(good.substr(0, good.size() - 100)), "damaged");
  says(refusal(good + "extra"), "damaged");
  says(refusal("not a tessellation at all"), "not a tessellation file");
  says(refusal(""), "not a tessellation file");
  // Contents that would make ray casting read out of bounds, with a checksum that matches.
  constexpr size_t kHeader = 144;
  const size_t V = size_t(t.vertexCount());
  std::string badIndex = good;
  const uint32_t past = uint32_t(V);
  std::memcpy(badIndex.data() + kHeader + (3 * V + 4) * 4, &past, 4);
  says(refusal(resealed(badIndex)), "past the vertices");
  std::string badFace = good;
  const int32_t face = 99;
  const size_t params = kHeader + (3 * V + 4) * 4 + 3 * size_t(t.triangleCount()) * 4;
  std::memcpy(badFace.data() + params, &face, 4);
  says(refusal(resealed(badFace)), "outside the mesh's faces");
  std::string badUv = good;
  const float nan = std::numeric_limits<float>::quiet_NaN();
  std::memcpy(badUv.data() + params + 4, &nan, 4);
  says(refusal(resealed(badUv)), "outside the mesh's faces");
  // A missing file is named too.
  fs::remove(path);
  auto missing = Tessellation::read(path, cube, key);
  ASSERT_FALSE(missing.ok());
  EXPECT_NE(missing.error().message.find(path.string()), std::string::npos);
}

}  // namespace
}  // namespace aspect::raycast
