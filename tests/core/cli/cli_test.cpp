// The command line as a user meets it: exit status, stdout, stderr and the files it writes.

#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "cli_run.h"
#include "test_meshes.h"

namespace {

namespace fs = std::filesystem;

using aspect::test::CliRun;

CliRun run(const std::string& args) {
  return aspect::test::runCli(args, aspect::test::cliErrFile("main"));
}

std::string example(const std::string& name) {
  return aspect::test::examplePath(name).string();
}
std::string asset(const std::string& name) {
  return aspect::test::assetPath(name).string();
}

struct Cli : ::testing::Test {
  fs::path dir = fs::temp_directory_path() / ("aspect_cli_" + std::to_string(::getpid()));
  void SetUp() override { fs::create_directories(dir); }
  void TearDown() override { fs::remove_all(dir); }
  std::string write(const std::string& name, const std::string& text) {
    std::ofstream(dir / name) << text;
    return (dir / name).string();
  }
};

TEST_F(Cli, InfoJsonHasChartCounts) {
  CliRun r = run("info " + example("cube.obj") + " --json");
  ASSERT_EQ(r.status, 0) << r.err;
  auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["charts"]["vertex"], 8);
  EXPECT_EQ(j["charts"]["edge"], 12);
  EXPECT_EQ(j["charts"]["face"], 6);
  EXPECT_EQ(j["charts"]["total"], 26);
  EXPECT_EQ(j["genus"], 0);
  EXPECT_EQ(j["boundaries"], 0);
  EXPECT_EQ(j["extraordinary_vertices"], 8);
  EXPECT_EQ(j["bounding_box"]["max"][0], 1.0);
}

TEST_F(Cli, InfoTextOnEveryExample) {
  for (const char* name : aspect::test::kClosedExamples) {
    CliRun r = run(std::string("info ") + example(name));
    EXPECT_EQ(r.status, 0) << name << ": " << r.err;
    EXPECT_NE(r.out.find("charts"), std::string::npos);
  }
  CliRun torus = run("info " + example("torus.obj") + " --json");
  EXPECT_EQ(nlohmann::json::parse(torus.out)["genus"], 1);
  CliRun genus2 = run("info " + example("genus2.obj") + " --json");
  EXPECT_EQ(nlohmann::json::parse(genus2.out)["genus"], 2);
}

// Bad input: exit status 2, one line on stderr naming the file and the problem, nothing else.
TEST_F(Cli, BadMeshesAreRefusedWithOneLine) {
  for (const char* bad :
       {"nonmanifold_edge.obj", "inconsistent_orientation.obj", "nan_coordinate.obj",
        "index_out_of_range.obj", "empty.obj", "garbage.obj", "valence2_dart.obj"}) {
    const std::string path = asset(std::string("meshes/") + bad);
    CliRun r = run("info " + path);
    EXPECT_EQ(r.status, 2) << bad;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    EXPECT_NE(r.err.find(path), std::string::npos) << r.err;
    EXPECT_TRUE(r.out.empty()) << r.out;
  }
  CliRun missing = run("info " + (dir / "missing.obj").string());
  EXPECT_EQ(missing.status, 2);
  EXPECT_NE(missing.err.find("missing.obj: cannot open"), std::string::npos) << missing.err;
}

// OpenSubdiv 3.5.0 crashed on this one (a valence-2 interior vertex next to a boundary and a
// crease), depending on the run.
TEST_F(Cli, InfoEvaluatesValence2VertexNextToBoundaryAndCrease) {
  for (int i = 0; i < 10; ++i) {
    CliRun r = run("info " + asset("meshes/valence2_boundary_crease.obj"));
    ASSERT_EQ(r.status, 0) << r.err;
    EXPECT_TRUE(r.err.empty()) << r.err;
  }
}

TEST_F(Cli, UsageErrorsExitWithTwo) {
  EXPECT_EQ(run("").status, 2);
  EXPECT_EQ(run("info").status, 2);
  EXPECT_EQ(run("frobnicate").status, 2);
  EXPECT_EQ(run("charts " + example("cube.obj")).status, 2);  // no -o
  EXPECT_EQ(run("info --help").status, 0);
}

TEST_F(Cli, ChartsWritesAPicture) {
  const fs::path out = dir / "charts.png";
  const std::string cam =
      write("cam.json",
            R"({"width": 160, "height": 120, "eye": [3, 2.5, 4], "target": [0, 0, 0],
                                    "up": [0, 1, 0], "fov_y_deg": 40})");
  CliRun r = run("charts " + example("cube.obj") + " --camera " + cam + " -o " + out.string());
  ASSERT_EQ(r.status, 0) << r.err;
  ASSERT_TRUE(fs::exists(out));
  EXPECT_GT(fs::file_size(out), 1000u);
  EXPECT_NE(r.out.find("26 charts"), std::string::npos) << r.out;
}

