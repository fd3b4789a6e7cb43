// The exported asset in the tools others use: the Khronos glTF-Validator, and the web viewer
// (resources/web-viewer, three.js) in headless Chromium, against Aspect's own pictures. Needs
// node, the viewer's npm packages and chromium, which scripts/setup.sh installs.

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "aspect/io/image_io.h"
#include "cli_run.h"
#include "test_meshes.h"

namespace {

namespace fs = std::filesystem;
using aspect::test::CliRun;
using nlohmann::json;

const fs::path kViewer = ASPECT_WEB_VIEWER_DIR;

// Runs a shell command, stdout captured, stderr through `errFile`.
CliRun runShell(const std::string& command, const fs::path& errFile) {
  CliRun r;
  FILE* pipe = ::popen((command + " 2>" + errFile.string()).c_str(), "r");
  if (!pipe) return r;
  char buffer[4096];
  size_t n;
  while ((n = std::fread(buffer, 1, sizeof buffer, pipe)) > 0) r.out.append(buffer, n);
  const int raw = ::pclose(pipe);
  r.status = WIFEXITED(raw) ? WEXITSTATUS(raw) : -1;
  std::ifstream in(errFile);
  r.err.assign(std::istreambuf_iterator<char>(in), {});
  fs::remove(errFile);
  return r;
}

// Smooth colours, so that the pictures compared differ by what the pipelines do, not by how
// each interpolates per-pixel noise.
aspect::io::ImageRGBA pattern(int w, int h, int seed) {
  aspect::io::ImageRGBA image(w, h);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      float* p = image.at(x, y);
      const double u = double(x) / w, v = double(y) / h;
      p[0] = float(0.5 + 0.4 * std::sin(7.0 * u + seed + 3.0 * v));
      p[1] = float(0.5 + 0.4 * std::sin(6.0 * v * (1 + 0.2 * seed)));
      p[2] = float(0.5 + 0.3 * std::cos(5.0 * (u + v) + seed));
      p[3] = 1.0f;
    }
  return image;
}

struct WebViewer : ::testing::Test {
  fs::path dir;
  void SetUp() override {
    dir = fs::temp_directory_path() / ("aspect_web_viewer_" + std::to_string(::getpid()));
    fs::remove_all(dir);
    fs::create_directories(dir);
  }
  void TearDown() override { fs::remove_all(dir); }
  CliRun aspect(const std::string& args) const {
    return aspect::test::runCli(args, dir.string() + ".stderr");
  }
  CliRun node(const std::string& script, const std::string& args) const {
    return runShell("node " + (kViewer / script).string() + " " + args, dir.string() + ".node");
  }
  double psnr(const std::string& a, const std::string& b) const {
    const CliRun eval = aspect("eval " + a + " " + b + " --margin 1 --json");
    EXPECT_EQ(eval.status, 0) << eval.err;
    return eval.status == 0 ? json::parse(eval.out)["psnr"].get<double>() : 0.0;
  }
};

