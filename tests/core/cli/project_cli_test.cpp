// aspect new, add-view and render as a user meets them: a project made on the unit cube, views
// added from images written here, renders read back; bad input refused with exit status 2, one
// line on stderr naming the file, and nothing on disk written or changed.
//
// Every run of the binary costs a few tenths of a second (mostly loading OpenImageIO's shared
// libraries), so each test makes as few runs as its checks need.

#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <future>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>
#include <random>
#include <regex>
#include <set>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include "aspect/camera/resection.h"
#include "aspect/io/image_io.h"
#include "aspect/project/project.h"
#include "aspect/project/project_lock.h"
#include "cli_run.h"
#include "test_meshes.h"

namespace {

namespace fs = std::filesystem;
using aspect::Vec3;
using aspect::io::ImageRGBA;
using nlohmann::json;

using aspect::test::CliRun;

long lines(const std::string& s) {
  return std::count(s.begin(), s.end(), '\n');
}

bool contains(const std::string& s, const std::string& part) {
  return s.find(part) != std::string::npos;
}

std::string readBytes(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), {}};
}

// Every file and folder under `root` with its bytes: what "nothing written or changed" compares.
using Tree = std::map<std::string, std::string>;
// A sidecar folder's cache (NAME.aspect.d/cache/: the tessellation any command that opens the
// project keeps there, and bakes) is not part of the project: the snapshots and listings of what
// a command wrote leave it out.
bool inCache(const fs::path& relative) {
  bool afterSidecars = false;
  for (const fs::path& part : relative) {
    if (afterSidecars && part == "cache") return true;
    afterSidecars = part.string().ends_with(".aspect.d");
  }
  return false;
}

Tree snapshotTree(const fs::path& root) {
  Tree tree;
  for (const auto& entry : fs::recursive_directory_iterator(root)) {
    if (inCache(fs::relative(entry.path(), root))) continue;
    const std::string name = fs::relative(entry.path(), root).string();
    tree[name] = entry.is_directory() ? std::string("<folder>") : readBytes(entry.path());
  }
  return tree;
}

std::vector<std::string> folderListing(const fs::path& folder) {
  std::vector<std::string> names;
  for (const auto& entry : fs::directory_iterator(folder))
    if (!inCache(fs::path(folder.filename()) / entry.path().filename()))
      names.push_back(entry.path().filename().string());
  std::sort(names.begin(), names.end());
  return names;
}

// An opaque picture of 8-bit sRGB noise, so that PNG stores it exactly and a reproduction that
// smooths or mixes up pixels cannot pass.
ImageRGBA noise(int w, int h, unsigned seed) {
  ImageRGBA image(w, h);
  std::mt19937 rng(seed);
  std::uniform_int_distribution<int> level(0, 255);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      float* p = image.at(x, y);
      for (int c = 0; c < 3; ++c) p[c] = aspect::io::srgbToLinear(float(level(rng)) / 255.0f);
      p[3] = 1.0f;
    }
  return image;
}

int srgb8(float linear) {
  return int(std::lround(aspect::io::linearToSrgb(linear) * 255.0f));
}

// 64 x 48 cameras on the cube example (control cube [-1,1]^3; its limit surface, a rounded cube
// well inside it, covers about a fifth of the picture around the centre and misses the corners).
constexpr int kWidth = 64, kHeight = 48;
const char* kFront =
    R"({"width": 64, "height": 48, "eye": [2, 1.5, 3], "target": [0, 0, 0], "up": [0, 1, 0],
        "fov_y_deg": 40})";
const char* kSide =
    R"({"width": 64, "height": 48, "eye": [-3, 1, 2], "target": [0, 0, 0], "up": [0, 1, 0],
        "fov_y_deg": 40})";
const char* kAway =
    R"({"width": 64, "height": 48, "eye": [0, 0, 10], "target": [0, 0, 20], "up": [0, 1, 0],
        "fov_y_deg": 40})";

struct ProjectCli : ::testing::Test {
  fs::path dir;
  std::string project, sidecars, cube;

  void SetUp() override {
    const std::string test = ::testing::UnitTest::GetInstance()->current_test_info()->name();
    dir = fs::temp_directory_path() /
          ("aspect_project_cli_" + std::to_string(::getpid()) + "_" + test);
    fs::remove_all(dir);
    fs::create_directories(dir);
    project = (dir / "p.aspect").string();
    sidecars = (dir / "p.aspect.d").string();
    cube = aspect::test::examplePath("cube.obj").string();
  }
  void TearDown() override { fs::remove_all(dir); }

  // Runs the binary; its stderr goes to a file beside the test's folder (so that snapshots of the
  // folder do not see it), one per `tag` so that runs may go in parallel.
  CliRun run(const std::string& args, const std::string& tag = "") const {
    return aspect::test::runCli(args, dir.string() + "." + tag + ".stderr");
  }

  std::string write(const std::string& name, const std::string& text) const {
    std::ofstream(dir / name, std::ios::binary) << text;
    return (dir / name).string();
  }
  std::string image(const std::string& name, const ImageRGBA& picture) const {
    const fs::path path = dir / name;
    const aspect::Status s = aspect::io::writeImage(picture, path);
    EXPECT_TRUE(s.ok()) << s.error().message;
    return path.string();
  }
  json manifest() const { return json::parse(readBytes(project)); }

  // Refused: exit 2, one line "aspect: ..." on stderr naming `file` and the problems, nothing on
  // stdout, and the test's folder exactly as it was.
  void expectRefused(const std::string& args, const std::string& file,
                     const std::vector<std::string>& problems = {}) const {
    const Tree before = snapshotTree(dir);
    checkRefusal(run(args), args, file, problems);
    EXPECT_TRUE(snapshotTree(dir) == before) << args << ": files written or changed";
  }
  static void checkRefusal(const CliRun& r, const std::string& args, const std::string& file,
                           const std::vector<std::string>& problems) {
    EXPECT_EQ(r.status, 2) << args << "\n" << r.out;
    EXPECT_EQ(lines(r.err), 1) << args << "\n" << r.err;
    EXPECT_EQ(r.err.rfind("aspect: ", 0), 0u) << r.err;
    EXPECT_TRUE(contains(r.err, file)) << "expected " << file << " in: " << r.err;
    for (const std::string& problem : problems)
      EXPECT_TRUE(contains(r.err, problem)) << "expected \"" << problem << "\" in: " << r.err;
    EXPECT_TRUE(r.out.empty()) << r.out;
  }
};

// The PSNR `aspect eval --json` prints ("inf" for identical images) as a number.
double psnrOf(const CliRun& eval) {
  const json j = json::parse(eval.out);
  if (j["psnr"].is_string() && j["psnr"] == "inf") return std::numeric_limits<double>::infinity();
  return j["psnr"].get<double>();
}

TEST_F(ProjectCli, AnImportedViewIsReproduced) {
  CliRun made = run("new --mesh " + cube + " -o " + project);
  ASSERT_EQ(made.status, 0) << made.err;
  EXPECT_TRUE(contains(made.out, "26 charts")) << made.out;
  EXPECT_TRUE(fs::is_regular_file(project));
  EXPECT_EQ(manifest()["views"].size(), 0u);

  const std::string cam = write("front.json", kFront);
  const ImageRGBA input = noise(kWidth, kHeight, 1);
  const std::string png = image("front.png", input);
  CliRun added = run("add-view " + project + " --name front --camera " + cam + " --image " + png);
  ASSERT_EQ(added.status, 0) << added.err;
  EXPECT_TRUE(added.err.empty()) << added.err;
  std::smatch m;
  ASSERT_TRUE(std::regex_search(added.out, m, std::regex(R"((\d+) samples from (\d+) of (\d+))")))
      << added.out;
  const long samples = std::stol(m[1]), hit = std::stol(m[2]);
  EXPECT_EQ(std::stol(m[3]), kWidth * kHeight);
  EXPECT_GT(hit, kWidth * kHeight / 10);  // the cube fills about a fifth of the picture
  EXPECT_LT(hit, kWidth * kHeight / 2);
  EXPECT_GE(samples, hit);  // a sample for each chart the hit point lies in
  const json view = manifest()["views"][0];
  EXPECT_EQ(view["name"], "front");
  ASSERT_TRUE(view["samples"].is_object());
  EXPECT_EQ(view["samples"]["count"], samples);
  EXPECT_TRUE(view["image"].is_object());

  // k = 1 at the view's own camera gives back the view's pixels.
  const std::string out1 = (dir / "k1.png").string();
  CliRun k1 = run("render " + project + " --camera " + cam + " -k 1 -o " + out1);
  ASSERT_EQ(k1.status, 0) << k1.err;
  EXPECT_TRUE(contains(k1.out, std::to_string(hit) + " of " + std::to_string(kWidth * kHeight)))
      << k1.out;
  auto rendered = aspect::io::readImage(out1);
  ASSERT_TRUE(rendered.ok()) << rendered.error().message;
  EXPECT_EQ(rendered.value().width, kWidth);
  EXPECT_EQ(rendered.value().height, kHeight);
  EXPECT_EQ(rendered.value().at(0, 0)[3], 0.0f);                     // the corner misses
  EXPECT_EQ(rendered.value().at(kWidth / 2, kHeight / 2)[3], 1.0f);  // the centre hits
  CliRun eval = run("eval " + out1 + " " + png + " --margin 2 --json");
  ASSERT_EQ(eval.status, 0) << eval.err;
  EXPECT_GT(json::parse(eval.out)["pixels"].get<long>(), hit / 2) << eval.out;
  EXPECT_GE(psnrOf(eval), 40.0) << eval.out;

  // k = 4 blends (here with itself: one view), to EXR.
  const std::string out4 = (dir / "k4.exr").string();
  CliRun k4 =
      run("render " + project + " --camera " + cam + " --samples-per-direction 4 -o " + out4);
  ASSERT_EQ(k4.status, 0) << k4.err;
  // The report names k ("4 samples per direction" or "samples per direction 4").
  EXPECT_TRUE(std::regex_search(
      k4.out, std::regex("(^|[^0-9])4 samples per direction|samples per direction 4([^0-9]|$)")))
      << k4.out;
  auto blended = aspect::io::readImage(out4);
  ASSERT_TRUE(blended.ok()) << blended.error().message;
  EXPECT_EQ(blended.value().width, kWidth);
  EXPECT_EQ(blended.value().height, kHeight);
  EXPECT_EQ(blended.value().at(kWidth - 1, kHeight - 1)[3], 0.0f);
  EXPECT_EQ(blended.value().at(kWidth / 2, kHeight / 2)[3], 1.0f);
}

