// The command line as a user meets it: exit status, stdout, stderr and the files it writes.

#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>
#include <string>
#include <utility>
#include <vector>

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

// Endless inputs are refused at once, with the reason, instead of read without bound.
TEST_F(Cli, DevicesAreRefusedAsInputs) {
  CliRun info = run("info /dev/zero");
  EXPECT_EQ(info.status, 2);
  EXPECT_EQ(info.err, "aspect: /dev/zero: is a device, not a mesh file\n");
  CliRun made = run("new --mesh /dev/zero -o " + (dir / "p.aspect").string());
  EXPECT_EQ(made.status, 2);
  EXPECT_EQ(made.err, "aspect: /dev/zero: is a device, not a mesh file\n");
  EXPECT_FALSE(fs::exists(dir / "p.aspect"));
  CliRun charts =
      run("charts " + example("cube.obj") + " --camera /dev/zero -o " + (dir / "c.png").string());
  EXPECT_EQ(charts.status, 2);
  EXPECT_EQ(charts.err, "aspect: /dev/zero: is a device, not a camera file\n");
}

// Warnings go to stderr with the file and line and leave the exit status alone.
TEST_F(Cli, InfoWarnsAboutUnknownStatementsAndUnusedVertices) {
  const std::string mesh =
      write("odd.obj", "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nV 2 2 2\nv 9 9 9\nf 1 2 3 4\n");
  CliRun r = run("info " + mesh + " --json");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(r.err, "aspect: warning: " + mesh +
                       ": line 5: \"V\" is not a statement Aspect reads; the line is ignored\n"
                       "aspect: warning: " +
                       mesh +
                       ": line 6: vertex 5 is used by no face and is ignored (aspect repair drops "
                       "it)\n");
  auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["vertices"], 4);
  EXPECT_EQ(j["unused_vertices"], 1);
  EXPECT_EQ(j["charts"]["vertex"], 4);
}

TEST_F(Cli, NonManifoldRefusalsPointToRepair) {
  for (const char* bad : {"nonmanifold_edge.obj", "nonmanifold_vertex.obj"}) {
    CliRun r = run("info " + asset(std::string("meshes/") + bad));
    EXPECT_EQ(r.status, 2) << bad;
    EXPECT_NE(r.err.find("aspect repair splits it"), std::string::npos) << r.err;
  }
}

TEST_F(Cli, RepairMakesANonManifoldMeshUsable) {
  const fs::path out = dir / "fixed.obj";
  const std::string in = asset("meshes/nonmanifold_vertex.obj");
  CliRun r = run("repair " + in + " -o " + out.string());
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(r.out, out.string() + ": written from " + in +
                       " (10 vertices, 10 faces)\n"
                       "  split 1 non-manifold vertex into 2, one per fan of faces\n");
  CliRun info = run("info " + out.string() + " --json");
  ASSERT_EQ(info.status, 0) << info.err;
  auto j = nlohmann::json::parse(info.out);
  EXPECT_EQ(j["components"], 2);
  EXPECT_EQ(j["boundaries"], 0);
  // Repairing the repaired mesh finds nothing to do.
  CliRun again = run("repair " + out.string() + " -o " + (dir / "again.obj").string());
  ASSERT_EQ(again.status, 0) << again.err;
  EXPECT_NE(again.out.find("  nothing to repair\n"), std::string::npos) << again.out;
}

TEST_F(Cli, RepairReportsEveryChange) {
  // A byte-order mark, a duplicate of vertex 1 used by the second quad, an unused vertex,
  // texture coordinates and an unknown statement.
  const std::string in = write("messy.obj",
                               "\xEF\xBB\xBFv 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 2 0 0\nv 2 1 0\n"
                               "v 1 0 0\nv 7 7 7\nvt 0 0\nfoo bar\nf 1/1 2/1 3/1 4/1\nf 7 5 6 3\n");
  const fs::path out = dir / "clean.obj";
  CliRun r = run("repair " + in + " -o " + out.string());
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(r.out, out.string() + ": written from " + in +
                       " (6 vertices, 2 faces)\n"
                       "  stripped a UTF-8 byte-order mark\n"
                       "  welded 1 duplicate vertex (exactly the same position)\n"
                       "  dropped 1 unused vertex\n"
                       "  dropped 1 texture coordinate and 0 normals (Aspect does not use them)\n"
                       "  dropped 1 line with statements Aspect does not read\n");
  CliRun info = run("info " + out.string() + " --json");
  ASSERT_EQ(info.status, 0) << info.err;
  EXPECT_TRUE(info.err.empty()) << info.err;
  auto j = nlohmann::json::parse(info.out);
  EXPECT_EQ(j["vertices"], 6);
  EXPECT_EQ(j["edges"], 7);
  EXPECT_EQ(j["boundaries"], 1);
}

