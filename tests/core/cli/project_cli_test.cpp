// aspect new, add-view and render as a user meets them: a project made on the unit cube, views
// added from images written here, renders read back; bad input refused with exit status 2, one
// line on stderr naming the file, and nothing on disk written or changed.
//
// Every run of the binary costs a few tenths of a second (mostly loading OpenImageIO's shared
// libraries), so each test makes as few runs as its checks need.

#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <future>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>
#include <random>
#include <regex>
#include <string>
#include <utility>
#include <vector>

#include "aspect/io/image_io.h"
#include "cli_run.h"
#include "test_meshes.h"

namespace {

namespace fs = std::filesystem;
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
Tree snapshotTree(const fs::path& root) {
  Tree tree;
  for (const auto& entry : fs::recursive_directory_iterator(root)) {
    const std::string name = fs::relative(entry.path(), root).string();
    tree[name] = entry.is_directory() ? std::string("<folder>") : readBytes(entry.path());
  }
  return tree;
}

std::vector<std::string> folderListing(const fs::path& folder) {
  std::vector<std::string> names;
  for (const auto& entry : fs::directory_iterator(folder))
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
  EXPECT_EQ(listing.size(), 5u) << ::testing::PrintToString(listing);  // mesh, 2 images, 2 samples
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
         const size_t at = text.find("\"version\": 1");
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
  for (Case& c : cases) {
    checkRefusal(c.result.get(), c.args, c.named, {c.problem});
    EXPECT_TRUE(snapshotTree(c.folder) == c.before) << c.args << ": files written or changed";
  }
  EXPECT_EQ(readBytes(project), manifestText);  // the original is untouched
}

TEST_F(ProjectCli, HelpForEachCommand) {
  const std::pair<const char*, const char*> commands[] = {
      {"new", "--force"}, {"add-view", "--replace"}, {"render", "--samples-per-direction"}};
  for (const auto& [command, option] : commands) {
    CliRun r = run(std::string(command) + " --help");
    EXPECT_EQ(r.status, 0) << command << ": " << r.err;
    EXPECT_TRUE(contains(r.out, option)) << r.out;
  }
}

}  // namespace