TEST_F(ProjectCli, ViewsAreReplacedOnlyWhenAsked) {
  ASSERT_EQ(run("new --mesh " + cube + " -o " + project).status, 0);
  const std::string front = write("front.json", kFront), side = write("side.json", kSide);
  const std::string first = image("first.png", noise(kWidth, kHeight, 1));
  const std::string second = image("second.png", noise(kWidth, kHeight, 2));
  const ImageRGBA replacement = noise(kWidth, kHeight, 3);
  const std::string third = image("third.png", replacement);
  CliRun a = run("add-view " + project + " --name front --camera " + front + " --image " + first);
  ASSERT_EQ(a.status, 0) << a.err;
  CliRun b = run("add-view " + project + " --name side --camera " + side + " --image " + second);
  ASSERT_EQ(b.status, 0) << b.err;
  const json before = manifest();
  ASSERT_EQ(before["views"].size(), 2u);

  CliRun replaced = run("add-view " + project + " --name front --camera " + front + " --image " +
                        third + " --replace");
  ASSERT_EQ(replaced.status, 0) << replaced.err;
  const json after = manifest();
  ASSERT_EQ(after["views"].size(), 2u);
  const json* newFront = nullptr;
  for (const json& v : after["views"])
    if (v["name"] == "front") newFront = &v;
  ASSERT_NE(newFront, nullptr) << after.dump();
  EXPECT_NE((*newFront)["source"], before["views"][0]["source"]);  // ids are not reused
  EXPECT_NE((*newFront)["image"]["hash"], before["views"][0]["image"]["hash"]);
  EXPECT_NE((*newFront)["samples"]["file"], before["views"][0]["samples"]["file"]);
  // The replaced view's sidecars are gone; the other view's are kept.
  const std::vector<std::string> listing = folderListing(sidecars);
  // The mesh, two images, two samples and the project's lock.
  EXPECT_EQ(listing.size(), 6u) << ::testing::PrintToString(listing);
  EXPECT_TRUE(std::count(listing.begin(), listing.end(), ".lock"));
  const std::string oldSamples = before["views"][0]["samples"]["file"];
  EXPECT_FALSE(std::count(listing.begin(), listing.end(), oldSamples)) << oldSamples;
  EXPECT_TRUE(fs::exists(fs::path(sidecars) / before["views"][1]["samples"]["file"]));

  // The project reloads, and the front camera now sees the replacement.
  const std::string out = (dir / "front.png").string();
  CliRun r = run("render " + project + " --camera " + front + " -k 1 -o " + out);
  ASSERT_EQ(r.status, 0) << r.err;
  auto rendered = aspect::io::readImage(out);
  ASSERT_TRUE(rendered.ok()) << rendered.error().message;
  const ImageRGBA& got = rendered.value();
  ASSERT_EQ(got.width, kWidth);
  ASSERT_EQ(got.height, kHeight);
  long compared = 0, differing = 0;
  for (int y = 2; y < kHeight - 2; ++y)
    for (int x = 2; x < kWidth - 2; ++x) {
      bool interior = true;  // two pixels from the silhouette, like eval --margin 2
      for (int dy = -2; dy <= 2; ++dy)
        for (int dx = -2; dx <= 2; ++dx) interior &= got.at(x + dx, y + dy)[3] == 1.0f;
      if (!interior) continue;
      ++compared;
      for (int c = 0; c < 3; ++c)
        differing += srgb8(got.at(x, y)[c]) != srgb8(replacement.at(x, y)[c]);
    }
  EXPECT_GT(compared, 300);
  EXPECT_EQ(differing, 0) << "of " << compared << " pixels";

  // An existing name without --replace: refused, nothing changes.
  expectRefused("add-view " + project + " --name side --camera " + side + " --image " + third,
                project, {"\"side\" exists"});
  // A camera that does not see the surface renders nothing.
  const std::string away = write("away.json", kAway);
  expectRefused("render " + project + " --camera " + away + " -o " + (dir / "away.png").string(),
                away, {"does not see the surface"});
}

TEST_F(ProjectCli, BadViewsAreRefusedAndChangeNothing) {
  ASSERT_EQ(run("new --mesh " + cube + " -o " + project).status, 0);
  const std::string front = write("front.json", kFront);
  CliRun bare = run("add-view " + project + " --name bare --camera " + front);
  ASSERT_EQ(bare.status, 0) << bare.err;
  EXPECT_TRUE(contains(bare.out, "camera only")) << bare.out;
  EXPECT_TRUE(manifest()["views"][0]["samples"].is_null());

  // A camera but no samples: nothing to render from.
  expectRefused("render " + project + " --camera " + front + " -o " + (dir / "o.png").string(),
                project, {"no samples"});

  const std::string addAs = "add-view " + project + " --name x --camera ";
  // An image of another size than its camera.
  const std::string small = image("small.png", noise(32, 24, 1));
  expectRefused(addAs + front + " --image " + small, small, {"32x24", "64x48"});
  // Nothing counts in a fully transparent image.
  ImageRGBA clear = noise(kWidth, kHeight, 1);
  for (int y = 0; y < kHeight; ++y)
    for (int x = 0; x < kWidth; ++x) clear.at(x, y)[3] = 0.0f;
  const std::string transparent = image("clear.png", clear);
  auto clearRead = aspect::io::readImage(transparent);
  ASSERT_TRUE(clearRead.ok());
  ASSERT_EQ(clearRead.value().at(kWidth / 2, kHeight / 2)[3], 0.0f);  // PNG kept the alpha
  expectRefused(addAs + front + " --image " + transparent, transparent);
  // A camera looking away from the object (the message names the image the capture was of).
  const std::string away = write("away.json", kAway);
  const std::string good = image("good.png", noise(kWidth, kHeight, 1));
  expectRefused(addAs + away + " --image " + good, good, {"camera"});
  // A non-finite colour on a pixel that sees the surface, in a half-float EXR: refused as the
  // image is read.
  for (const float bad :
       {std::numeric_limits<float>::quiet_NaN(), std::numeric_limits<float>::infinity()}) {
    ImageRGBA picture = noise(kWidth, kHeight, 1);
    picture.at(kWidth / 2, kHeight / 2)[1] = bad;
    const std::string exr = image("bad.exr", picture);
    expectRefused(addAs + front + " --image " + exr, exr, {"non-finite colour"});
    fs::remove(exr);
  }
  // Files that are not there or not cameras.
  const std::string missing = (dir / "missing.png").string();
  expectRefused(addAs + front + " --image " + missing, missing);
  const std::string broken = write("broken.json", R"({"width": 64, "height": )");
  expectRefused(addAs + broken + " --image " + good, broken);
  EXPECT_EQ(manifest()["views"].size(), 1u);
}