// A mesh repair cannot fix is refused with the reason, and nothing is written.
TEST_F(Cli, RepairRefusesWhatItCannotFixAndWritesNothing) {
  const fs::path out = dir / "out.obj";
  const std::string in = asset("meshes/inconsistent_orientation.obj");
  CliRun r = run("repair " + in + " -o " + out.string());
  EXPECT_EQ(r.status, 2);
  EXPECT_EQ(r.err.rfind("aspect: " + in + ": cannot be repaired: face ", 0), 0u) << r.err;
  EXPECT_NE(r.err.find("inconsistent orientation"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(out));
  CliRun missingFolder = run("repair " + asset("meshes/nonmanifold_edge.obj") + " -o " +
                             (dir / "no" / "such" / "out.obj").string());
  EXPECT_EQ(missingFolder.status, 2);
  EXPECT_EQ(std::distance(fs::directory_iterator(dir), fs::directory_iterator()), 0);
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

// The unit cube of examples/cube.obj scaled by `scale` and moved by `offsetX`.
std::string movedCube(double scale, double offsetX) {
  std::ifstream in(example("cube.obj"));
  std::string line, out;
  while (std::getline(in, line)) {
    double x, y, z;
    if (line.rfind("v ", 0) == 0 && std::sscanf(line.c_str(), "v %lf %lf %lf", &x, &y, &z) == 3) {
      char text[128];
      std::snprintf(text, sizeof text, "v %.17g %.17g %.17g", x * scale + offsetX, y * scale,
                    z * scale);
      line = text;
    }
    out += line + "\n";
  }
  return out;
}

// Cameras that passed validation used to abort in Embree (exit 134); each is refused with one
// line naming the file and the field.
TEST_F(Cli, ChartsRefusesCamerasWhoseRaysCannotBeTraced) {
  const fs::path out = dir / "never.png";
  const std::string size = R"("width": 64, "height": 48, )";
  const std::string look = R"("target": [0, 0, 0], "up": [0, 1, 0], )";
  const std::vector<std::pair<std::string, std::string>> cameras = {
      {size + R"("K": [[1e-300, 0, 32], [0, 1e-300, 24], [0, 0, 1]],
                 "R": [[1, 0, 0], [0, 1, 0], [0, 0, 1]], "t": [0, 0, 5])",
       "field \"K\" must give a field of view between 0.001 and 179 degrees"},
      {size + R"("eye": [3, 2, 4], )" + look + R"("fov_y_deg": 1e-300)",
       "field \"fov_y_deg\" must be between 0.001 and 179 degrees (got 1e-300)"},
      {size + R"("eye": [3, 2, 4], )" + look + R"("orthographic": true, "height_world": 1e300)",
       "field \"height_world\" must be between 1e-20 and 1e16 (got 1e300)"},
      {size + R"("eye": [0, 0, 2e18], )" + look + R"("fov_y_deg": 40)",
       "field \"eye\" must be within 1e16 of the origin (got a distance of 2e18)"},
  };
  for (const auto& [body, problem] : cameras) {
    const std::string cam = write("cam.json", "{" + body + "}");
    CliRun r = run("charts " + example("cube.obj") + " --camera " + cam + " -o " + out.string());
    EXPECT_EQ(r.status, 2) << body << "\n" << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    EXPECT_EQ(r.err.rfind("aspect: " + cam + ": " + problem, 0), 0u) << r.err;
    EXPECT_FALSE(fs::exists(out));
  }
}

// The default framing used to abort ("target" must differ from "eye") on surfaces that `info`
// accepted. Any place and size are now drawn (the modules work in the mesh's own frame); where
// double precision ends, every command refuses the mesh by name.
TEST_F(Cli, ChartsFramesSurfacesOfAnySizeAndPlaceAndMeshesBeyondPrecisionAreRefused) {
  const fs::path out = dir / "charts.png";
  for (const auto& [scale, offset] :
       {std::pair{1e-15, 0.0}, std::pair{1e-20, 0.0}, std::pair{1.0, 1e9}, std::pair{1e9, 0.0}}) {
    const std::string mesh = write("placed.obj", movedCube(scale, offset));
    CliRun framed = run("charts " + mesh + " --width 80 -o " + out.string());
    ASSERT_EQ(framed.status, 0) << scale << " " << offset << ": " << framed.err;
    EXPECT_TRUE(fs::exists(out));
    fs::remove(out);
  }
  const std::vector<std::pair<std::string, std::string>> refused = {
      {write("far.obj", movedCube(1, 1e14)),
       ": the mesh lies 2.89e+13 times its own size from the origin; at most 1e12"},
      {write("tinier.obj", movedCube(1e-40, 0)), ": the mesh is 3.46e-40 across; at least 1e-30"}};
  for (const auto& [mesh, problem] : refused) {
    for (const std::string& command : {"info " + mesh, "charts " + mesh + " -o " + out.string()}) {
      CliRun r = run(command);
      EXPECT_EQ(r.status, 2) << command;
      EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
      EXPECT_NE(r.err.find(mesh + problem), std::string::npos) << r.err;
      EXPECT_FALSE(fs::exists(out));
    }
  }
}

// `-o` naming a folder used to say "cannot write: Success".
TEST_F(Cli, AFolderAsOutputIsRefusedSayingSo) {
  const fs::path folder = dir / "out.png";
  fs::create_directories(folder);
  CliRun r = run("charts " + example("cube.obj") + " --width 40 -o " + folder.string());
  EXPECT_EQ(r.status, 2);
  EXPECT_EQ(r.err,
            "aspect: " + folder.string() + ": cannot write: it is a folder (give a file name)\n");
  EXPECT_TRUE(fs::is_empty(folder));
}

// CLI11 answered a misspelt command with "A subcommand is required".
TEST_F(Cli, AnUnknownCommandIsNamed) {
  CliRun r = run("frobnicate");
  EXPECT_EQ(r.status, 2);
  EXPECT_EQ(
      r.err,
      "aspect: unknown command \"frobnicate\" (the commands are info, charts, new, "
      "add-view, render, bake, export, show, remove-view, rename-view, set, paint, bench, eval, "
      "synth, repair; see aspect --help)\n");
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
  // The scaling table: each generated mesh opened in a process of its own, step by step.
  std::set<std::string> kinds;
  for (const auto& row : j["figures"]["scaling"]) {
    ASSERT_FALSE(row.contains("error")) << row.dump();
    kinds.insert(row["kind"].get<std::string>());
    EXPECT_GT(row["open_seconds"].get<double>(), 0.0) << row.dump();
    EXPECT_GE(row["open_seconds"].get<double>(), row["tessellation_seconds"].get<double>());
    EXPECT_GT(row["peak_rss_bytes"].get<double>(), 1e6) << row.dump();
    EXPECT_GT(row["triangles"].get<int>(), 0) << row.dump();
  }
  EXPECT_EQ(kinds, (std::set<std::string>{"quads", "triangles", "valence"}));
  // One row alone; a bad one is refused.
  CliRun row = run("bench geometry --scaling-row valence:12");
  ASSERT_EQ(row.status, 0) << row.err;
  EXPECT_EQ(nlohmann::json::parse(row.out)["faces"], 24);
  EXPECT_EQ(run("bench geometry --scaling-row cubes:12").status, 2);
  EXPECT_EQ(run("bench geometry --scaling-row quads:x").status, 2);
  EXPECT_EQ(nlohmann::json::parse(std::ifstream(json)), j);
}

// The figures issue 11 names, each a number, from the quick run on the fish and one material
// (the torus, which adds a minute, is measured by the same code as the sphere).
TEST_F(Cli, BenchCompressPrintsItsFigures) {
  CliRun r = run("bench compress --quick --materials plastic --torus \"\"");
  ASSERT_EQ(r.status, 0) << r.err;
  auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["benchmark"], "compress");
  const auto& f = j["figures"];
  for (const char* key : {"fish_image_jpeg90_bytes",
                          "fish_image_jpeg90_psnr_db",
                          "fish_lwr_psnr_db",
                          "fish_image_jpeg90_psnr_db_between",
                          "fish_wavelet_haar_bytes",
                          "fish_wavelet_smooth_bytes",
                          "fish_wavelet_smooth_psnr_db",
                          "fish_lwr_vs_image_time_per_query",
                          "sphere_lwr_psnr_db_plastic",
                          "sphere_image_jpeg90_psnr_db_plastic",
                          "sphere_wavelet_smooth_psnr_db_plastic",
                          "sphere_wavelet_haar_psnr_db_plastic",
                          "sphere_wavelet_haar_bytes_plastic",
                          "fish_network5_psnr_db",
                          "fish_network4_bytes",
                          "fish_mixture_train_seconds",
                          "sphere_network5_psnr_db_plastic",
                          "sphere_network4_psnr_db_plastic",
                          "sphere_mixture_psnr_db_plastic",
                          "sphere_mixture_bytes_plastic"}) {
    ASSERT_TRUE(f.contains(key)) << key;
    ASSERT_TRUE(f[key].is_number()) << key;
    EXPECT_GT(f[key].get<double>(), 0.0) << key;
  }
  // Stored as JPEG, the fish is smaller than its pixels as floats, and LWR reproduces the
  // drawings it was given.
  EXPECT_LT(f["fish_image_jpeg90_bytes"].get<double>(), f["fish_image_float_bytes"].get<double>());
  EXPECT_GE(f["fish_lwr_psnr_db"].get<double>(), 60.0);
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
