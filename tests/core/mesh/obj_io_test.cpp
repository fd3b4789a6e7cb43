#include <gtest/gtest.h>

#include <cmath>
#include <fstream>

#include "aspect/mesh/control_mesh.h"
#include "test_meshes.h"

namespace aspect::mesh {
namespace {

namespace fs = std::filesystem;

std::string refusalOf(const std::string& asset) {
  fs::path path = test::assetPath("meshes/" + asset);
  EXPECT_TRUE(fs::exists(path)) << path;
  auto mesh = readObj(path);
  return mesh.ok() ? std::string("accepted") : mesh.error().message;
}

// Every refusal names the file and says what is wrong, with the line where there is one.
struct BadMesh {
  const char* file;
  const char* mentions;
};

class ObjRefusal : public ::testing::TestWithParam<BadMesh> {};

TEST_P(ObjRefusal, NamesFileAndProblem) {
  const BadMesh& bad = GetParam();
  std::string why = refusalOf(bad.file);
  EXPECT_NE(why.find(bad.file), std::string::npos) << why;
  EXPECT_NE(why.find(bad.mentions), std::string::npos) << why;
}

INSTANTIATE_TEST_SUITE_P(
    BadFiles, ObjRefusal,
    ::testing::Values(BadMesh{"empty.obj", "no faces"}, BadMesh{"only_vertices.obj", "no faces"},
                      BadMesh{"nan_coordinate.obj", "line 2: vertex 1 has a non-finite"},
                      BadMesh{"inf_coordinate.obj", "non-finite"},
                      BadMesh{"huge_coordinate.obj", "beyond 1e15"},
                      BadMesh{"index_out_of_range.obj", "refers to vertex 99"},
                      BadMesh{"zero_index.obj", "index 0"},
                      BadMesh{"two_vertex_face.obj", "needs at least 3"},
                      BadMesh{"repeated_vertex_face.obj", "twice"},
                      BadMesh{"nonmanifold_edge.obj", "non-manifold edge"},
                      BadMesh{"nonmanifold_vertex.obj", "non-manifold vertex"},
                      BadMesh{"inconsistent_orientation.obj", "inconsistent orientation"},
                      BadMesh{"garbage.obj", "binary file"}),
    [](const ::testing::TestParamInfo<BadMesh>& param) {
      std::string name = param.param.file;
      return name.substr(0, name.find('.'));
    });

TEST(ObjIo, RefusesMissingFileAndDirectory) {
  auto missing = readObj("/nonexistent/none.obj");
  ASSERT_FALSE(missing.ok());
  EXPECT_EQ(missing.error().message,
            "/nonexistent/none.obj: cannot open: No such file or directory");
  auto dir = readObj(test::assetPath("meshes"));
  ASSERT_FALSE(dir.ok());
  EXPECT_NE(dir.error().message.find("is a directory"), std::string::npos);
}

TEST(ObjIo, ReadsValidMeshesWithTags) {
  auto grid = readObj(test::assetPath("meshes/open_grid.obj"));
  ASSERT_TRUE(grid.ok()) << grid.error().message;
  EXPECT_EQ(grid->boundaryLoopCount(), 1);

  auto creased = readObj(test::assetPath("meshes/creased_cube.obj"));
  ASSERT_TRUE(creased.ok()) << creased.error().message;
  EXPECT_FALSE(creased->creases().empty());
  EXPECT_FALSE(creased->corners().empty());

  auto holed = readObj(test::assetPath("meshes/holed_cube.obj"));
  ASSERT_TRUE(holed.ok()) << holed.error().message;
  EXPECT_EQ(holed->holes().size(), 1u);

  auto mixed = readObj(test::assetPath("meshes/mixed_ngons.obj"));
  ASSERT_TRUE(mixed.ok()) << mixed.error().message;
  bool hasTriangle = false, hasPentagon = false;
  for (int f = 0; f < mixed->faceCount(); ++f) {
    hasTriangle |= mixed->faceSize(f) == 3;
    hasPentagon |= mixed->faceSize(f) == 5;
  }
  EXPECT_TRUE(hasTriangle);
  EXPECT_TRUE(hasPentagon);
}

TEST(ObjIo, ExamplesLoadWithExpectedTopology) {
  ControlMesh cube = test::loadExample("cube.obj");
  EXPECT_EQ(cube.vertexCount() + cube.edgeCount() + cube.faceCount(), 26);
  EXPECT_EQ(test::loadExample("torus.obj").genus(), 1);
  EXPECT_EQ(test::loadExample("genus2.obj").genus(), 2);
  ControlMesh fish = test::loadExample("fish.obj");
  EXPECT_EQ(fish.genus(), 0);
  EXPECT_EQ(fish.boundaryLoopCount(), 0);
  EXPECT_GE(fish.faceCount(), 200);
  EXPECT_FALSE(fish.extraordinaryVertices().empty());
}

TEST(ObjIo, WriteThenReadRoundTrips) {
  MeshData d = test::pyramidData();
  d.creases = {{0, 1, 3.5f}};
  d.corners = {{2, 10.0f}};
  d.holes = {1};
  ControlMesh m = test::build(d);
  fs::path path = fs::temp_directory_path() / "aspect_obj_roundtrip.obj";
  ASSERT_TRUE(writeObj(m, path).ok());
  auto back = readObj(path);
  ASSERT_TRUE(back.ok()) << back.error().message;
  EXPECT_EQ(back->positions(), m.positions());
  EXPECT_EQ(back->allFaceVertices(), m.allFaceVertices());
  EXPECT_EQ(back->faceSizes(), m.faceSizes());
  ASSERT_EQ(back->creases().size(), 1u);
  EXPECT_FLOAT_EQ(back->creases()[0].sharpness, 3.5f);
  ASSERT_EQ(back->corners().size(), 1u);
  EXPECT_EQ(back->holes(), std::vector<int>{1});
  fs::remove(path);
}

struct ObjText : ::testing::Test {
  fs::path path =
      fs::temp_directory_path() / ("aspect_obj_text_" + std::to_string(::getpid()) + ".obj");
  void TearDown() override { fs::remove(path); }
  Expected<ControlMesh> read(const std::string& text) {
    std::ofstream(path) << text;
    return readObj(path);
  }
  std::string refusal(const std::string& text) {
    auto m = read(text);
    return m.ok() ? "accepted" : m.error().message;
  }
};

const char* kCubeText =
    "v -1 -1 -1\nv 1 -1 -1\nv 1 1 -1\nv -1 1 -1\nv -1 -1 1\nv 1 -1 1\nv 1 1 1\nv -1 1 1\n"
    "g bottom\nf 1 4 3 2\ng top\nf 5 6 7 8\ng sides\nf 1 2 6 5\nf 2 3 7 6\nf 3 4 8 7\nf 4 1 5 8\n";

// tinyobjloader hands every group all the tags seen so far; each tag must count once.
TEST_F(ObjText, TagsCountOnceAcrossGroups) {
  auto m =
      read(std::string(kCubeText) + "t crease 2/1/0 0 1 3\nt hole 1/0/0 2\nt corner 1/1/0 4 2\n");
  ASSERT_TRUE(m.ok()) << m.error().message;
  EXPECT_EQ(m->creases().size(), 1u);
  EXPECT_EQ(m->holes(), std::vector<int>{2});
  EXPECT_EQ(m->corners().size(), 1u);
}

TEST_F(ObjText, MalformedTagsAreRefusedWithTheirLine) {
  EXPECT_NE(refusal(std::string(kCubeText) + "t hole 1/0/0 x\n")
                .find("line 18: tag \"hole\": \"x\" is not an index"),
            std::string::npos);
  EXPECT_NE(
      refusal(std::string(kCubeText) + "t crease 2/1/0 a 1 5\n").find("\"a\" is not an index"),
      std::string::npos);
  EXPECT_NE(refusal(std::string(kCubeText) + "t crease 2/1/0 0 1 sharp\n")
                .find("\"sharp\" is not a number"),
            std::string::npos);
  EXPECT_NE(refusal(std::string(kCubeText) + "t crease two\n")
                .find("is not an ints/floats/strings count"),
            std::string::npos);
  EXPECT_NE(refusal(std::string(kCubeText) + "t crease 1/1/0 0 5\n").find("needs pairs"),
            std::string::npos);
}

TEST_F(ObjText, HugeFacesAreRefusedNotTruncated) {
  std::string text;
  for (int i = 0; i < 300; ++i)
    text += "v " + std::to_string(std::cos(i * 0.02)) + " " + std::to_string(std::sin(i * 0.02)) +
            " 0\n";
  text += "f";
  for (int i = 1; i <= 300; ++i) text += " " + std::to_string(i);
  text += "\n";
  EXPECT_NE(refusal(text).find("line 301: face 1 has 300 vertices; at most 255 are supported"),
            std::string::npos)
      << refusal(text);
}

TEST_F(ObjText, UnderflowIsZeroAndVertexErrorsNameTheirLine) {
  auto m = read("v 1e-400 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n");
  ASSERT_TRUE(m.ok()) << m.error().message;
  EXPECT_EQ(m->position(0).x(), 0.0);
  EXPECT_EQ(refusal("v 0 0 0\nv 1 0 0\nv 0 1e300 0\nf 1 2 3\n"),
            path.string() + ": vertex 3 (line 3) has a coordinate beyond 1e15");
}

TEST(ObjIo, NegativeIndicesAreRelative) {
  fs::path path = fs::temp_directory_path() / "aspect_obj_relative.obj";
  {
    std::ofstream out(path);
    out << "v 0 0 0\nv 1 0 0\nv 0 1 0\nf -3 -2 -1\n";
  }
  auto m = readObj(path);
  ASSERT_TRUE(m.ok()) << m.error().message;
  EXPECT_EQ(m->faceCount(), 1);
  EXPECT_EQ(m->boundaryLoopCount(), 1);
  fs::remove(path);
}

}  // namespace
}  // namespace aspect::mesh