// Options that used to be accepted and ignored or misread, a camera that used to abort inside
// Embree, and a mask of the wrong size reported against the image.
TEST_F(ProjectCli, AddViewAndRenderRefuseWhatTheyCannotUse) {
  ASSERT_EQ(run("new --mesh " + cube + " -o " + project).status, 0);
  const std::string front = write("front.json", kFront);
  const std::string good = image("good.png", noise(kWidth, kHeight, 1));
  const std::string addAs = "add-view " + project + " --name x --camera ";
  const std::string far = write("far.json", R"({"width": 64, "height": 48, "eye": [0, 0, 2e18],
      "target": [0, 0, 0], "up": [0, 1, 0], "fov_y_deg": 40})");
  expectRefused(addAs + far + " --image " + good, far, {"field \"eye\" must be within 1e16"});
  expectRefused("render " + project + " --camera " + far + " -o " + (dir / "o.png").string(), far,
                {"field \"eye\" must be within 1e16"});
  const std::string smallMask = image("small-mask.png", noise(32, 24, 2));
  expectRefused(addAs + front + " --mask " + smallMask, "--mask", {"requires --image"});
  expectRefused(addAs + front + " --image " + good + " --alpha-threshold nan", "--alpha-threshold");
  expectRefused(addAs + front + " --image " + good + " --mask " + smallMask, smallMask,
                {smallMask + ": the mask is 32x24 but the image " + good + " is 64x48"});

  ASSERT_EQ(run(addAs + front + " --image " + good).status, 0);
  const std::string out = (dir / "o.png").string();
  expectRefused(
      "render " + project + " --camera " + front + " -o " + out + " -k 4 --direction-bins 2",
      "--direction-bins 2", {"less than the samples per direction, 4"});
  CliRun enough = run("render " + project + " --camera " + front + " -o " + out + " -k 4");
  EXPECT_EQ(enough.status, 0) << enough.err;
}

// aspect export, then render --asset: the asset drawn through its own shader is the picture
// OpenGL draws of the project's image representation (render --gpu --shader full; the two differ
// by the pages' 8 bits), and close to the CPU's (the views here are per-pixel noise, where the
// display mesh's interpolated chart coordinates cost the GPU drawings 37 dB against the CPU's;
// smooth textures measure 53 dB). Its base colour alone, a plain glTF viewer's picture, covers
// the same pixels.
TEST_F(ProjectCli, AnExportedAssetRendersLikeTheProject) {
  ASSERT_EQ(run("new --mesh " + cube + " -o " + project).status, 0);
  const std::string front = write("front.json", kFront), side = write("side.json", kSide);
  ASSERT_EQ(run("add-view " + project + " --name front --camera " + front + " --image " +
                image("front.png", noise(kWidth, kHeight, 1)))
                .status,
            0);
  ASSERT_EQ(run("add-view " + project + " --name side --camera " + side + " --image " +
                image("side.png", noise(kWidth, kHeight, 2)))
                .status,
            0);
  const std::string glb = (dir / "cube.glb").string(), gltf = (dir / "cube.gltf").string();
  CliRun exported = run("export " + project + " -o " + glb + " --format png");
  ASSERT_EQ(exported.status, 0) << exported.err;
  EXPECT_TRUE(contains(exported.out, glb)) << exported.out;
  CliRun text = run("export " + project + " -o " + gltf + " --quality 80");
  ASSERT_EQ(text.status, 0) << text.err;
  EXPECT_EQ(readBytes(glb).compare(0, 4, "glTF"), 0);
  EXPECT_TRUE(json::parse(readBytes(gltf))["extensionsUsed"].dump().find(
                  "ASPECT_view_dependent_texture") != std::string::npos);

  const std::string byImage = (dir / "image.exr").string(), byAsset = (dir / "asset.exr").string();
  const std::string base = (dir / "base.exr").string(), byText = (dir / "text.exr").string();
  ASSERT_EQ(run("render " + project + " --camera " + side + " --method image -o " + byImage).status,
            0);
  CliRun drawn = run("render --asset " + glb + " --camera " + side + " -o " + byAsset);
  ASSERT_EQ(drawn.status, 0) << drawn.err;
  ASSERT_EQ(run("render --asset " + gltf + " --camera " + side + " -o " + byText).status, 0);
  CliRun plain =
      run("render --asset " + glb + " --camera " + side + " --look base-colour -o " + base);
  ASSERT_EQ(plain.status, 0) << plain.err;
  const std::string byGpu = (dir / "gpu.exr").string();
  ASSERT_EQ(
      run("render " + project + " --camera " + side + " --gpu --shader full -o " + byGpu).status,
      0);
  CliRun same = run("eval " + byAsset + " " + byGpu + " --margin 1 --json");
  ASSERT_EQ(same.status, 0) << same.err;
  EXPECT_GE(psnrOf(same), 50.0) << same.out;
  CliRun near = run("eval " + byAsset + " " + byImage + " --margin 1 --json");
  ASSERT_EQ(near.status, 0) << near.err;
  EXPECT_GE(psnrOf(near), 33.0) << near.out;
  CliRun jpeg = run("eval " + byText + " " + byGpu + " --margin 1 --json");
  ASSERT_EQ(jpeg.status, 0) << jpeg.err;
  EXPECT_GE(psnrOf(jpeg), 30.0) << jpeg.out;  // JPEG at quality 80 on noise
  auto asset = aspect::io::readImage(byAsset), fallback = aspect::io::readImage(base);
  ASSERT_TRUE(asset.ok() && fallback.ok());
  long both = 0, either = 0;
  for (size_t i = 3; i < asset->pixels.size(); i += 4) {
    both += asset->pixels[i] > 0 && fallback->pixels[i] > 0;
    either += asset->pixels[i] > 0 || fallback->pixels[i] > 0;
  }
  EXPECT_GT(both, kWidth * kHeight / 10);
  EXPECT_EQ(both, either);

  // With the pages as a wavelet: the asset draws what render --method wavelet draws, at the same
  // step, and it refuses a step out of range like render does.
  const std::string wglb = (dir / "wavelet.glb").string();
  CliRun wavelet = run("export " + project + " -o " + wglb +
                       " --representation wavelet --wavelet haar --wavelet-step 0.03");
  ASSERT_EQ(wavelet.status, 0) << wavelet.err;
  EXPECT_TRUE(contains(wavelet.out, "haar wavelet, step 0.03")) << wavelet.out;
  const std::string byWavelet = (dir / "wavelet.exr").string();
  const std::string byWaveletAsset = (dir / "wavelet-asset.exr").string();
  ASSERT_EQ(run("render " + project + " --camera " + side +
                " --method wavelet --wavelet haar --wavelet-step 0.03 -o " + byWavelet)
                .status,
            0);
  CliRun drawnWavelet =
      run("render --asset " + wglb + " --camera " + side + " -o " + byWaveletAsset);
  ASSERT_EQ(drawnWavelet.status, 0) << drawnWavelet.err;
  CliRun agree = run("eval " + byWaveletAsset + " " + byWavelet + " --margin 1 --json");
  ASSERT_EQ(agree.status, 0) << agree.err;
  EXPECT_GE(psnrOf(agree), 33.0) << agree.out;
  expectRefused("export " + project + " -o " + wglb +
                    ".glb --representation wavelet "
                    "--wavelet-step 2",
                "--wavelet-step");
  EXPECT_FALSE(fs::exists(wglb + ".glb"));
}

// render --method wavelet: the image representation through a 4D wavelet. A fine step draws the
// image's picture; a coarse one drops coefficients and costs quality, but never coverage.
TEST_F(ProjectCli, TheWaveletMethodDrawsTheImageRepresentationWithinItsStep) {
  ASSERT_EQ(run("new --mesh " + cube + " -o " + project).status, 0);
  const std::string front = write("front.json", kFront), side = write("side.json", kSide);
  ASSERT_EQ(run("add-view " + project + " --name front --camera " + front + " --image " +
                image("front.png", noise(kWidth, kHeight, 1)))
                .status,
            0);
  const std::string byImage = (dir / "image.exr").string();
  ASSERT_EQ(
      run("render " + project + " --camera " + front + " --method image -o " + byImage).status, 0);
  double previous = 1000.0;
  for (const char* wavelet : {"haar", "cdf53"})
    for (const char* step : {"0.0001", "0.2"}) {
      const std::string out = (dir / (std::string(wavelet) + step + ".exr")).string();
      CliRun r = run("render " + project + " --camera " + front + " --method wavelet --wavelet " +
                     wavelet + " --wavelet-step " + step + " -o " + out);
      ASSERT_EQ(r.status, 0) << r.err;
      EXPECT_TRUE(contains(r.out, std::string("wavelet representation: ") + wavelet)) << r.out;
      CliRun compared = run("eval " + out + " " + byImage + " --json");
      ASSERT_EQ(compared.status, 0) << compared.err;
      const double psnr = psnrOf(compared);
      if (std::string(step) == "0.0001") {
        EXPECT_GE(psnr, 60.0) << wavelet;
        previous = psnr;
      } else {
        EXPECT_LT(psnr, previous - 3.0) << wavelet;
        EXPECT_GE(psnr, 15.0) << wavelet;
      }
    }
  const std::string out = (dir / "refused.png").string();
  expectRefused("render " + project + " --camera " + front + " --method wavelet --gpu -o " + out,
                "--gpu", {"cannot be used with --method wavelet"});
  expectRefused(
      "render " + project + " --camera " + front + " --method wavelet --wavelet-step 2 -o " + out,
      "--wavelet-step", {"--wavelet-step"});
  expectRefused(
      "render " + project + " --camera " + front + " --method wavelet --wavelet db4 -o " + out,
      "--wavelet", {"db4"});
}