TEST_F(WebViewer, ValidatorAndBrowserAgreeWithAspect) {
  ASSERT_TRUE(fs::exists(kViewer / "node_modules" / "three") &&
              fs::exists(kViewer / "node_modules" / "gltf-validator"))
      << "the web viewer's packages are missing: run scripts/setup.sh";
  const std::string project = (dir / "p.aspect").string();
  ASSERT_EQ(
      aspect("new --mesh " + aspect::test::examplePath("cube.obj").string() + " -o " + project)
          .status,
      0);
  const char* cameras[] = {
      R"({"width": 160, "height": 120, "eye": [2, 1.5, 3], "target": [0, 0, 0], "up": [0, 1, 0],
          "fov_y_deg": 40})",
      R"({"width": 160, "height": 120, "eye": [-3, 1, 2], "target": [0, 0, 0], "up": [0, 1, 0],
          "fov_y_deg": 40})",
      R"({"width": 160, "height": 120, "eye": [0.5, 2.5, 3], "target": [0, 0, 0],
          "up": [0, 1, 0], "fov_y_deg": 40})"};
  for (int v = 0; v < 2; ++v) {
    const std::string camera = (dir / ("view" + std::to_string(v) + ".json")).string();
    std::ofstream(camera) << cameras[v];
    const std::string picture = (dir / ("view" + std::to_string(v) + ".png")).string();
    ASSERT_TRUE(aspect::io::writeImage(pattern(160, 120, v), picture).ok());
    ASSERT_EQ(aspect("add-view " + project + " --name v" + std::to_string(v) + " --camera " +
                     camera + " --image " + picture)
                  .status,
              0);
  }
  const std::string between = (dir / "between.json").string();
  std::ofstream(between) << cameras[2];

  const std::string glb = (dir / "cube.glb").string(), gltf = (dir / "cube.gltf").string();
  const std::string wavelet = (dir / "cube-wavelet.glb").string();
  ASSERT_EQ(aspect("export " + project + " -o " + glb).status, 0);
  ASSERT_EQ(aspect("export " + project + " -o " + gltf + " --format png").status, 0);
  ASSERT_EQ(aspect("export " + project + " -o " + wavelet + " --representation wavelet").status, 0);

  // The validator: no errors, no warnings, in every form.
  for (const std::string& asset : {glb, gltf, wavelet}) {
    const CliRun report = node("validate.mjs", asset);
    ASSERT_FALSE(report.out.empty()) << report.err;
    const json j = json::parse(report.out);
    EXPECT_EQ(j["errors"], 0) << report.out;
    EXPECT_EQ(j["warnings"], 0) << report.out;
    EXPECT_EQ(report.status, 0) << report.out;
  }

  // The browser's picture through the extension's shader, against Aspect's: the CPU image
  // method, and the asset drawn by Aspect's OpenGL. And the plain glTF path (the base colour).
  const std::string cpu = (dir / "cpu.png").string(), own = (dir / "own.png").string();
  const std::string web = (dir / "web.png").string(), webBase = (dir / "web-base.png").string();
  const std::string ownBase = (dir / "own-base.png").string();
  ASSERT_EQ(
      aspect("render " + project + " --camera " + between + " --method image -o " + cpu).status, 0);
  ASSERT_EQ(aspect("render --asset " + gltf + " --camera " + between + " -o " + own).status, 0);
  ASSERT_EQ(aspect("render --asset " + gltf + " --camera " + between + " --look base-colour -o " +
                   ownBase)
                .status,
            0);
  const CliRun drawn = node("capture.mjs", gltf + " " + between + " " + web);
  ASSERT_EQ(drawn.status, 0) << drawn.err;
  const CliRun plain = node("capture.mjs", gltf + " " + between + " " + webBase + " base-colour");
  ASSERT_EQ(plain.status, 0) << plain.err;
  const double againstCpu = psnr(web, cpu), againstOwn = psnr(web, own);
  const double base = psnr(webBase, ownBase), baseAgainstShaded = psnr(webBase, web);
  EXPECT_GE(againstCpu, 40.0);
  EXPECT_GE(againstOwn, 45.0);
  EXPECT_GE(base, 40.0);
  EXPECT_LT(baseAgainstShaded, againstOwn - 5.0);  // the fallback is another picture
  const CliRun jpeg = node("capture.mjs", glb + " " + between + " " + web);
  ASSERT_EQ(jpeg.status, 0) << jpeg.err;
  const double jpegAgainstCpu = psnr(web, cpu);
  EXPECT_GE(jpegAgainstCpu, 35.0);  // JPEG 90 pages
  // The wavelet form, decoded by the viewer's JavaScript: against the CPU wavelet method.
  const std::string cpuWavelet = (dir / "cpu-wavelet.png").string();
  ASSERT_EQ(
      aspect("render " + project + " --camera " + between + " --method wavelet -o " + cpuWavelet)
          .status,
      0);
  const CliRun decoded = node("capture.mjs", wavelet + " " + between + " " + web);
  ASSERT_EQ(decoded.status, 0) << decoded.err;
  const double waveletAgainstCpu = psnr(web, cpuWavelet);
  EXPECT_GE(waveletAgainstCpu, 40.0);
  std::printf(
      "Chromium against: the CPU image method %.2f dB (JPEG 90 pages %.2f), Aspect's OpenGL "
      "%.2f; base colour against Aspect's %.2f (against the shaded picture %.2f); the wavelet "
      "asset against the CPU wavelet method %.2f\n",
      againstCpu, jpegAgainstCpu, againstOwn, base, baseAgainstShaded, waveletAgainstCpu);
}

}  // namespace
