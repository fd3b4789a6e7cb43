#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <fstream>

#include "aspect/mesh/control_mesh.h"
#include "aspect/util/log.h"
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
            "/nonexistent/none.obj: cannot open the file (No such file or directory)");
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

// The same reader for text already in memory (the fuzz target's way in), naming it as told.
TEST(ObjIo, ParsesTextInMemoryLikeAFile) {
  auto m = parseObj(kCubeText, "cube in memory");
  ASSERT_TRUE(m.ok()) << m.error().message;
  EXPECT_EQ(m->vertexCount(), 8);
  EXPECT_EQ(m->faceCount(), 6);
  EXPECT_EQ(m->sourceName(), "cube in memory");
  auto bad = parseObjData("v 1 2\n", "memory.obj");
  ASSERT_FALSE(bad.ok());
  EXPECT_EQ(bad.error().message, "memory.obj: line 1: vertex 1 has fewer than 3 coordinates");
}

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
  // Counts are held to the values the line has before anything is allocated for them: these
  // asked for 1.5 GB (the fuzz input tests/fuzz/regressions/obj/tag-count-asks-1.5gb) and 800 MB.
  EXPECT_EQ(refusal(std::string(kCubeText) + "t crease 2/133333333334/0 0 1 5\n"),
            path.string() +
                ": line 18: tag \"crease\": \"2/133333333334/0\" is not an ints/floats/strings "
                "count");
  EXPECT_EQ(refusal(std::string(kCubeText) + "t crease 2/100000000/0 0 1 5\n"),
            path.string() +
                ": line 18: tag \"crease\": \"2/100000000/0\" announces 100000002 values but the "
                "line has 3");
  EXPECT_NE(refusal(std::string(kCubeText) + "t corner 1/1/0 4\n").find("announces 2 values"),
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

// Collects the warnings logged while it lives.
struct CapturedWarnings {
  std::vector<std::string> lines;
  CapturedWarnings() {
    setLogSink([this](LogLevel level, std::string_view message) {
      if (level == LogLevel::Warning) lines.emplace_back(message);
    });
  }
  ~CapturedWarnings() { setLogSink(nullptr); }
  std::string all() const {
    std::string out;
    for (const std::string& l : lines) out += l + "\n";
    return out;
  }
};

const char* kQuadText = "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1 2 3 4\n";

// A byte-order mark used to hide the first vertex: faces then referred to the wrong ones.
TEST_F(ObjText, ByteOrderMarkIsSkipped) {
  auto m = read("\xEF\xBB\xBF" + std::string(kQuadText));
  ASSERT_TRUE(m.ok()) << m.error().message;
  EXPECT_EQ(m->vertexCount(), 4);
  EXPECT_EQ(m->position(0), Vec3(0, 0, 0));
  EXPECT_EQ(m->position(1), Vec3(1, 0, 0));
  auto file = readObjData(path);
  ASSERT_TRUE(file.ok());
  EXPECT_TRUE(file->byteOrderMark);
}

TEST_F(ObjText, LineEndingsMayBeCrOrCrLf) {
  std::string cr = kQuadText, crlf;
  std::replace(cr.begin(), cr.end(), '\n', '\r');
  for (char c : std::string(kQuadText)) crlf += c == '\n' ? std::string("\r\n") : std::string(1, c);
  for (const std::string& text : {cr, crlf}) {
    auto m = read(text);
    ASSERT_TRUE(m.ok()) << m.error().message;
    EXPECT_EQ(m->vertexCount(), 4);
    EXPECT_EQ(m->faceCount(), 1);
  }
  // Errors in a CR-only file name their line like any other.
  std::string bad = "v 0 0 0\rv 1 0 0\rv 1 1 0\rf 1 2 9\r";
  EXPECT_NE(refusal(bad).find("line 4: face 1 refers to vertex 9"), std::string::npos)
      << refusal(bad);
}

TEST_F(ObjText, UnknownStatementsAreWarnedAboutWithTheirLine) {
  CapturedWarnings warnings;
  auto m = read("# a comment\nV 9 9 9\n" + std::string(kQuadText) +
                "g group\ns off\nusemtl x\n\x01\x02garbage line\n");
  ASSERT_TRUE(m.ok()) << m.error().message;
  EXPECT_EQ(m->vertexCount(), 4);
  ASSERT_EQ(warnings.lines.size(), 2u) << warnings.all();
  EXPECT_EQ(warnings.lines[0],
            path.string() + ": line 2: \"V\" is not a statement Aspect reads; the line is ignored");
  EXPECT_EQ(warnings.lines[1], path.string() +
                                   ": line 11: \"??garbage\" is not a statement Aspect reads; "
                                   "the line is ignored");
}

TEST_F(ObjText, WarningsAreBoundedByACount) {
  CapturedWarnings warnings;
  std::string text = kQuadText;
  for (int i = 0; i < 1000; ++i) text += "junk\n";
  ASSERT_TRUE(read(text).ok());
  ASSERT_EQ(warnings.lines.size(), 6u) << warnings.all();
  EXPECT_NE(warnings.lines[0].find("line 6: \"junk\""), std::string::npos) << warnings.all();
  EXPECT_EQ(warnings.lines[5], path.string() +
                                   ": 995 more lines with statements Aspect does not read were "
                                   "ignored");
}

TEST_F(ObjText, UnusedVerticesAreWarnedAbout) {
  CapturedWarnings warnings;
  auto m = read(std::string(kQuadText) + "v 5 5 5\n");
  ASSERT_TRUE(m.ok()) << m.error().message;
  ASSERT_EQ(warnings.lines.size(), 1u) << warnings.all();
  EXPECT_EQ(warnings.lines[0], path.string() +
                                   ": line 6: vertex 5 is used by no face and is ignored (aspect "
                                   "repair drops it)");
}

TEST_F(ObjText, TextureAndNormalIndicesAreChecked) {
  const std::string head = "v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvn 0 0 1\n";
  EXPECT_EQ(refusal(head + "f 1/1 2/2 3/3\n"),
            path.string() +
                ": line 7: face 1 refers to texture coordinate 3 but only 2 texture "
                "coordinates precede it");
  EXPECT_EQ(refusal(head + "f 1//1 2//1 3//2\n"),
            path.string() + ": line 7: face 1 refers to normal 2 but only 1 normal precedes it");
  EXPECT_EQ(refusal(head + "f 1/1/1 2/0/1 3/2/1\n"),
            path.string() +
                ": line 7: face 1 uses texture coordinate index 0 (OBJ indices start "
                "at 1)");
  EXPECT_NE(refusal(head + "f 1/ 2/1 3/2\n").find("\"1/\" is not an index triple"),
            std::string::npos);
  EXPECT_NE(refusal(head + "f 1/1/1/1 2 3\n").find("\"1/1/1/1\" is not an index"),
            std::string::npos);
  auto good = read(head + "f 1/1/1 2/2/1 3/-1/-1\nf 3//1 2//1 4//1\n" + "v 1 1 0\n");
  EXPECT_FALSE(good.ok());  // vertex 4 is defined after the face that uses it
  auto fine = read(head + "f 1/1/1 2/2/1 3/-1/-1\n");
  EXPECT_TRUE(fine.ok()) << fine.error().message;
}

TEST(ObjIo, RefusesDevicesAndPipes) {
  auto zero = readObj("/dev/zero");
  ASSERT_FALSE(zero.ok());
  EXPECT_EQ(zero.error().message, "/dev/zero: is a device, not a mesh file");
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