TEST_F(ProjectCli, ExportAndRenderAssetRefuseWhatTheyCannotUse) {
  ASSERT_EQ(run("new --mesh " + cube + " -o " + project).status, 0);
  const std::string front = write("front.json", kFront);
  const std::string out = (dir / "out.glb").string();
  expectRefused("export " + project + " -o " + out, project, {"no samples"});
  ASSERT_EQ(run("add-view " + project + " --name front --camera " + front + " --image " +
                image("front.png", noise(kWidth, kHeight, 1)))
                .status,
            0);
  const std::string notFolder = write("file.txt", "x");
  expectRefused("export " + project + " -o " + notFolder + "/out.glb", notFolder,
                {"does not exist"});
  expectRefused("export " + project + " -o " + (dir / "out.obj").string(), "out.obj",
                {".glb or .gltf"});
  expectRefused("export " + project + " -o " + out + " --representation network",
                "--representation");
  expectRefused("export " + project + " -o " + out + " --representation wavelet --wavelet db4",
                "--wavelet");
  expectRefused("export " + project + " -o " + out + " --format webp", "--format");
  expectRefused("export " + project + " -o " + out + " --quality 0", "--quality");
  expectRefused("export " + project + " -o " + out + " --quality 101", "--quality");

  // Damaged assets: named, nothing written.
  ASSERT_EQ(run("export " + project + " -o " + out).status, 0);
  const std::string whole = readBytes(out);
  const std::string picture = (dir / "picture.png").string();
  const std::string renderAs = "render --camera " + front + " -o " + picture + " --asset ";
  for (size_t keep : {size_t(0), size_t(20), whole.size() / 2, whole.size() - 10}) {
    const std::string cut = write("cut" + std::to_string(keep) + ".glb", whole.substr(0, keep));
    expectRefused(renderAs + cut, cut);
  }
  expectRefused(renderAs + write("noise.glb", std::string(4096, '\x7f')), "noise.glb");
  const std::string plain = write("plain.gltf", R"({"asset": {"version": "2.0"}})");
  expectRefused(renderAs + plain, plain, {"no mesh"});
  expectRefused(renderAs + (dir / "missing.glb").string(), "missing.glb");
  EXPECT_FALSE(fs::exists(picture));
}

TEST_F(ProjectCli, NewRefusesToOverwriteOrToUseABadMesh) {
  ASSERT_EQ(run("new --mesh " + cube + " -o " + project).status, 0);
  expectRefused("new --mesh " + cube + " -o " + project, project, {"already exists"});
  // A mesh that does not load: neither a new project nor, with --force, a lost old one.
  const std::string bad = write("bad.obj", "v 0 0 0\nv 1 0 0\nf 1 2 3\n");
  const std::string other = (dir / "other.aspect").string();
  expectRefused("new --mesh " + bad + " -o " + other, bad);
  EXPECT_FALSE(fs::exists(other));
  EXPECT_FALSE(fs::exists(other + ".d"));
  expectRefused("new --mesh " + bad + " -o " + project + " --force", bad);
}

TEST_F(ProjectCli, DamagedProjectsAreRefusedByName) {
  ASSERT_EQ(run("new --mesh " + cube + " -o " + project).status, 0);
  const std::string front = write("front.json", kFront);
  const std::string png = image("front.png", noise(kWidth, kHeight, 1));
  ASSERT_EQ(
      run("add-view " + project + " --name front --camera " + front + " --image " + png).status, 0);
  const std::string samplesFile = manifest()["views"][0]["samples"]["file"];
  const std::string manifestText = readBytes(project);

  struct Damage {
    const char* name;
    bool inSidecar;  // the message names the sidecar rather than the manifest
    const char* problem;
    std::function<void(const fs::path& manifest, const fs::path& samples)> apply;
  };
  const std::vector<Damage> damages = {
      {"empty", false, "invalid JSON",
       [](const fs::path& m, const fs::path&) { std::ofstream empty(m); }},
      {"truncated", false, "invalid JSON",
       [&](const fs::path& m, const fs::path&) {
         std::ofstream(m, std::ios::binary) << manifestText.substr(0, manifestText.size() / 2);
       }},
      {"newer", false, "version 99",
       [&](const fs::path& m, const fs::path&) {
         std::string text = manifestText;
         const size_t at = text.find("\"version\": 2");
         ASSERT_NE(at, std::string::npos);
         text.replace(at, 12, "\"version\": 99");
         std::ofstream(m, std::ios::binary) << text;
       }},
      {"flipped", true, "damaged",
       [](const fs::path&, const fs::path& s) {
         std::string bytes = readBytes(s);
         bytes[bytes.size() / 2] = char(bytes[bytes.size() / 2] ^ 0x10);
         std::ofstream(s, std::ios::binary) << bytes;
       }},
      {"missing", true, "missing", [](const fs::path&, const fs::path& s) { fs::remove(s); }},
  };
  // A copy of the project in a folder of its own for each damage; render and add-view on every
  // copy run in parallel (they only read), each checked against the copy's files before.
  struct Case {
    std::string args, named, problem, folder;
    Tree before;
    std::future<CliRun> result;
  };
  std::vector<Case> cases;
  for (const Damage& d : damages) {
    const fs::path copy = dir / d.name;
    fs::create_directory(copy);
    fs::copy(project, copy / "p.aspect");
    fs::copy(sidecars, copy / "p.aspect.d");
    const fs::path m = copy / "p.aspect", s = copy / "p.aspect.d" / samplesFile;
    d.apply(m, s);
    const std::string named = d.inSidecar ? s.string() : m.string();
    for (const std::string& args :
         {"render " + m.string() + " --camera " + front + " -o " + (copy / "o.png").string(),
          "add-view " + m.string() + " --name other --camera " + front})
      cases.push_back({args, named, d.problem, copy.string(), snapshotTree(copy), {}});
  }
  for (size_t i = 0; i < cases.size(); ++i)
    cases[i].result = std::async(
        std::launch::async, [this, &cases, i] { return run(cases[i].args, std::to_string(i)); });
  // Both commands on a copy must have ended before its folder is compared: a running add-view
  // holds the project's lock file, which is not a change it leaves behind.
  std::vector<CliRun> results;
  for (Case& c : cases) results.push_back(c.result.get());
  for (size_t i = 0; i < cases.size(); ++i) {
    const Case& c = cases[i];
    checkRefusal(results[i], c.args, c.named, {c.problem});
    EXPECT_TRUE(snapshotTree(c.folder) == c.before) << c.args << ": files written or changed";
  }
  EXPECT_EQ(readBytes(project), manifestText);  // the original is untouched
}

// ---- Writers at once, outputs into a project, symlinked manifests ------------------------------

// 16 x 12 views of the cube: capture is cheap, so these tests are about the project, not pixels.
std::string tinyCamera(double x, double y, double z) {
  return R"({"width": 16, "height": 12, "eye": [)" + std::to_string(x) + ", " + std::to_string(y) +
         ", " + std::to_string(z) + R"(], "target": [0, 0, 0], "up": [0, 1, 0], "fov_y_deg": 40})";
}

TEST_F(ProjectCli, ConcurrentWritersAllLand) {
  ASSERT_EQ(run("new --mesh " + cube + " -o " + project).status, 0);
  const std::string cam = write("tiny.json", tinyCamera(2, 1.5, 3));
  const std::string png = image("tiny.png", noise(16, 12, 7));
  std::mt19937 rng(12);
  std::set<std::string> expected;
  int round = 0;
  // Two writers eight times, then eight four times; every other round they start up to 0.5 s
  // apart (the issue's report), the others together.
  for (const auto& [writers, rounds] : {std::pair{2, 8}, std::pair{8, 4}}) {
    for (int r = 0; r < rounds; ++r, ++round) {
      std::vector<std::future<CliRun>> runs;
      std::vector<std::string> names;
      for (int w = 0; w < writers; ++w) {
        const std::string name = "r" + std::to_string(round) + "w" + std::to_string(w);
        const int delayMs = round % 2 ? std::uniform_int_distribution<int>(0, 500)(rng) : 0;
        // Half the views with an image (sidecars written and removed), half camera only.
        const std::string args = "add-view " + project + " --name " + name + " --camera " + cam +
                                 (w % 2 ? "" : " --image " + png);
        names.push_back(name);
        runs.push_back(std::async(std::launch::async, [this, args, name, delayMs] {
          std::this_thread::sleep_for(std::chrono::milliseconds(delayMs));
          return run(args, name);
        }));
      }
      for (size_t w = 0; w < runs.size(); ++w) {
        const CliRun r2 = runs[w].get();
        EXPECT_EQ(r2.status, 0) << names[w] << ": " << r2.err;
        EXPECT_TRUE(r2.err.empty()) << r2.err;
        expected.insert(names[w]);
      }
      std::set<std::string> landed;
      const json now = manifest();  // not in the loop's head: the temporary would die first
      for (const json& v : now["views"]) landed.insert(v["name"].get<std::string>());
      ASSERT_EQ(landed, expected) << writers << " writers, round " << r;
      auto loaded = aspect::project::Project::load(project);
      ASSERT_TRUE(loaded.ok()) << loaded.error().message;
    }
  }
  CliRun rendered =
      run("render " + project + " --camera " + cam + " -o " + (dir / "o.png").string());
  EXPECT_EQ(rendered.status, 0) << rendered.err;
}