TEST_F(Cli, ChartsRefusesBadCamerasAndWritesNothing) {
  const fs::path out = dir / "never.png";
  const std::string mesh = example("cube.obj");
  const std::string badField = write("bad.json", R"({"width": 100, "height": 80, "eye": [3, 2, 4],
                                                     "target": [0, 0, 0], "up": [0, 1, 0], "fov_y_deg": -5})");
  const std::string notJson = write("broken.json", "{ this is not json");
  const std::string away = write("away.json", R"({"width": 100, "height": 80, "eye": [0, 0, 10],
                                                  "target": [0, 0, 20], "up": [0, 1, 0], "fov_y_deg": 40})");
  for (const std::string& cam : {badField, notJson, away, (dir / "none.json").string()}) {
    CliRun r = run("charts " + mesh + " --camera " + cam + " -o " + out.string());
    EXPECT_EQ(r.status, 2) << cam << ": " << r.out;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    EXPECT_NE(r.err.find(cam), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(out));
  }
  // An unwritable output is refused too, without leaving temporaries.
  CliRun r = run("charts " + mesh + " -o " + (dir / "no/such/dir/x.png").string());
  EXPECT_EQ(r.status, 2);
  EXPECT_EQ(std::distance(fs::directory_iterator(dir), fs::directory_iterator()),
            3);  // the cameras
}

TEST_F(Cli, PictureSizesOutOfRangeAreRefused) {
  const fs::path out = dir / "never.png";
  const std::string mesh = example("cube.obj");
  for (const char* size : {"--width 0", "--width 20000", "--height -3"}) {
    CliRun r = run("charts " + mesh + " " + std::string(size) + " -o " + out.string());
    EXPECT_EQ(r.status, 2) << size;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  }
  // A width that makes the other side, by the camera's aspect ratio, too large.
  const std::string wide = write("wide.json", R"({"width": 16000, "height": 4, "eye": [3, 2.5, 4],
                                                  "target": [0, 0, 0], "up": [0, 1, 0], "fov_y_deg": 40})");
  CliRun r = run("charts " + mesh + " --camera " + wide + " --height 8000 -o " + out.string());
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("--width/--height"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(out));
  // The largest picture a camera allows still renders (supersampling gives way).
  CliRun big = run("charts " + mesh + " --camera " + wide + " -o " + out.string());
  EXPECT_EQ(big.status, 0) << big.err;
}

TEST_F(Cli, BenchGeometryPrintsItsFigures) {
  const fs::path json = dir / "bench.json";
  CliRun r = run("bench geometry --quick --mesh " + example("cube.obj") + " -o " + json.string());
  ASSERT_EQ(r.status, 0) << r.err;
  auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["benchmark"], "geometry");
  EXPECT_TRUE(j["machine"].contains("cpu"));
  EXPECT_EQ(j["inputs"]["faces"], 6);
  for (const char* key : {"limit_evaluations_per_second", "rays_per_second_raw_embree",
                          "rays_per_second_to_charts", "cast_to_charts_vs_raw_embree"}) {
    ASSERT_TRUE(j["figures"].contains(key)) << key;
    EXPECT_GT(j["figures"][key].get<double>(), 0.0) << key;
  }
  EXPECT_NEAR(j["figures"]["cast_to_charts_vs_raw_embree"].get<double>(),
              j["figures"]["rays_per_second_to_charts"].get<double>() /
                  j["figures"]["rays_per_second_raw_embree"].get<double>(),
              1e-9);
  EXPECT_EQ(j["figures"]["atlas_20k"]["faces"], 20000);
  EXPECT_EQ(j["figures"]["atlas_20k"]["charts"], 80000);
  EXPECT_EQ(nlohmann::json::parse(std::ifstream(json)), j);
}

TEST_F(Cli, BenchReconstructPrintsItsFigures) {
  CliRun r = run("bench reconstruct --quick");
  ASSERT_EQ(r.status, 0) << r.err;
  auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["benchmark"], "reconstruct");
  EXPECT_EQ(j["inputs"]["imported_views"], 9);
  const auto& f = j["figures"];
  for (const char* key :
       {"capture_pixels_per_second_1_thread", "capture_pixels_per_second_2_threads",
        "raw_embree_rays_per_second_1_thread", "raw_embree_rays_per_second_2_threads",
        "bytes_per_sample", "render_512_seconds_k1", "render_512_seconds_k4",
        "lwr_vs_plain_lookup_time_k1", "replace_one_view_seconds"}) {
    ASSERT_TRUE(f.contains(key)) << key;
    EXPECT_GT(f[key].get<double>(), 0.0) << key;
  }
  for (const char* key : {"queries_per_second_k1", "queries_per_second_k4"}) {
    EXPECT_GT(f[key]["1_thread"].get<double>(), 0.0) << key;
    EXPECT_GT(f[key]["2_threads"].get<double>(), 0.0) << key;
  }
  EXPECT_LE(f["bytes_per_sample"].get<double>(), 32.0);
  EXPECT_EQ(f["query_holes"], 0);
  EXPECT_EQ(f["render_512_holes_k1"], 0);
}

}  // namespace