TEST_F(ProjectCli, AWriterGivesUpAfterItsWaitNamingTheHolder) {
  ASSERT_EQ(run("new --mesh " + cube + " -o " + project).status, 0);
  const std::string cam = write("tiny.json", tinyCamera(2, 1.5, 3));
  auto held =
      aspect::project::ProjectLock::acquire(project, aspect::project::ProjectLock::Mode::Exclusive,
                                            std::chrono::milliseconds(0), "the editor");
  ASSERT_TRUE(held.ok()) << held.error().message;
  const std::string holder = "in use by process " + std::to_string(::getpid()) + " (the editor)";
  // expectRefused's snapshot includes the lock file, whose holder line must not be touched.
  expectRefused("add-view " + project + " --name v --camera " + cam + " --wait 0.2", project,
                {holder, "gave up after 0.2 s"});
  expectRefused("new --mesh " + cube + " -o " + project + " --force --wait 0", project, {holder});
  // Once the holder lets go, the writer that waits gets in.
  auto waiting = std::async(std::launch::async, [&] {
    return run("add-view " + project + " --name v --camera " + cam + " --wait 60", "waiting");
  });
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  { auto released = std::move(held).value(); }
  const CliRun added = waiting.get();
  EXPECT_EQ(added.status, 0) << added.err;
  EXPECT_EQ(manifest()["views"].size(), 1u);
}

TEST_F(ProjectCli, OutputsInsideAProjectAreRefused) {
  ASSERT_EQ(run("new --mesh " + cube + " -o " + project).status, 0);
  const std::string cam = write("tiny.json", tinyCamera(2, 1.5, 3));
  const std::string png = image("tiny.png", noise(16, 12, 7));
  ASSERT_EQ(run("add-view " + project + " --name v --camera " + cam + " --image " + png).status, 0);
  // The issue's case: a render over the view's own image sidecar.
  const std::string sidecar =
      sidecars + "/" + manifest()["views"][0]["image"]["file"].get<std::string>();
  const std::string folder = fs::canonical(sidecars).string();
  const std::vector<std::string> inside = {"is inside the sidecar folder " + folder};
  expectRefused("render " + project + " --camera " + cam + " -o " + sidecar, sidecar, inside);
  const std::string fresh = sidecars + "/new.png";
  expectRefused("render " + project + " --camera " + cam + " -o " + fresh, fresh, inside);
  fs::create_directory_symlink(sidecars, dir / "link");
  const std::string viaLink = (dir / "link" / "new.png").string();
  expectRefused("render " + project + " --camera " + cam + " -o " + viaLink, viaLink, inside);
  expectRefused("charts " + cube + " -o " + fresh, fresh, inside);
  expectRefused("synth --mesh " + cube + " --material plastic --camera " + cam + " -o " + fresh,
                fresh, inside);
  const std::string nested = sidecars + "/q.aspect";
  expectRefused("new --mesh " + cube + " -o " + nested, nested, inside);
  expectRefused("render " + project + " --camera " + cam + " -o " + project, project,
                {"is the manifest of a project"});
  CliRun fine = run("render " + project + " --camera " + cam + " -o " + (dir / "o.png").string());
  EXPECT_EQ(fine.status, 0) << fine.err;
}

TEST_F(ProjectCli, ASymlinkedManifestIsFollowed) {
  fs::create_directory(dir / "real");
  const std::string target = (dir / "real" / "p.aspect").string();
  ASSERT_EQ(run("new --mesh " + cube + " -o " + target).status, 0);
  fs::create_symlink("real/p.aspect", project);
  const std::string cam = write("tiny.json", tinyCamera(2, 1.5, 3));
  const std::string png = image("tiny.png", noise(16, 12, 7));
  CliRun added = run("add-view " + project + " --name v --camera " + cam + " --image " + png);
  ASSERT_EQ(added.status, 0) << added.err;
  EXPECT_TRUE(fs::is_symlink(project));
  EXPECT_FALSE(fs::exists(sidecars));
  EXPECT_EQ(json::parse(readBytes(target))["views"].size(), 1u);
  CliRun rendered =
      run("render " + project + " --camera " + cam + " -o " + (dir / "o.png").string());
  EXPECT_EQ(rendered.status, 0) << rendered.err;
  CliRun replaced = run("new --mesh " + cube + " -o " + project + " --force");
  ASSERT_EQ(replaced.status, 0) << replaced.err;
  EXPECT_TRUE(fs::is_symlink(project));
  EXPECT_EQ(json::parse(readBytes(target))["views"].size(), 0u);
}

// ---- kill -9 at random moments of every command that writes a project ---------------------------

// Starts `aspect ARGS` (split at spaces; the tests' paths have none) with its output discarded.
pid_t spawnCli(const std::string& args) {
  std::vector<std::string> words = {ASPECT_CLI_PATH};
  std::istringstream in(args);
  for (std::string w; in >> w;) words.push_back(w);
  std::vector<char*> argv;
  for (std::string& w : words) argv.push_back(w.data());
  argv.push_back(nullptr);
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, 1, "/dev/null", O_WRONLY, 0);
  posix_spawn_file_actions_addopen(&actions, 2, "/dev/null", O_WRONLY, 0);
  pid_t pid = -1;
  if (posix_spawn(&pid, argv[0], &actions, nullptr, argv.data(), environ) != 0) pid = -1;
  posix_spawn_file_actions_destroy(&actions);
  return pid;
}

// The project as a test compares it: the manifest and every file of its folder and subfolders
// (the bake's cache/), byte for byte, by path relative to the folder; folders as "<folder>"; the
// lock file only by name (a killed holder leaves its line in it).
Tree projectFiles(const fs::path& manifestPath) {
  Tree tree;
  if (fs::exists(manifestPath)) tree["manifest"] = readBytes(manifestPath);
  const fs::path folder = aspect::project::sidecarFolder(manifestPath);
  if (fs::exists(folder))
    for (const auto& e : fs::recursive_directory_iterator(folder)) {
      const std::string name = fs::relative(e.path(), folder).string();
      tree[name] = e.is_directory()  ? std::string("<folder>")
                   : name == ".lock" ? std::string("<lock>")
                                     : readBytes(e.path());
    }
  return tree;
}

void restoreProject(const fs::path& manifestPath, const Tree& tree) {
  const fs::path folder = aspect::project::sidecarFolder(manifestPath);
  fs::remove(manifestPath);
  fs::remove_all(folder);
  for (const auto& e : fs::directory_iterator(manifestPath.parent_path()))  // killed saves' temps
    if (e.path().filename().string().rfind("." + manifestPath.filename().string() + ".tmp-", 0) ==
        0)
      fs::remove(e.path());
  fs::create_directory(folder);
  for (const auto& [name, bytes] : tree) {  // in path order: a folder before what it holds
    if (name == "manifest")
      std::ofstream(manifestPath, std::ios::binary) << bytes;
    else if (bytes == "<folder>")
      fs::create_directories(folder / name);
    else
      std::ofstream(folder / name, std::ios::binary) << (name == ".lock" ? "" : bytes);
  }
}

// Atomic writes' temporaries (".NAME.tmp-..."), and a bake's pages under their working names
// ("cache/image-new-N.EXT", renamed to their content's hash once written): a kill between the
// two leaves one, and the next bake removes it (compress::tidyCache).
bool isTemporaryName(const std::string& path) {
  const std::string name = fs::path(path).filename().string();
  if (name.rfind(".", 0) == 0 && name.find(".tmp-") != std::string::npos) return true;
  return fs::path(path).parent_path().filename() == "cache" && name.rfind("image-new-", 0) == 0;
}

struct KillOutcome {
  int before = 0, after = 0, litter = 0, finished = 0;
};

// A started command's timeline: when the lock file first named it (it holds the project from
// then on; -1 if that was never seen) and when it ended, in seconds from its start.
struct Timeline {
  double locked = -1, ended = -1;
  int status = -1;
};

// Waits for `pid`, watching the lock file for its line; kills it `killAfterLock` seconds after
// that line appears (or `killAt` seconds after `start`), if either is given and it still runs.
Timeline follow(pid_t pid, const fs::path& lockFile, std::chrono::steady_clock::time_point start,
                double killAt = -1, double killAfterLock = -1) {
  const std::string line = std::to_string(pid) + " ";
  auto since = [&] {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  };
  Timeline t;
  bool killed = false;
  for (;;) {
    int status = 0;
    const pid_t done = ::waitpid(pid, &status, WNOHANG);
    if (done == pid) {
      t.ended = since();
      t.status = status;
      return t;
    }
    if (done < 0) return t;
    if (t.locked < 0 && readBytes(lockFile).rfind(line, 0) == 0) t.locked = since();
    const bool due = (killAt >= 0 && since() >= killAt) ||
                     (killAfterLock >= 0 && t.locked >= 0 && since() >= t.locked + killAfterLock);
    if (due && !killed) {
      ::kill(pid, SIGKILL);
      killed = true;
    }
    std::this_thread::sleep_for(std::chrono::microseconds(500));
  }
}

// Runs `args`, which takes the project at `manifestPath` from `before` to `after`, `trials`
// times from `before`, killing it with SIGKILL at a random moment of its run. After each kill
// the project must be exactly `before` or exactly `after`, as the file `decidedBy` says (the
// manifest, or for a bake the cache's layout), in that file and every other of that state
// but for litter: temporaries and the other state's files, which the command, run again to the
// end, must clear away, leaving exactly `after`. Every tenth killed project is also rendered
// with `renderArgs` (a project without samples, as `new` makes, is refused for that alone).
//
// Most of a run is the start of the process (loading shared libraries); the project is touched
// only while the lock is held. So one kill in ten falls anywhere before the lock is taken and
// the others anywhere from taking it to the end, measured here first.
KillOutcome killAtRandom(const ProjectCli& t, const std::string& args, const fs::path& manifestPath,
                         const Tree& before, const Tree& after, const std::string& renderArgs,
                         int trials, const std::string& decidedBy = "manifest") {
  auto hasSamples = [](const Tree& tree) {
    return !json::parse(tree.at("manifest"))["views"].empty();
  };
  const fs::path lockFile = aspect::project::lockFilePath(manifestPath);
  auto temporaries = [&] {
    const std::string prefix = "." + manifestPath.filename().string() + ".tmp-";
    std::vector<std::string> found;
    for (const auto& e : fs::directory_iterator(manifestPath.parent_path()))
      if (e.path().filename().string().rfind(prefix, 0) == 0)
        found.push_back(e.path().filename().string());
    return found;
  };
  // The longest of three runs seen holding the lock. The lock file is polled, so a run that
  // holds the lock for a few milliseconds on a loaded machine can slip between two looks: such a
  // run is timed again (up to ten times in all), not counted.
  double startup = 0, locked = 0;
  int seen = 0;
  for (int i = 0; i < 10 && seen < 3; ++i) {
    restoreProject(manifestPath, before);
    const auto start = std::chrono::steady_clock::now();
    const Timeline run = follow(spawnCli(args), lockFile, start);
    EXPECT_TRUE(WIFEXITED(run.status) && WEXITSTATUS(run.status) == 0) << args;
    EXPECT_TRUE(projectFiles(manifestPath) == after) << args << ": not deterministic";
    if (run.locked < 0) continue;
    ++seen;
    startup = std::max(startup, run.locked);
    locked = std::max(locked, run.ended - run.locked);
  }
  EXPECT_EQ(seen, 3) << args << ": seen holding the lock in only " << seen << " of 10 runs";
  const char* seedText = std::getenv("ASPECT_KILL_SEED");
  const unsigned seed = seedText ? unsigned(std::strtoul(seedText, nullptr, 10)) : 20261217u;
  SCOPED_TRACE("kill moments from seed " + std::to_string(seed) +
               " (ASPECT_KILL_SEED repeats or varies them); " + args);
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> beforeLock(0.0, startup), withLock(0.0, 1.05 * locked);
  KillOutcome outcome;
  for (int trial = 0; trial < trials; ++trial) {
    restoreProject(manifestPath, before);
    const bool early = trial % 10 == 0;
    const double at = early ? beforeLock(rng) : withLock(rng);
    SCOPED_TRACE("trial " + std::to_string(trial) + ": killed " + std::to_string(at) + " s " +
                 (early ? "after the start" : "after taking the lock"));
    const pid_t pid = spawnCli(args);
    EXPECT_GT(pid, 0);
    if (pid <= 0) break;
    const Timeline run =
        follow(pid, lockFile, std::chrono::steady_clock::now(), early ? at : -1, early ? -1 : at);
    if (WIFEXITED(run.status)) {
      ++outcome.finished;
      EXPECT_EQ(WEXITSTATUS(run.status), 0);
    }

    const Tree now = projectFiles(manifestPath);
    const bool isAfter = now.count(decidedBy) && now.at(decidedBy) == after.at(decidedBy);
    const bool isBefore = now.count(decidedBy) && now.at(decidedBy) == before.at(decidedBy);
    EXPECT_TRUE(isBefore || isAfter) << decidedBy << " is neither the old nor the new one";
    if (!isBefore && !isAfter) break;
    const Tree& state = isAfter ? after : before;
    const Tree& other = isAfter ? before : after;
    for (const auto& [name, bytes] : state)
      EXPECT_TRUE(now.count(name) && now.at(name) == bytes) << name << " missing or changed";
    bool litter = !temporaries().empty();
    for (const auto& [name, bytes] : now) {
      if (state.count(name)) continue;
      litter = true;
      EXPECT_TRUE(isTemporaryName(name) || (other.count(name) && other.at(name) == bytes))
          << name << ": neither of the two projects' files nor a temporary";
    }
    ++(isAfter ? outcome.after : outcome.before);
    outcome.litter += litter;
    auto loaded = aspect::project::Project::load(manifestPath);
    EXPECT_TRUE(loaded.ok()) << loaded.error().message;
    if (trial % 10 == 0) {
      const CliRun r = t.run(renderArgs, "render");
      if (hasSamples(state))
        EXPECT_EQ(r.status, 0) << r.err;
      else
        EXPECT_TRUE(r.status == 2 && contains(r.err, "has no samples yet")) << r.err;
    }
    if (litter) {  // the next writer clears it away
      const CliRun again = t.run(args, "again");
      EXPECT_EQ(again.status, 0) << again.err;
      EXPECT_TRUE(projectFiles(manifestPath) == after) << "not exactly the new project";
      EXPECT_TRUE(temporaries().empty()) << ::testing::PrintToString(temporaries());
    }
    if (::testing::Test::HasFailure()) break;  // one failed trial says it; the seed repeats it
  }
  std::printf(
      "[ kill -9  ] %s: %d kills: %d left the project as before, %d as after (%d had already "
      "finished), %d left litter the next run cleared; the command starts in up to %.2f s and "
      "then holds the lock for up to %.2f s\n",
      args.substr(0, args.find(' ')).c_str(), trials, outcome.before, outcome.after,
      outcome.finished, outcome.litter, startup, locked);
  return outcome;
}

// 100 kills each; ASPECT_KILL_TRIALS sets another count (.ci/run makes 30 to fit its budget).
int killTrials() {
  const char* text = std::getenv("ASPECT_KILL_TRIALS");
  const int n = text ? std::atoi(text) : 0;
  return n > 0 ? n : 100;
}

TEST_F(ProjectCli, KillNineDuringAddViewLosesNothing) {
  ASSERT_EQ(run("new --mesh " + cube + " -o " + project).status, 0);
  const std::string camA = write("a.json", tinyCamera(2, 1.5, 3));
  const std::string camB = write("b.json", tinyCamera(-3, 1, 2));
  const std::string pngA = image("a.png", noise(16, 12, 1)),
                    pngB = image("b.png", noise(16, 12, 2));
  ASSERT_EQ(run("add-view " + project + " --name a --camera " + camA + " --image " + pngA).status,
            0);
  const Tree before = projectFiles(project);
  // --replace, so that a run after a kill that came too late (the view is there) still succeeds.
  const std::string args =
      "add-view " + project + " --name b --camera " + camB + " --image " + pngB + " --replace";
  CliRun added = run(args);
  ASSERT_EQ(added.status, 0) << added.err;
  const Tree after = projectFiles(project);
  ASSERT_NE(before, after);
  const std::string render =
      "render " + project + " --camera " + camA + " -o " + (dir / "o.png").string();
  const KillOutcome outcome =
      killAtRandom(*this, args, project, before, after, render, killTrials());
  EXPECT_GT(outcome.before, 0)
      << "no kill came early enough: the kill moments do not cover the run";
  EXPECT_GT(outcome.after, 0) << "no kill came late enough";
}

TEST_F(ProjectCli, KillNineDuringNewForceLosesNothing) {
  ASSERT_EQ(run("new --mesh " + cube + " -o " + project).status, 0);
  const std::string cam = write("a.json", tinyCamera(2, 1.5, 3));
  const std::string png = image("a.png", noise(16, 12, 1));
  ASSERT_EQ(run("add-view " + project + " --name a --camera " + cam + " --image " + png).status, 0);
  const Tree before = projectFiles(project);
  const std::string other = write("other.obj", readBytes(cube) + "# another mesh file\n");
  const std::string args = "new --mesh " + other + " -o " + project + " --force";
  CliRun made = run(args);
  ASSERT_EQ(made.status, 0) << made.err;
  const Tree after = projectFiles(project);
  ASSERT_NE(before, after);
  const std::string render =
      "render " + project + " --camera " + cam + " -o " + (dir / "o.png").string();
  const KillOutcome outcome =
      killAtRandom(*this, args, project, before, after, render, killTrials());
  EXPECT_GT(outcome.before, 0) << "no kill came early enough";
  EXPECT_GT(outcome.after, 0) << "no kill came late enough";
}

// A bake replaces the project's cache: killed at any moment, the cache holds the old bake or the
// new one, whole (its pages are written before the layout that names them); the next bake
// removes the pages and temporaries a kill left.
TEST_F(ProjectCli, KillNineDuringBakeLosesNothing) {
  ASSERT_EQ(run("new --mesh " + cube + " -o " + project).status, 0);
  const std::string cam = write("a.json", tinyCamera(2, 1.5, 3));
  const std::string png = image("a.png", noise(16, 12, 1));
  ASSERT_EQ(run("add-view " + project + " --name a --camera " + cam + " --image " + png).status, 0);
  ASSERT_EQ(run("bake " + project + " --cells 4 --directions 3").status, 0);
  const Tree before = projectFiles(project);
  const std::string args = "bake " + project + " --cells 6 --directions 5";
  CliRun baked = run(args);
  ASSERT_EQ(baked.status, 0) << baked.err;
  const Tree after = projectFiles(project);
  ASSERT_NE(before.at("cache/image.json"), after.at("cache/image.json"));
  ASSERT_EQ(before.at("manifest"), after.at("manifest"));
  const std::string render = "render " + project + " --camera " + cam +
                             " --method image --cells 6 --directions 5 -o " +
                             (dir / "o.png").string();
  const KillOutcome outcome =
      killAtRandom(*this, args, project, before, after, render, killTrials(), "cache/image.json");
  EXPECT_GT(outcome.before, 0) << "no kill came early enough";
  EXPECT_GT(outcome.after, 0) << "no kill came late enough";
}

TEST_F(ProjectCli, HelpForEachCommand) {
  const std::pair<const char*, const char*> commands[] = {{"new", "--force"},
                                                          {"add-view", "--replace"},
                                                          {"render", "--samples-per-direction"},
                                                          {"export", "--quality"}};
  for (const auto& [command, option] : commands) {
    CliRun r = run(std::string(command) + " --help");
    EXPECT_EQ(r.status, 0) << command << ": " << r.err;
    EXPECT_TRUE(contains(r.out, option)) << r.out;
  }
}

// aspect bake keeps the image representation in the project; render --method image and --gpu
// use it while it is fresh, and a stale or damaged one is rebuilt, never drawn.
TEST_F(ProjectCli, ABakeIsUsedUntilItsSamplesChangeAndNeverWhenDamaged) {
  ASSERT_EQ(run("new --mesh " + cube + " -o " + project).status, 0);
  const std::string front = write("front.json", kFront), side = write("side.json", kSide);
  ASSERT_EQ(run("add-view " + project + " --name front --camera " + front + " --image " +
                image("front.png", noise(kWidth, kHeight, 1)))
                .status,
            0);
  const fs::path layout = fs::path(sidecars) / "cache" / "image.json";
  CliRun baked = run("bake " + project + " --cells 6 --directions 5");
  ASSERT_EQ(baked.status, 0) << baked.err;
  EXPECT_TRUE(fs::is_regular_file(layout)) << baked.out;
  EXPECT_TRUE(contains(baked.out, "pixels")) << baked.out;
  CliRun again = run("bake " + project + " --cells 6 --directions 5");
  ASSERT_EQ(again.status, 0) << again.err;
  EXPECT_TRUE(contains(again.out, "up to date")) << again.out;

  const std::string cpu = (dir / "cpu.png").string(), gpu = (dir / "gpu.png").string();
  CliRun image = run("render " + project + " --camera " + front +
                     " --method image --cells 6 --directions 5 -o " + cpu);
  ASSERT_EQ(image.status, 0) << image.err;
  EXPECT_TRUE(contains(image.out, "the project's bake")) << image.out;
  // Other settings are another bake: baked on the spot, the cache left alone.
  CliRun other = run("render " + project + " --camera " + front +
                     " --method image --cells 4 --directions 5 -o " + cpu + ".other.png");
  ASSERT_EQ(other.status, 0) << other.err;
  EXPECT_TRUE(contains(other.out, "stale")) << other.out;

  CliRun drawn =
      run("render " + project + " --camera " + front + " --gpu --cells 6 --directions 5 -o " + gpu);
  if (drawn.status == 0) {
    EXPECT_TRUE(contains(drawn.out, "OpenGL")) << drawn.out;
    CliRun eval = run("eval " + gpu + " " + cpu + " --margin 1 --json");
    ASSERT_EQ(eval.status, 0) << eval.err;
    EXPECT_GE(psnrOf(eval), 40.0) << eval.out;
  } else {
    EXPECT_TRUE(contains(drawn.err, "EGL")) << drawn.err;  // no OpenGL here: said so
  }
  expectRefused("render " + project + " --camera " + front + " --gpu --method lwr -o " + gpu,
                "--gpu", {"--method lwr"});
  expectRefused("bake " + project + " --format jpeg --quality 0", "--quality", {"1 to 100"});

  // A page that no longer matches its hash is not drawn; bake rebuilds it.
  fs::path page;
  for (const auto& entry : fs::directory_iterator(layout.parent_path()))
    if (entry.path().filename().string().rfind("image-", 0) == 0) page = entry.path();
  ASSERT_FALSE(page.empty());
  std::ofstream(page, std::ios::binary | std::ios::trunc) << "not an image";
  CliRun damaged = run("render " + project + " --camera " + front +
                       " --method image --cells 6 --directions 5 -o " + cpu);
  ASSERT_EQ(damaged.status, 0) << damaged.err;
  EXPECT_TRUE(contains(damaged.out, "not used")) << damaged.out;
  CliRun rebuilt = run("bake " + project + " --cells 6 --directions 5");
  ASSERT_EQ(rebuilt.status, 0) << rebuilt.err;
  EXPECT_TRUE(contains(rebuilt.out, "baking again")) << rebuilt.out;

  // New samples make the bake stale.
  ASSERT_EQ(run("add-view " + project + " --name side --camera " + side + " --image " +
                this->image("side.png", noise(kWidth, kHeight, 2)))
                .status,
            0);
  CliRun stale = run("render " + project + " --camera " + side +
                     " --method image --cells 6 --directions 5 -o " + cpu);
  ASSERT_EQ(stale.status, 0) << stale.err;
  EXPECT_TRUE(contains(stale.out, "stale")) << stale.out;
  EXPECT_TRUE(fs::is_regular_file(layout));  // a reader leaves the cache alone
}

// A bake after a new view keeps the charts the view did not touch from the stale cache, and
// stores exactly what a bake from scratch (--force) stores, for each lossless page format.
TEST_F(ProjectCli, ABakeAfterANewViewKeepsTheChartsItDidNotTouch) {
  ASSERT_EQ(run("new --mesh " + cube + " -o " + project).status, 0);
  const std::string front = write("front.json", kFront), side = write("side.json", kSide);
  ASSERT_EQ(run("add-view " + project + " --name front --camera " + front + " --image " +
                image("front.png", noise(kWidth, kHeight, 1)))
                .status,
            0);
  const fs::path cache = fs::path(sidecars) / "cache";
  // "(B charts baked, K kept from the previous bake)"
  auto chartsOf = [](const std::string& out) {
    std::smatch m;
    const std::regex counts(R"(\((\d+) charts baked, (\d+) kept from the previous bake\))");
    EXPECT_TRUE(std::regex_search(out, m, counts)) << out;
    return m.size() == 3 ? std::pair(std::stoi(m[1]), std::stoi(m[2])) : std::pair(-1, -1);
  };
  for (const char* format : {"exr", "png"}) {
    SCOPED_TRACE(format);
    const std::string bake = "bake " + project + " --format " + std::string(format);
    CliRun first = run(bake + " --force");
    ASSERT_EQ(first.status, 0) << first.err;
    EXPECT_EQ(chartsOf(first.out).second, 0) << first.out;
    const std::string view = std::string("side-") + format;
    ASSERT_EQ(run("add-view " + project + " --name " + view + " --camera " + side + " --image " +
                  image(view + ".png", noise(kWidth, kHeight, format[0] == 'e' ? 2 : 3)))
                  .status,
              0);
    CliRun updated = run(bake);
    ASSERT_EQ(updated.status, 0) << updated.err;
    const auto [baked, kept] = chartsOf(updated.out);
    EXPECT_GT(kept, 0) << updated.out;
    EXPECT_GT(baked, 0) << updated.out;
    const Tree incremental = snapshotTree(cache);
    CliRun scratch = run(bake + " --force");
    ASSERT_EQ(scratch.status, 0) << scratch.err;
    EXPECT_EQ(chartsOf(scratch.out).second, 0) << scratch.out;
    EXPECT_TRUE(snapshotTree(cache) == incremental) << "the cache differs from a bake from scratch";
  }
}

}  // namespace

// The editor's command-line twins: show, paint, set, rename-view, remove-view.
TEST_F(ProjectCli, PaintedStrokesBecomeTheViewsSamplesAndLayersHideAndShow) {
  ASSERT_EQ(run("new --mesh " + cube + " -o " + project).status, 0);
  const std::string cam = write("front.json", kFront);
  ImageRGBA grey(kWidth, kHeight);
  for (size_t i = 0; i < grey.pixels.size(); i += 4) {
    grey.pixels[i] = grey.pixels[i + 1] = grey.pixels[i + 2] = 0.2f;
    grey.pixels[i + 3] = 1.0f;
  }
  const std::string png = image("grey.png", grey);
  ASSERT_EQ(run("add-view " + project + " --name front --camera " + cam + " --image " + png).status,
            0);
  // A red stroke across the middle of the view (where the cube is).
  const std::string strokes = write("strokes.json", R"([{"colour": [1, 0, 0], "radius": 4,
      "hardness": 1, "points": [[20, 24], [44, 24]]}])");
  CliRun painted = run("paint " + project + " --view front --strokes " + strokes);
  ASSERT_EQ(painted.status, 0) << painted.err;
  EXPECT_TRUE(contains(painted.out, "1 strokes painted")) << painted.out;

  CliRun shown = run("show " + project + " --json");
  ASSERT_EQ(shown.status, 0) << shown.err;
  const json j = json::parse(shown.out);
  EXPECT_EQ(j["views"][0]["paint"], true);
  EXPECT_EQ(j["views"][0]["paint_visible"], true);
  EXPECT_GT(j["samples"].get<long>(), 0);
  const std::string paintFile = manifest()["views"][0]["paint"]["file"].get<std::string>();
  EXPECT_EQ(paintFile.rfind("paint-", 0), 0u);
  EXPECT_TRUE(fs::is_regular_file(fs::path(sidecars) / paintFile));

  // k = 1 at the view: red along the stroke, the image's grey beside it.
  auto renderAt = [&](const std::string& name) {
    const std::string out = (dir / name).string();
    CliRun r = run("render " + project + " --camera " + cam + " -k 1 -o " + out);
    EXPECT_EQ(r.status, 0) << r.err;
    return aspect::io::readImage(out).value();
  };
  const ImageRGBA withPaint = renderAt("painted.png");
  EXPECT_GT(withPaint.at(32, 24)[0], 0.9f);
  EXPECT_LT(withPaint.at(32, 24)[1], 0.05f);
  EXPECT_NEAR(withPaint.at(32, 34)[0], 0.2f, 0.02f);

  // Hidden, the paint stays in the project but leaves the samples; shown again, it is back.
  ASSERT_EQ(run("set " + project + " --view front --paint hidden").status, 0);
  EXPECT_EQ(manifest()["views"][0]["paint_visible"], false);
  EXPECT_EQ(manifest()["views"][0]["paint"]["file"], paintFile);
  EXPECT_NEAR(renderAt("hidden.png").at(32, 24)[0], 0.2f, 0.02f);
  ASSERT_EQ(run("set " + project + " --view front --paint shown -k 3 --yiq on").status, 0);
  EXPECT_EQ(manifest()["settings"]["samples_per_direction"], 3);
  EXPECT_EQ(manifest()["settings"]["yiq"], true);
  EXPECT_GT(renderAt("again.png").at(32, 24)[0], 0.9f);

  ASSERT_EQ(run("rename-view " + project + " --name front --to face").status, 0);
  EXPECT_EQ(manifest()["views"][0]["name"], "face");
  expectRefused("rename-view " + project + " --name front --to x", project, {"no view named"});
  expectRefused("paint " + project + " --view face --strokes " + write("bad.json", "[{}]"),
                "bad.json", {"stroke 0"});
  ASSERT_EQ(run("remove-view " + project + " --name face").status, 0);
  EXPECT_EQ(manifest()["views"].size(), 0u);
  EXPECT_FALSE(fs::exists(fs::path(sidecars) / paintFile));  // no manifest names it now
}

// The report's nine fish views as presets: one by name, or all nine, framed on the project's
// surface; the fish's own presets are its drawings' cameras (tests/core/camera).
TEST_F(ProjectCli, PresetViewsAreAddedByNameOrAllNine) {
  ASSERT_EQ(run("new --mesh " + cube + " -o " + project).status, 0);
  CliRun one = run("add-view " + project + " --preset left-up --width 64 --height 48");
  ASSERT_EQ(one.status, 0) << one.err;
  EXPECT_EQ(manifest()["views"][0]["name"], "left-up");
  EXPECT_EQ(manifest()["views"][0]["camera"]["width"], 64);
  expectRefused("add-view " + project + " --preset all", project, {"left-up", "--replace"});
  CliRun all = run("add-view " + project + " --preset all --replace");
  ASSERT_EQ(all.status, 0) << all.err;
  EXPECT_TRUE(contains(all.out, "9 preset views")) << all.out;
  const json views = manifest()["views"];
  ASSERT_EQ(views.size(), 9u);
  EXPECT_EQ(views[0]["name"], "top");
  EXPECT_EQ(views[8]["name"], "right-down");
  EXPECT_EQ(views[3]["camera"]["width"], 1024);
  // A preset with an image is captured as any view is.
  ImageRGBA grey(64, 48);
  for (size_t i = 0; i < grey.pixels.size(); ++i) grey.pixels[i] = i % 4 == 3 ? 1.0f : 0.3f;
  const std::string png = image("grey.png", grey);
  CliRun imported = run("add-view " + project + " --preset front --name front64 --width 64 " +
                        "--height 48 --image " + png);
  EXPECT_EQ(imported.status, 0) << imported.err;
  expectRefused("add-view " + project + " --preset sideways", "sideways", {"not a preset"});
  expectRefused("add-view " + project + " --name x", "add-view", {"--camera", "--preset"});
  EXPECT_NE(run("add-view " + project + " --preset top --camera c.json").status, 0);
}

// An image that sits a little off is fitted by changing the camera, never the image: moved by
// --offset, or solved from picked points (--points), on add-view and on set.
TEST_F(ProjectCli, AViewsCameraIsFittedToItsImageByAlignmentOrPickedPoints) {
  ASSERT_EQ(run("new --mesh " + cube + " -o " + project).status, 0);
  const std::string cam = write("front.json", kFront);
  const ImageRGBA input = noise(kWidth, kHeight, 3);
  const std::string png = image("front.png", input);
  ASSERT_EQ(run("add-view " + project + " --name front --camera " + cam + " --image " + png).status,
            0);
  CliRun moved = run("set " + project + " --view front --offset 4,0");
  ASSERT_EQ(moved.status, 0) << moved.err;
  // Seen from the old camera, the image has moved 4 pixels right: each pixel shows what was
  // 4 pixels to its left.
  const std::string out = (dir / "old-camera.png").string();
  ASSERT_EQ(run("render " + project + " --camera " + cam + " -k 1 -o " + out).status, 0);
  const ImageRGBA rendered = aspect::io::readImage(out).value();
  int covered = 0, agree = 0;
  for (int y = 2; y < kHeight - 2; ++y)
    for (int x = 8; x < kWidth - 2; ++x) {
      if (rendered.at(x, y)[3] < 1.0f || rendered.at(x - 6, y)[3] < 1.0f ||
          rendered.at(x + 2, y)[3] < 1.0f)
        continue;  // away from the silhouette
      ++covered;
      bool same = true;
      for (int c = 0; c < 3; ++c)
        same = same && std::abs(srgb8(rendered.at(x, y)[c]) - srgb8(input.at(x - 4, y)[c])) <= 2;
      agree += same;
    }
  EXPECT_GT(covered, 200);
  EXPECT_GT(agree, covered * 9 / 10) << agree << " of " << covered;

  // Points picked on the image and the surface solve the camera from a rough one.
  const aspect::camera::Camera truth = aspect::camera::Camera::parse(kFront, "front").value();
  std::vector<aspect::camera::Correspondence> points;
  for (const Vec3& world : {Vec3(0.5, 0.5, 0.5), Vec3(-0.5, 0.4, 0.6), Vec3(0.6, -0.5, 0.4),
                            Vec3(-0.4, -0.6, 0.5), Vec3(0.5, 0.6, -0.4), Vec3(0.6, -0.4, -0.5)})
    points.push_back({truth.project(world).value(), world});
  const std::string picked = write("points.json", aspect::camera::correspondencesToJson(points));
  const std::string rough = write(
      "rough.json", R"({"width": 64, "height": 48, "eye": [2.2, 1.3, 3.3], "target": [0.1, 0, 0],
        "up": [0, 1, 0], "fov_y_deg": 46})");
  CliRun solved = run("add-view " + project + " --name solved --camera " + rough + " --points " +
                      picked + " --image " + png);
  ASSERT_EQ(solved.status, 0) << solved.err;
  EXPECT_TRUE(contains(solved.out, "camera solved from 6 points: 0.00 pixels RMS")) << solved.out;
  const auto camera =
      aspect::camera::Camera::fromJson(manifest()["views"][1]["camera"], "manifest").value();
  EXPECT_LT((camera.position() - truth.position()).norm(), 1e-3);

  expectRefused("set " + project + " --view front --points " + write("few.json", "[]"), "few.json",
                {"at least 4"});
  expectRefused("set " + project + " --offset 1,2", "--view");
  expectRefused("set " + project + " --view front --camera " +
                    write("big.json", R"({"width": 640, "height": 480, "eye": [2, 1.5, 3],
                      "target": [0, 0, 0], "up": [0, 1, 0], "fov_y_deg": 40})"),
                project, {"view \"front\" has an image of 64x48 pixels", "got 640x480"});
}
