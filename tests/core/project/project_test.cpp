#include "aspect/project/project.h"

#include <gtest/gtest.h>

#include <sys/stat.h>
#include <unistd.h>
#include <Eigen/Geometry>
#include <chrono>
#include <cstring>
#include <fstream>
#include <functional>
#include <limits>
#include <nlohmann/json.hpp>
#include <optional>
#include <random>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "test_meshes.h"

namespace aspect::project {
namespace {

namespace fs = std::filesystem;
using camera::Camera;
using nlohmann::json;
using samples::Sample;

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

void spit(const fs::path& p, std::string_view bytes) {
  std::ofstream out(p, std::ios::binary | std::ios::trunc);
  out.write(bytes.data(), std::streamsize(bytes.size()));
  ASSERT_TRUE(out.good()) << p;
}

std::set<std::string> filesIn(const fs::path& dir) {
  std::set<std::string> names;
  for (const auto& e : fs::directory_iterator(dir)) names.insert(e.path().filename().string());
  return names;
}

ino_t inodeOf(const fs::path& p) {
  struct stat info {};
  EXPECT_EQ(::stat(p.c_str(), &info), 0) << p;
  return info.st_ino;
}

std::string_view bytesOf(const std::vector<Sample>& samples) {
  return {reinterpret_cast<const char*>(samples.data()), samples.size() * sizeof(Sample)};
}

// Samples with every field varied, including bit patterns a lossy round trip would change
// (-0, denormals, large and negative colours). Directions are arbitrary codes: the project
// stores them and never decodes them.
std::vector<Sample> makeSamples(samples::SourceId source, int n, uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> unit(0.0f, 1.0f), colour(-0.5f, 40.0f);
  std::vector<Sample> out(static_cast<size_t>(n));
  for (int i = 0; i < n; ++i) {
    Sample& x = out[size_t(i)];
    x.chart = rng() % 5000;
    x.s = unit(rng);
    x.t = unit(rng);
    x.direction = rng();
    x.rgb[0] = colour(rng);
    x.rgb[1] = colour(rng);
    x.rgb[2] = colour(rng);
    x.source = source;
  }
  if (n > 1) {
    out[0].s = -0.0f;
    out[1].rgb[2] = std::numeric_limits<float>::denorm_min();
  }
  return out;
}

Camera lookAtCamera() {
  return Camera::lookAt({3, 2, 5}, {0.2, -0.1, 0.3}, {0, 1, 0}, 40, 640, 480).value();
}
Camera orthographicCamera() {
  return Camera::orthographicLookAt({-2, 4, 1}, {0.5, 0, -0.5}, {0, 0, 1}, 3.5, 300, 200).value();
}
Camera kRtCamera() {  // skew and an off-centre principal point: written as K/R/t
  Mat3 K;
  K << 812.5, 1.5, 331.0, 0, 790.25, 245.5, 0, 0, 1;
  const Mat3 R = Eigen::AngleAxisd(0.7, Vec3(0.3, -1.0, 0.4).normalized()).toRotationMatrix();
  return Camera::fromKRt(K, R, Vec3(0.4, -0.2, 6.0), 640, 500).value();
}
Camera pCamera() {
  camera::Mat34 P;
  P << 700, 3, 320, 10, -2, 690, 240, -5, 0.01, 0.02, 1, 4;
  return Camera::fromP(P, 640, 480).value();
}
Camera orthographicKRtCamera() {
  const json j = {{"width", 200},
                  {"height", 100},
                  {"orthographic", true},
                  {"K", {{50.0, 0.0, 90.0}, {0.0, 50.0, 55.0}, {0.0, 0.0, 1.0}}},
                  {"R", {{1.0, 0.0, 0.0}, {0.0, 0.0, -1.0}, {0.0, 1.0, 0.0}}},
                  {"t", {0.1, 0.2, 3.0}}};
  return Camera::fromJson(j, "test").value();
}

void expectSameCamera(const Camera& a, const Camera& b) {
  EXPECT_EQ(a.width(), b.width());
  EXPECT_EQ(a.height(), b.height());
  EXPECT_EQ(a.orthographic(), b.orthographic());
  // The tolerances of the camera's own JSON round trip (camera_test.cpp).
  EXPECT_LT((a.K() - b.K()).cwiseAbs().maxCoeff(), 1e-9 * a.K().cwiseAbs().maxCoeff());
  EXPECT_LT((a.cameraFromWorldRotation() - b.cameraFromWorldRotation()).cwiseAbs().maxCoeff(),
            1e-12);
  EXPECT_LT((a.cameraFromWorldTranslation() - b.cameraFromWorldTranslation()).norm(), 1e-12);
}

// A temporary folder per test, removed afterwards.
class ProjectTest : public ::testing::Test {
 protected:
  fs::path dir;
  fs::path manifest;  // dir/fish.aspect
  fs::path sidecars;  // dir/fish.aspect.d
  fs::path meshSource;

  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir = fs::temp_directory_path() / ("aspect_project_" + std::to_string(::getpid()) + "_" +
                                       info->test_suite_name() + "_" + info->name());
    fs::remove_all(dir);
    fs::create_directories(dir);
    manifest = dir / "fish.aspect";
    sidecars = dir / "fish.aspect.d";
    meshSource = dir / "input" / "Cube.OBJ";
    fs::create_directories(meshSource.parent_path());
    fs::copy_file(test::examplePath("cube.obj"), meshSource);
  }
  void TearDown() override { fs::remove_all(dir); }

  fs::path writeInput(const std::string& name, std::string_view bytes) {
    const fs::path p = dir / "input" / name;
    spit(p, bytes);
    return p;
  }

  // Four views: every camera form, two sharing one image, one without image or samples.
  Project sampleProject() {
    Project p = Project::create(meshSource).value();
    p.settings() = Settings{1000, 4, true};
    const fs::path photo = writeInput("Photo.PNG", std::string("\x89PNG\r\n\x1a\n\0\0 top", 14));
    const fs::path other = writeInput("side.exr", std::string("v/1\x01\0side image", 15));

    View* top = p.addView("top", lookAtCamera()).value();
    top->image = photo;
    top->weight = 0.25f;
    top->samples = makeSamples(top->source, 500, 1);

    View* side = p.addView("side-2", kRtCamera()).value();
    side->image = other;
    side->weight = 2.5f;
    side->paint = writeInput("strokes.png", std::string("\x89PNG\r\n\x1a\n\0\0 paint", 16));
    side->imageVisible = false;
    side->samples = makeSamples(side->source, 77, 2);

    View* ortho = p.addView("ortho_1.a", orthographicCamera()).value();
    ortho->image = photo;  // the same picture from another camera: one sidecar
    ortho->weight = 0.0f;
    ortho->samples = makeSamples(ortho->source, 3, 3);

    p.addView("P", pCamera()).value()->paintVisible = false;  // a camera to paint from later
    p.addView("orthoK", orthographicKRtCamera()).value()->weight = 0.1f;
    return p;
  }

  json readManifest() { return json::parse(slurp(manifest)); }
  void writeManifest(const json& j) { spit(manifest, j.dump(2)); }
  void editManifest(const std::function<void(json&)>& edit) {
    json j = readManifest();
    edit(j);
    writeManifest(j);
  }
  fs::path samplesFileOf(size_t view) {
    return sidecars / readManifest()["views"][view]["samples"]["file"].get<std::string>();
  }

  // Message prefixes: the manifest, or a file in the sidecar folder, as the caller spelled them.
  std::string inManifest() const { return manifest.string() + ": "; }
  std::string inSidecars(const std::string& file = "") const { return (sidecars / file).string(); }

  // Saves the sample project, applies `damage`, and expects load() to refuse with a message
  // that starts with `prefix` and contains each of `parts`.
  void expectRefusedAfter(const std::function<void()>& damage, const std::string& prefix,
                          std::initializer_list<std::string> parts) {
    Project p = sampleProject();
    ASSERT_TRUE(p.save(manifest).ok());
    damage();
    auto loaded = Project::load(manifest);
    ASSERT_FALSE(loaded.ok());
    const std::string& message = loaded.error().message;
    EXPECT_EQ(message.rfind(prefix, 0), 0u) << "\"" << prefix << "\" does not start: " << message;
    for (const std::string& part : parts)
      EXPECT_NE(message.find(part), std::string::npos) << "\"" << part << "\" not in: " << message;
  }
};

// ---- Helpers -----------------------------------------------------------------------------------

TEST(ContentHash, IsFnv1a64) {  // reference values of the published FNV-1a test suite
  EXPECT_EQ(contentHash(""), 0xcbf29ce484222325ull);
  EXPECT_EQ(contentHash("a"), 0xaf63dc4c8601ec8cull);
  EXPECT_EQ(contentHash("foobar"), 0x85944171f73967e8ull);
}

TEST(ContentHash, HexIsSixteenLowercaseDigits) {
  EXPECT_EQ(hashHex(0), "0000000000000000");
  EXPECT_EQ(hashHex(0x0123456789abcdefull), "0123456789abcdef");
  EXPECT_EQ(hashHex(~0ull), "ffffffffffffffff");
}

TEST(SidecarFolder, AppendsDotD) {
  EXPECT_EQ(sidecarFolder("dir/fish.aspect"), fs::path("dir/fish.aspect.d"));
  EXPECT_EQ(sidecarFolder("fish"), fs::path("fish.d"));
}

TEST(ViewNames, CharactersAndLength) {
  EXPECT_TRUE(isValidViewName("Top_view-2.left"));
  EXPECT_TRUE(isValidViewName(std::string(64, 'a')));
  EXPECT_FALSE(isValidViewName(""));
  EXPECT_FALSE(isValidViewName(std::string(65, 'a')));
  EXPECT_FALSE(isValidViewName("top view"));
  EXPECT_FALSE(isValidViewName("a/b"));
  EXPECT_FALSE(isValidViewName("caf\xc3\xa9"));
}

// ---- Create and edit ---------------------------------------------------------------------------

TEST_F(ProjectTest, CreateRefusesAMissingMeshAndNamesIt) {
  const fs::path missing = dir / "no_such.obj";
  auto p = Project::create(missing);
  ASSERT_FALSE(p.ok());
  EXPECT_EQ(p.error().message.rfind(missing.string() + ": cannot open", 0), 0u)
      << p.error().message;
}

TEST_F(ProjectTest, CreateRefusesADevice) {
  auto p = Project::create("/dev/zero");
  ASSERT_FALSE(p.ok());
  EXPECT_EQ(p.error().message, "/dev/zero: is a device, not a mesh file");
}

TEST_F(ProjectTest, CreateRefusesAFolder) {
  auto p = Project::create(dir);
  ASSERT_FALSE(p.ok());
  EXPECT_NE(p.error().message.find(dir.string()), std::string::npos) << p.error().message;
}

TEST_F(ProjectTest, CreateKeepsAnAbsoluteNormalMeshPath) {
  auto p = Project::create(dir / "input" / ".." / "input" / "Cube.OBJ");
  ASSERT_TRUE(p.ok()) << p.error().message;
  EXPECT_TRUE(p->meshPath().is_absolute());
  EXPECT_EQ(p->meshPath(), meshSource);
  EXPECT_TRUE(p->views().empty());
  EXPECT_EQ(p->settings().directionBinTarget, 800);
  EXPECT_EQ(p->settings().samplesPerDirection, 1);
  EXPECT_FALSE(p->settings().yiq);
}

TEST_F(ProjectTest, AddViewChecksNamesAndNumbersSourcesFromOne) {
  Project p = Project::create(meshSource).value();
  auto a = p.addView("a", lookAtCamera());
  ASSERT_TRUE(a.ok());
  EXPECT_EQ((*a)->source, 1);
  EXPECT_EQ((*a)->weight, 1.0f);
  EXPECT_FALSE((*a)->image);
  EXPECT_EQ(p.addView("b", lookAtCamera()).value()->source, 2);
  EXPECT_EQ(p.addView("c", lookAtCamera()).value()->source, 3);

  auto duplicate = p.addView("b", kRtCamera());
  ASSERT_FALSE(duplicate.ok());
  EXPECT_NE(duplicate.error().message.find("\"b\""), std::string::npos);
  auto bad = p.addView("two words", kRtCamera());
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.error().message.find("\"two words\""), std::string::npos);
  EXPECT_FALSE(p.addView("", kRtCamera()).ok());
  EXPECT_EQ(p.views().size(), 3u);

  // 1 + the largest in use: a gap left by a removed view is not refilled while ids remain.
  EXPECT_TRUE(p.removeView("b"));
  EXPECT_FALSE(p.removeView("b"));
  EXPECT_EQ(p.findView("b"), nullptr);
  EXPECT_EQ(p.addView("d", lookAtCamera()).value()->source, 4);
  ASSERT_NE(p.findView("c"), nullptr);
  EXPECT_EQ(p.findView("c")->source, 3);
}

TEST_F(ProjectTest, AddViewTakesTheSmallestFreeIdWhenTheTopIsUsed) {
  Project p = Project::create(meshSource).value();
  p.addView("a", lookAtCamera()).value()->source = 65535;
  p.addView("b", lookAtCamera()).value()->source = 1;  // 1 + 65535 does not fit
  EXPECT_EQ(p.findView("b")->source, 1);
  EXPECT_EQ(p.addView("c", lookAtCamera()).value()->source, 2);
}

TEST_F(ProjectTest, AViewTakenOutGoesBackAsItWas) {
  Project p = Project::create(meshSource).value();
  for (const char* name : {"a", "b", "c"}) ASSERT_TRUE(p.addView(name, lookAtCamera()).ok());
  p.findView("b")->weight = 0.25f;
  EXPECT_FALSE(p.takeView("missing"));
  std::optional<View> b = p.takeView("b");
  ASSERT_TRUE(b);
  EXPECT_EQ(b->source, 2);
  EXPECT_EQ(p.views().size(), 2u);
  EXPECT_EQ(p.indexOf("c"), 1u);

  // Another view holding its source id keeps it from going back.
  View clash = *b;
  clash.name = "b2";
  ASSERT_TRUE(p.insertView(0, clash).ok());
  const Status twice = p.insertView(1, *b);
  ASSERT_FALSE(twice.ok());
  EXPECT_NE(twice.error().message.find("in use by view \"b2\""), std::string::npos)
      << twice.error().message;
  ASSERT_TRUE(p.takeView("b2"));

  ASSERT_TRUE(p.insertView(1, *b).ok());
  ASSERT_EQ(p.views().size(), 3u);
  EXPECT_EQ(p.views()[1].name, "b");
  EXPECT_EQ(p.views()[1].source, 2);
  EXPECT_EQ(p.views()[1].weight, 0.25f);
  EXPECT_FALSE(p.insertView(0, *b).ok());  // the name is taken now
  View unsourced = *b;
  unsourced.name = "d";
  unsourced.source = 0;
  EXPECT_FALSE(p.insertView(0, unsourced).ok());
  View badName = *b;
  badName.name = "two words";
  badName.source = 9;
  EXPECT_FALSE(p.insertView(0, badName).ok());
  ASSERT_TRUE(p.insertView(99, View{"e", 9, lookAtCamera(), std::nullopt, 1.0f, {}, {}}).ok());
  EXPECT_EQ(p.views().back().name, "e");  // past the end is the end
}

TEST_F(ProjectTest, ViewsMoveAndRename) {
  Project p = Project::create(meshSource).value();
  for (const char* name : {"a", "b", "c"}) ASSERT_TRUE(p.addView(name, lookAtCamera()).ok());
  EXPECT_TRUE(p.moveView("c", 0));
  EXPECT_TRUE(p.moveView("a", 99));
  EXPECT_FALSE(p.moveView("missing", 0));
  std::vector<std::string> order;
  for (const View& v : p.views()) order.push_back(v.name);
  EXPECT_EQ(order, (std::vector<std::string>{"c", "b", "a"}));

  ASSERT_TRUE(p.renameView("b", "side").ok());
  EXPECT_EQ(p.views()[1].name, "side");
  EXPECT_EQ(p.views()[1].source, 2);
  EXPECT_TRUE(p.renameView("side", "side").ok());
  EXPECT_FALSE(p.renameView("side", "a").ok());  // taken
  EXPECT_FALSE(p.renameView("side", "no good").ok());
  const Status missing = p.renameView("b", "x");
  ASSERT_FALSE(missing.ok());
  EXPECT_EQ(missing.error().message, "no view named \"b\"");
}

// ---- Save and load -----------------------------------------------------------------------------

TEST_F(ProjectTest, RoundTripKeepsEverything) {
  Project original = sampleProject();
  const std::string meshBytes = slurp(meshSource);
  std::vector<std::string> imageBytes;
  for (const View& v : original.views()) imageBytes.push_back(v.image ? slurp(*v.image) : "");

  ASSERT_TRUE(original.save(manifest).ok());
  auto loaded = Project::load(manifest);
  ASSERT_TRUE(loaded.ok()) << loaded.error().message;
  const Project& p = *loaded;

  EXPECT_TRUE(p.meshPath().is_absolute());
  EXPECT_EQ(p.meshPath().parent_path(), sidecars);
  EXPECT_EQ(slurp(p.meshPath()), meshBytes);
  EXPECT_EQ(p.settings().directionBinTarget, 1000);
  EXPECT_EQ(p.settings().samplesPerDirection, 4);
  EXPECT_TRUE(p.settings().yiq);

  ASSERT_EQ(p.views().size(), original.views().size());
  for (size_t i = 0; i < p.views().size(); ++i) {
    const View& a = original.views()[i];
    const View& b = p.views()[i];
    SCOPED_TRACE(a.name);
    EXPECT_EQ(a.name, b.name);
    EXPECT_EQ(a.source, b.source);
    EXPECT_EQ(std::memcmp(&a.weight, &b.weight, sizeof(float)), 0) << a.weight << " " << b.weight;
    expectSameCamera(a.camera, b.camera);
    ASSERT_EQ(a.image.has_value(), b.image.has_value());
    if (b.image) {
      EXPECT_TRUE(b.image->is_absolute());
      EXPECT_EQ(b.image->parent_path(), sidecars);
      EXPECT_EQ(slurp(*b.image), imageBytes[i]);
      EXPECT_EQ(*a.image, *b.image);  // save() moved the original on to the sidecar copy
    }
    ASSERT_EQ(a.paint.has_value(), b.paint.has_value());
    if (b.paint) {
      EXPECT_EQ(b.paint->parent_path(), sidecars);
      EXPECT_EQ(slurp(*b.paint), std::string("\x89PNG\r\n\x1a\n\0\0 paint", 16));
      EXPECT_EQ(*a.paint, *b.paint);
    }
    EXPECT_EQ(a.imageVisible, b.imageVisible);
    EXPECT_EQ(a.paintVisible, b.paintVisible);
    ASSERT_EQ(a.samples.size(), b.samples.size());
    EXPECT_EQ(bytesOf(a.samples), bytesOf(b.samples));  // bit for bit
  }
  // The saved project is what save() made of the original: its paths point at the copies.
  EXPECT_EQ(original.meshPath(), p.meshPath());
}

TEST_F(ProjectTest, ManifestAndSidecarsHaveTheDocumentedLayout) {
  Project p = sampleProject();
  ASSERT_TRUE(p.save(manifest).ok());
  const std::string text = slurp(manifest);
  EXPECT_NE(text.find("\n  \"version\": 2,\n"), std::string::npos) << "pretty-printed";

  const auto m = nlohmann::ordered_json::parse(text);
  std::vector<std::string> keys;
  for (const auto& [key, value] : m.items()) keys.push_back(key);
  EXPECT_EQ(keys, (std::vector<std::string>{"format", "version", "mesh", "settings", "views"}));
  EXPECT_EQ(m["format"], "aspect-project");
  EXPECT_EQ(m["settings"]["direction_bins"], 1000);
  EXPECT_EQ(m["settings"]["samples_per_direction"], 4);
  EXPECT_EQ(m["settings"]["yiq"], true);

  const std::string meshHash = hashHex(contentHash(slurp(meshSource)));
  EXPECT_EQ(m["mesh"]["hash"], meshHash);
  EXPECT_EQ(m["mesh"]["file"], "mesh-" + meshHash + ".obj");  // extension lowercased

  const auto& top = m["views"][0];
  keys.clear();
  for (const auto& [key, value] : top.items()) keys.push_back(key);
  EXPECT_EQ(keys, (std::vector<std::string>{"name", "source", "camera", "weight", "image",
                                            "image_visible", "paint", "paint_visible", "samples"}));
  const std::string imageHash = hashHex(contentHash(slurp(p.views()[0].image.value())));
  EXPECT_EQ(top["image"]["file"], "image-" + imageHash + ".png");
  EXPECT_EQ(m["views"][2]["image"]["file"], top["image"]["file"]);  // shared picture, one copy
  EXPECT_TRUE(m["views"][3]["image"].is_null());
  EXPECT_TRUE(top["paint"].is_null());
  EXPECT_EQ(top["image_visible"], true);
  EXPECT_EQ(m["views"][1]["image_visible"], false);
  EXPECT_EQ(m["views"][3]["paint_visible"], false);
  const std::string paintHash = hashHex(contentHash(slurp(p.views()[1].paint.value())));
  EXPECT_EQ(m["views"][1]["paint"]["file"], "paint-" + paintHash + ".png");
  EXPECT_TRUE(m["views"][3]["samples"].is_null());

  // Samples: magic, version, record size, count, records, checksum of the records.
  const View& v = p.views()[0];
  const std::string checksum = hashHex(contentHash(bytesOf(v.samples)));
  EXPECT_EQ(top["samples"]["file"], "samples-" + checksum + ".bin");
  EXPECT_EQ(top["samples"]["count"], 500);
  EXPECT_EQ(top["samples"]["checksum"], checksum);
  const std::string bytes = slurp(sidecars / top["samples"]["file"].get<std::string>());
  ASSERT_EQ(bytes.size(), 24u + 500u * 32u + 8u);
  EXPECT_EQ(bytes.substr(0, 8), std::string("ASPSMPL\0", 8));
  uint32_t version = 0, recordSize = 0;
  uint64_t count = 0, trailer = 0;
  std::memcpy(&version, bytes.data() + 8, 4);
  std::memcpy(&recordSize, bytes.data() + 12, 4);
  std::memcpy(&count, bytes.data() + 16, 8);
  std::memcpy(&trailer, bytes.data() + bytes.size() - 8, 8);
  EXPECT_EQ(version, 1u);
  EXPECT_EQ(recordSize, 32u);
  EXPECT_EQ(count, 500u);
  EXPECT_EQ(bytes.substr(24, 500 * 32), bytesOf(v.samples));
  EXPECT_EQ(hashHex(trailer), checksum);

  // Exactly the referenced files: 1 mesh, 2 images, 1 paint layer, 3 samples files, no
  // temporaries.
  EXPECT_EQ(filesIn(sidecars).size(), 7u);
  EXPECT_EQ(filesIn(dir), (std::set<std::string>{"fish.aspect", "fish.aspect.d", "input"}));
}

TEST_F(ProjectTest, SecondSaveReusesEveryFile) {
  Project p = sampleProject();
  ASSERT_TRUE(p.save(manifest).ok());
  const std::set<std::string> first = filesIn(sidecars);
  std::vector<ino_t> inodes;
  for (const std::string& f : first) inodes.push_back(inodeOf(sidecars / f));

  ASSERT_TRUE(p.save(manifest).ok());  // unchanged
  EXPECT_EQ(filesIn(sidecars), first);
  size_t i = 0;
  for (const std::string& f : first) EXPECT_EQ(inodeOf(sidecars / f), inodes[i++]) << f;

  // A loaded project saves without rewriting its sidecars either.
  Project again = Project::load(manifest).value();
  ASSERT_TRUE(again.save(manifest).ok());
  i = 0;
  for (const std::string& f : first) EXPECT_EQ(inodeOf(sidecars / f), inodes[i++]) << f;
}

TEST_F(ProjectTest, SaveRemovesOnlyUnreferencedSidecarsOfOurs) {
  Project p = sampleProject();
  ASSERT_TRUE(p.save(manifest).ok());
  const json before = readManifest();
  const std::string topSamples = before["views"][0]["samples"]["file"];
  const std::string sharedImage = before["views"][0]["image"]["file"];
  const std::string sideImage = before["views"][1]["image"]["file"];
  const std::string sideSamples = before["views"][1]["samples"]["file"];
  spit(sidecars / "notes.txt", "the user's");               // not ours: kept
  spit(sidecars / "image-00000000000000ff.jpg", "orphan");  // ours, unreferenced
  spit(sidecars / ".samples-00000000000000ff.bin.tmp-1-2.bin", "crashed save");
  const ino_t keptInode = inodeOf(sidecars / sharedImage);

  ASSERT_TRUE(p.removeView("top"));  // its image is still used by "ortho_1.a"
  ASSERT_TRUE(p.removeView("side-2"));
  ASSERT_TRUE(p.save(manifest).ok());

  const std::set<std::string> after = filesIn(sidecars);
  EXPECT_FALSE(after.count(topSamples));
  EXPECT_FALSE(after.count(sideImage));
  EXPECT_FALSE(after.count(sideSamples));
  EXPECT_FALSE(after.count("image-00000000000000ff.jpg"));
  EXPECT_FALSE(after.count(".samples-00000000000000ff.bin.tmp-1-2.bin"));
  EXPECT_TRUE(after.count("notes.txt"));
  ASSERT_TRUE(after.count(sharedImage));
  EXPECT_EQ(inodeOf(sidecars / sharedImage), keptInode);
  EXPECT_EQ(after.size(), 4u);  // notes, mesh, shared image, ortho's samples

  auto loaded = Project::load(manifest);
  ASSERT_TRUE(loaded.ok()) << loaded.error().message;
  EXPECT_EQ(loaded->views().size(), 3u);
  EXPECT_EQ(loaded->findView("top"), nullptr);
}

TEST_F(ProjectTest, SaveRemovesTheManifestTemporariesOfKilledSaves) {
  Project p = sampleProject();
  ASSERT_TRUE(p.save(manifest).ok());
  // As aspect/util/atomic_file.cpp names a manifest's temporary; a kill -9 leaves it behind.
  spit(dir / ".fish.aspect.tmp-4242-123456.aspect", "half a manifest");
  spit(dir / ".other.aspect.tmp-4242-123456.aspect", "another project's");  // not ours: kept
  spit(dir / ".fish.aspect.tmp-notes", "the user's");                       // not the pattern
  ASSERT_TRUE(p.removeView("P"));
  ASSERT_TRUE(p.save(manifest).ok());
  EXPECT_FALSE(fs::exists(dir / ".fish.aspect.tmp-4242-123456.aspect"));
  EXPECT_TRUE(fs::exists(dir / ".other.aspect.tmp-4242-123456.aspect"));
  EXPECT_TRUE(fs::exists(dir / ".fish.aspect.tmp-notes"));
}

TEST_F(ProjectTest, SaveThroughASymlinkedManifestUpdatesItsTarget) {
  // The project lives in real/; the user reaches it through a link in dir/.
  fs::create_directory(dir / "real");
  const fs::path target = dir / "real" / "fish.aspect";
  Project p = sampleProject();
  ASSERT_TRUE(p.save(target).ok());
  fs::create_symlink("real/fish.aspect", manifest);  // relative, as `ln -s` makes them

  auto loaded = Project::load(manifest);  // the target's sidecars, not dir/fish.aspect.d
  ASSERT_TRUE(loaded.ok()) << loaded.error().message;
  ASSERT_TRUE(loaded->removeView("top"));
  ASSERT_TRUE(loaded->save(manifest).ok());

  EXPECT_TRUE(fs::is_symlink(manifest));  // still the link, not a copy beside it
  EXPECT_EQ(fs::read_symlink(manifest), fs::path("real/fish.aspect"));
  EXPECT_FALSE(fs::exists(sidecars));
  auto again = Project::load(target);
  ASSERT_TRUE(again.ok()) << again.error().message;
  EXPECT_EQ(again->findView("top"), nullptr);
  EXPECT_EQ(again->views().size(), 4u);
  EXPECT_EQ(resolveManifestPath(manifest), dir / "real/fish.aspect");
  EXPECT_EQ(resolveManifestPath(target), target);
}

TEST_F(ProjectTest, SidecarFoldersAreFoundFromAnyPathInside) {
  Project p = sampleProject();
  ASSERT_TRUE(p.save(manifest).ok());
  const std::string mesh = readManifest()["mesh"]["file"];
  EXPECT_EQ(sidecarFolderContaining(sidecars / mesh), sidecars);
  EXPECT_EQ(sidecarFolderContaining(sidecars / "new.png"), sidecars);
  EXPECT_EQ(sidecarFolderContaining(sidecars / "sub" / "new.png"), sidecars);
  EXPECT_EQ(sidecarFolderContaining(sidecars), sidecars);
  EXPECT_EQ(sidecarFolderContaining(dir / "out.png"), std::nullopt);
  EXPECT_EQ(sidecarFolderContaining(manifest), std::nullopt);
  fs::create_directory_symlink(sidecars, dir / "link");  // through a link to the folder
  EXPECT_EQ(sidecarFolderContaining(dir / "link" / "new.png"), sidecars);
  // "X.d" beside a file X that is not a project (no lock, no mesh sidecar): not a project.
  fs::create_directory(dir / "sources.list.d");
  spit(dir / "sources.list", "deb ...");
  spit(dir / "sources.list.d" / "a.list", "deb ...");
  EXPECT_EQ(sidecarFolderContaining(dir / "sources.list.d" / "b.list"), std::nullopt);
  EXPECT_TRUE(isProjectManifest(manifest));
  EXPECT_FALSE(isProjectManifest(dir / "sources.list"));
  EXPECT_FALSE(isProjectManifest(dir / "missing.aspect"));
}

TEST_F(ProjectTest, SaveAsCopiesEverythingAndLeavesTheOriginal) {
  Project p = sampleProject();
  ASSERT_TRUE(p.save(manifest).ok());
  const std::string oldManifest = slurp(manifest);
  const std::set<std::string> oldFiles = filesIn(sidecars);

  const fs::path copy = dir / "copy.aspect";
  ASSERT_TRUE(p.save(copy).ok());
  EXPECT_EQ(filesIn(sidecarFolder(copy)), oldFiles);
  EXPECT_EQ(p.meshPath().parent_path(), sidecarFolder(copy));
  for (const View& v : p.views())
    if (v.image) {
      EXPECT_EQ(v.image->parent_path(), sidecarFolder(copy));
    }

  // Edits after "save as" go to the copy only.
  ASSERT_TRUE(p.removeView("side-2"));
  ASSERT_TRUE(p.save(copy).ok());
  EXPECT_EQ(slurp(manifest), oldManifest);
  EXPECT_EQ(filesIn(sidecars), oldFiles);
  auto original = Project::load(manifest);
  ASSERT_TRUE(original.ok()) << original.error().message;
  EXPECT_EQ(original->views().size(), 5u);
  auto edited = Project::load(copy);
  ASSERT_TRUE(edited.ok()) << edited.error().message;
  EXPECT_EQ(edited->views().size(), 4u);
}

TEST_F(ProjectTest, SaveChangesTheMeshCopyWhenTheMeshChanges) {
  Project p = Project::create(meshSource).value();
  ASSERT_TRUE(p.save(manifest).ok());
  const fs::path first = p.meshPath();
  Project q =
      Project::create(writeInput("other.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n")).value();
  ASSERT_TRUE(q.save(manifest).ok());
  EXPECT_NE(q.meshPath(), first);
  EXPECT_FALSE(fs::exists(first));  // unreferenced now
  EXPECT_EQ(slurp(Project::load(manifest).value().meshPath()), slurp(dir / "input/other.obj"));
}

// save() trusts the hashes it computed only while a file's size and time are unchanged.
TEST_F(ProjectTest, SaveRehashesASidecarEditedInPlace) {
  Project p = sampleProject();
  ASSERT_TRUE(p.save(manifest).ok());
  const fs::path image = p.views()[1].image.value();
  const auto time = fs::last_write_time(image);
  std::string bytes = slurp(image);
  bytes[0] ^= 0x01;  // same size
  spit(image, bytes);
  fs::last_write_time(image, time + std::chrono::seconds(2));

  ASSERT_TRUE(p.save(manifest).ok());
  const fs::path copy = p.views()[1].image.value();
  EXPECT_NE(copy, image);
  EXPECT_EQ(copy.filename().string(), "image-" + hashHex(contentHash(bytes)) + ".exr");
  EXPECT_FALSE(fs::exists(image));  // its name no longer says what it holds
  auto loaded = Project::load(manifest);
  ASSERT_TRUE(loaded.ok()) << loaded.error().message;
  EXPECT_EQ(slurp(loaded->views()[1].image.value()), bytes);
}

// ---- Failed saves ------------------------------------------------------------------------------

TEST_F(ProjectTest, FailedSaveUnderARegularFileChangesNothing) {
  Project p = sampleProject();
  ASSERT_TRUE(p.save(manifest).ok());
  const std::string oldManifest = slurp(manifest);
  const std::set<std::string> oldFiles = filesIn(sidecars);
  const fs::path meshBefore = p.meshPath();

  spit(dir / "blocker", "a regular file, not a folder");
  const fs::path impossible = dir / "blocker" / "x.aspect";  // works even as root
  Status s = p.save(impossible);
  ASSERT_FALSE(s.ok());
  EXPECT_EQ(s.error().message.rfind(impossible.string() + ": cannot save: ", 0), 0u)
      << s.error().message;
  EXPECT_EQ(p.meshPath(), meshBefore);  // the project in memory still points at its files
  EXPECT_EQ(slurp(manifest), oldManifest);
  EXPECT_EQ(filesIn(sidecars), oldFiles);
  EXPECT_TRUE(Project::load(manifest).ok());
}

TEST_F(ProjectTest, FailedSaveInAMissingFolderCreatesNothing) {
  Project p = sampleProject();
  const fs::path nowhere = dir / "no" / "such" / "x.aspect";
  Status s = p.save(nowhere);
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.error().message.find(nowhere.string()), std::string::npos) << s.error().message;
  EXPECT_FALSE(fs::exists(dir / "no"));
}

TEST_F(ProjectTest, FailedSidecarWriteKeepsThePreviousSave) {
  Project p = sampleProject();
  ASSERT_TRUE(p.save(manifest).ok());
  const std::string oldManifest = slurp(manifest);
  const std::set<std::string> oldFiles = filesIn(sidecars);

  // A new view whose image is written before its samples; a folder squats on the samples name.
  const fs::path picture = writeInput("new.jpg", "a new picture");
  View* added = p.addView("added", lookAtCamera()).value();
  added->image = picture;
  added->samples = makeSamples(added->source, 10, 9);
  const std::string samplesName =
      "samples-" + hashHex(contentHash(bytesOf(added->samples))) + ".bin";
  fs::create_directories(sidecars / samplesName / "inside");
  ASSERT_TRUE(p.removeView("side-2"));  // would make two files unreferenced

  Status s = p.save(manifest);
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.error().message.find(samplesName), std::string::npos) << s.error().message;
  EXPECT_EQ(slurp(manifest), oldManifest);
  std::set<std::string> expected = oldFiles;
  expected.insert(samplesName);  // the squatter; the new image's copy was removed again
  EXPECT_EQ(filesIn(sidecars), expected);
  EXPECT_EQ(p.findView("added")->image, picture);  // not moved on to a copy

  auto loaded = Project::load(manifest);
  ASSERT_TRUE(loaded.ok()) << loaded.error().message;
  EXPECT_EQ(loaded->views().size(), 5u);
  EXPECT_NE(loaded->findView("side-2"), nullptr);
}

TEST_F(ProjectTest, FailedManifestWriteRemovesTheNewSidecars) {
  Project p = sampleProject();
  const fs::path occupied = dir / "occupied.aspect";  // a non-empty folder: rename onto it fails
  fs::create_directories(occupied / "something");
  Status s = p.save(occupied);
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.error().message.find(occupied.string()), std::string::npos) << s.error().message;
  EXPECT_FALSE(fs::exists(sidecarFolder(occupied)));
  EXPECT_EQ(filesIn(dir), (std::set<std::string>{"input", "occupied.aspect"}));
  EXPECT_EQ(p.meshPath(), meshSource);
}

TEST_F(ProjectTest, SaveRefusesWhatLoadWouldRefuse) {
  auto expectRefusal = [&](Project& p, const std::string& part) {
    Status s = p.save(manifest);
    ASSERT_FALSE(s.ok()) << part;
    EXPECT_EQ(s.error().message.rfind(manifest.string() + ": cannot save: ", 0), 0u)
        << s.error().message;
    EXPECT_NE(s.error().message.find(part), std::string::npos) << s.error().message;
    EXPECT_FALSE(fs::exists(manifest));
    EXPECT_FALSE(fs::exists(sidecars));
  };
  {
    Project p = sampleProject();
    p.findView("side-2")->name = "top";
    expectRefusal(p, "duplicate view name \"top\"");
  }
  {
    Project p = sampleProject();
    p.findView("top")->samples[7].source = 99;
    expectRefusal(p, "sample 7 of view \"top\" has source 99");
  }
  {
    Project p = sampleProject();
    p.findView("top")->samples[3].rgb[1] = std::numeric_limits<float>::quiet_NaN();
    expectRefusal(p, "sample 3 of view \"top\" has a non-finite");
  }
  {
    Project p = sampleProject();
    p.findView("top")->weight = -1.0f;
    expectRefusal(p, "weight");
  }
  {
    Project p = sampleProject();
    p.findView("P")->source = p.findView("top")->source;
    expectRefusal(p, "duplicate view source");
  }
  {
    Project p = sampleProject();
    p.settings().directionBinTarget = 5;
    expectRefusal(p, "direction bins 5");
  }
  {
    Project p = sampleProject();
    p.settings().samplesPerDirection = 65;
    expectRefusal(p, "samples per direction 65");
  }
  {
    Project p = sampleProject();
    p.findView("top")->image = dir / "input" / "gone.png";
    expectRefusal(p, "gone.png");
  }
}

// ---- Refusals on load ---------------------------------------------------------------------------

TEST_F(ProjectTest, RefusesAMissingManifest) {
  auto p = Project::load(manifest);
  ASSERT_FALSE(p.ok());
  EXPECT_EQ(p.error().message.rfind(manifest.string() + ": cannot open the file", 0), 0u)
      << p.error().message;
}

// Sparse files: past the limit without holding any data.
TEST_F(ProjectTest, RefusesAManifestPastTheLimitAndDevices) {
  spit(manifest, "");
  fs::resize_file(manifest, 64 * (uint64_t(1) << 20) + 1);
  auto p = Project::load(manifest);
  ASSERT_FALSE(p.ok());
  EXPECT_EQ(p.error().message, inManifest() +
                                   "too large (67108865 bytes); a project manifest "
                                   "may have at most 64 MiB");
  auto zero = Project::load("/dev/zero");
  ASSERT_FALSE(zero.ok());
  EXPECT_EQ(zero.error().message, "/dev/zero: is a device, not a project manifest");
}

TEST_F(ProjectTest, RefusesASamplesFilePastTheLimit) {
  expectRefusedAfter([&] { fs::resize_file(samplesFileOf(0), 16 * (uint64_t(1) << 30) + 8); },
                     inSidecars(), {"samples-", "a samples file may have at most 16 GiB"});
}

TEST_F(ProjectTest, RefusesTruncatedJson) {
  expectRefusedAfter(
      [&] {
        const std::string text = slurp(manifest);
        spit(manifest, text.substr(0, text.size() / 2));
      },
      inManifest(), {"invalid JSON", "parse error"});
}

TEST_F(ProjectTest, RefusesJsonThatIsNotAnObject) {
  expectRefusedAfter([&] { spit(manifest, "[1, 2]"); }, inManifest(), {"not an Aspect project"});
}

TEST_F(ProjectTest, RefusesAFileWithoutFormat) {
  expectRefusedAfter([&] { editManifest([](json& j) { j.erase("format"); }); }, inManifest(),
                     {"not an Aspect project (\"format\" is missing)"});
}

TEST_F(ProjectTest, RefusesAnotherFormat) {
  expectRefusedAfter([&] { editManifest([](json& j) { j["format"] = "gltf"; }); }, inManifest(),
                     {"not an Aspect project (\"format\" is \"gltf\")"});
}

TEST_F(ProjectTest, RefusesANewerVersion) {
  expectRefusedAfter([&] { editManifest([](json& j) { j["version"] = 7; }); }, inManifest(),
                     {"format version 7 is newer than this Aspect supports (2)"});
}

TEST_F(ProjectTest, AVersion1ProjectLoadsWithVisibleImagesAndNoPaint) {
  ASSERT_TRUE(sampleProject().save(manifest).ok());
  editManifest([](json& j) {
    j["version"] = 1;
    for (json& v : j["views"]) {
      v.erase("image_visible");
      v.erase("paint");
      v.erase("paint_visible");
    }
  });
  auto loaded = Project::load(manifest);
  ASSERT_TRUE(loaded.ok()) << loaded.error().message;
  for (const View& v : loaded->views()) {
    EXPECT_FALSE(v.paint);
    EXPECT_TRUE(v.imageVisible);
    EXPECT_TRUE(v.paintVisible);
  }
  EXPECT_EQ(loaded->views()[0].samples.size(), 500u);
  // Version 1 has no paint: a version-1 file that names one is refused as an unknown field.
  editManifest([](json& j) { j["views"][0]["paint"] = nullptr; });
  auto refused = Project::load(manifest);
  ASSERT_FALSE(refused.ok());
  EXPECT_NE(refused.error().message.find("paint"), std::string::npos) << refused.error().message;
}

TEST_F(ProjectTest, RefusesAVersion2ViewWithoutItsLayerFields) {
  for (const char* field : {"image_visible", "paint", "paint_visible"}) {
    ASSERT_TRUE(sampleProject().save(manifest).ok());
    editManifest([&](json& j) { j["views"][0].erase(field); });
    auto refused = Project::load(manifest);
    ASSERT_FALSE(refused.ok()) << field;
    EXPECT_NE(refused.error().message.find(std::string("views[0].") + field), std::string::npos)
        << refused.error().message;
  }
  ASSERT_TRUE(sampleProject().save(manifest).ok());
  editManifest([](json& j) { j["views"][1]["paint_visible"] = "yes"; });
  auto refused = Project::load(manifest);
  ASSERT_FALSE(refused.ok());
  EXPECT_NE(refused.error().message.find("must be true or false"), std::string::npos);
  // A damaged paint sidecar is refused by name.
  ASSERT_TRUE(sampleProject().save(manifest).ok());
  const fs::path paint = sidecars / readManifest()["views"][1]["paint"]["file"].get<std::string>();
  spit(paint, "damaged");
  auto damaged = Project::load(manifest);
  ASSERT_FALSE(damaged.ok());
  EXPECT_EQ(damaged.error().message, paint.string() + ": damaged (hash mismatch)");
}

TEST_F(ProjectTest, RefusesAVersionThatIsNotAnInteger) {
  expectRefusedAfter([&] { editManifest([](json& j) { j["version"] = "1"; }); }, inManifest(),
                     {"field \"version\" must be an integer"});
}

TEST_F(ProjectTest, RefusesAMissingField) {
  expectRefusedAfter([&] { editManifest([](json& j) { j["views"][1].erase("weight"); }); },
                     inManifest(), {"field \"views[1].weight\" is missing"});
}

TEST_F(ProjectTest, RefusesAMissingSection) {
  expectRefusedAfter([&] { editManifest([](json& j) { j.erase("settings"); }); }, inManifest(),
                     {"field \"settings\" is missing"});
}

TEST_F(ProjectTest, RefusesAnUnknownField) {
  expectRefusedAfter([&] { editManifest([](json& j) { j["settings"]["yqi"] = true; }); },
                     inManifest(), {"field \"settings.yqi\""});
}

TEST_F(ProjectTest, RefusesABadCameraAndSaysWhichView) {
  expectRefusedAfter([&] { editManifest([](json& j) { j["views"][2]["camera"]["width"] = -3; }); },
                     inManifest(), {"views[2].camera: field \"width\""});
}

TEST_F(ProjectTest, RefusesSettingsOutOfRange) {
  expectRefusedAfter([&] { editManifest([](json& j) { j["settings"]["direction_bins"] = 11; }); },
                     inManifest(),
                     {"field \"settings.direction_bins\" must be an integer in [12, 64802]"});
  expectRefusedAfter(
      [&] { editManifest([](json& j) { j["settings"]["samples_per_direction"] = 0; }); },
      inManifest(), {"field \"settings.samples_per_direction\" must be an integer in [1, 64]"});
}

TEST_F(ProjectTest, RefusesANegativeWeight) {
  expectRefusedAfter([&] { editManifest([](json& j) { j["views"][0]["weight"] = -0.5; }); },
                     inManifest(), {"field \"views[0].weight\""});
}

// 1e39 is finite; it is refused because a float cannot hold it, and the message says so.
TEST_F(ProjectTest, RefusesAWeightBeyondTheFloatRangeSayingWhy) {
  expectRefusedAfter([&] { editManifest([](json& j) { j["views"][0]["weight"] = 1e39; }); },
                     inManifest(),
                     {"field \"views[0].weight\" must be a number from 0 to 3.4e38, the largest "
                      "float (got 1e+39)"});
}

TEST_F(ProjectTest, RefusesDuplicateViewNames) {
  expectRefusedAfter([&] { editManifest([](json& j) { j["views"][3]["name"] = "top"; }); },
                     inManifest(), {"duplicate view name \"top\""});
}

TEST_F(ProjectTest, RefusesDuplicateSources) {
  expectRefusedAfter([&] { editManifest([](json& j) { j["views"][4]["source"] = 4; }); },
                     inManifest(), {"duplicate view source 4", "\"P\"", "\"orthoK\""});
}

TEST_F(ProjectTest, RefusesSourceZero) {
  expectRefusedAfter([&] { editManifest([](json& j) { j["views"][3]["source"] = 0; }); },
                     inManifest(), {"field \"views[3].source\" must be an integer in [1, 65535]"});
}

TEST_F(ProjectTest, RefusesAFileOutsideTheSidecarFolder) {
  expectRefusedAfter(
      [&] { editManifest([](json& j) { j["mesh"]["file"] = "../input/Cube.OBJ"; }); }, inManifest(),
      {"field \"mesh.file\" must be a file name in the sidecar folder"});
}

TEST_F(ProjectTest, RefusesAMalformedHash) {
  expectRefusedAfter([&] { editManifest([](json& j) { j["mesh"]["hash"] = "ABC"; }); },
                     inManifest(), {"field \"mesh.hash\" must be 16 lowercase hexadecimal digits"});
}

TEST_F(ProjectTest, RefusesAMissingSamplesSidecar) {
  fs::path gone;
  expectRefusedAfter(
      [&] {
        gone = samplesFileOf(1);
        fs::remove(gone);
      },
      inSidecars(), {"missing (the manifest's views[1].samples)"});
  EXPECT_FALSE(gone.empty());
}

TEST_F(ProjectTest, RefusesAMissingMeshSidecar) {
  expectRefusedAfter(
      [&] { fs::remove(sidecars / readManifest()["mesh"]["file"].get<std::string>()); },
      inSidecars(), {"mesh-", "missing (the manifest's mesh)"});
}

TEST_F(ProjectTest, RefusesAMissingImageSidecar) {
  expectRefusedAfter(
      [&] {
        fs::remove(sidecars / readManifest()["views"][1]["image"]["file"].get<std::string>());
      },
      inSidecars(), {"image-", "missing (the manifest's views[1].image)"});
}

TEST_F(ProjectTest, RefusesADamagedImage) {
  expectRefusedAfter(
      [&] {
        const fs::path image =
            sidecars / readManifest()["views"][1]["image"]["file"].get<std::string>();
        std::string bytes = slurp(image);
        bytes[3] ^= 0x20;
        spit(image, bytes);
      },
      inSidecars(), {"image-", "damaged (hash mismatch)"});
}

TEST_F(ProjectTest, RefusesATruncatedSamplesFile) {
  fs::path file;
  expectRefusedAfter(
      [&] {
        file = samplesFileOf(0);
        const std::string bytes = slurp(file);
        spit(file, bytes.substr(0, bytes.size() - 100));
      },
      inSidecars(), {"samples-", "damaged (truncated"});
}

TEST_F(ProjectTest, RefusesAFlippedByteInTheSamples) {
  fs::path file;
  expectRefusedAfter(
      [&] {
        file = samplesFileOf(1);
        std::string bytes = slurp(file);
        bytes[24 + 32 * 40 + 5] ^= 0x01;  // inside sample 40's s
        spit(file, bytes);
      },
      inSidecars(), {"samples-", ".bin: damaged (checksum mismatch)"});
}

TEST_F(ProjectTest, RefusesAFlippedByteInTheChecksum) {
  expectRefusedAfter(
      [&] {
        const fs::path file = samplesFileOf(1);
        std::string bytes = slurp(file);
        bytes[bytes.size() - 1] ^= 0x80;
        spit(file, bytes);
      },
      inSidecars(), {"damaged (checksum mismatch)"});
}

TEST_F(ProjectTest, RefusesACountThatDiffersFromTheManifest) {
  expectRefusedAfter(
      [&] { editManifest([](json& j) { j["views"][0]["samples"]["count"] = 501; }); }, inSidecars(),
      {"samples-", "holds 500 samples, the manifest says 501"});
}

TEST_F(ProjectTest, RefusesAChecksumThatDiffersFromTheManifest) {
  expectRefusedAfter(
      [&] {
        editManifest([](json& j) { j["views"][0]["samples"]["checksum"] = "0123456789abcdef"; });
      },
      inSidecars(), {"does not match the manifest", "0123456789abcdef"});
}

TEST_F(ProjectTest, RefusesWrongMagic) {
  expectRefusedAfter(
      [&] {
        const fs::path file = samplesFileOf(2);
        std::string bytes = slurp(file);
        bytes[3] = 'X';
        spit(file, bytes);
      },
      inSidecars(), {"not an Aspect samples file (wrong magic)"});
}

TEST_F(ProjectTest, RefusesANewerSamplesVersion) {
  expectRefusedAfter(
      [&] {
        const fs::path file = samplesFileOf(2);
        std::string bytes = slurp(file);
        bytes[8] = 2;
        spit(file, bytes);
      },
      inSidecars(), {"samples format version 2 is newer than this Aspect supports (1)"});
}

TEST_F(ProjectTest, RefusesAnotherRecordSize) {
  expectRefusedAfter(
      [&] {
        const fs::path file = samplesFileOf(2);
        std::string bytes = slurp(file);
        bytes[12] = 40;
        spit(file, bytes);
      },
      inSidecars(), {"damaged (record size 40, expected 32)"});
}

// A samples file written by hand, to the documented layout, with a valid checksum: the checks
// past the checksum see the content.
void writeSamplesFile(const fs::path& path, const std::vector<Sample>& samples) {
  std::string bytes("ASPSMPL\0", 8);
  const uint32_t version = 1, recordSize = 32;
  const uint64_t count = samples.size(), checksum = contentHash(bytesOf(samples));
  bytes.append(reinterpret_cast<const char*>(&version), 4);
  bytes.append(reinterpret_cast<const char*>(&recordSize), 4);
  bytes.append(reinterpret_cast<const char*>(&count), 8);
  bytes.append(bytesOf(samples));
  bytes.append(reinterpret_cast<const char*>(&checksum), 8);
  spit(path, bytes);
}

TEST_F(ProjectTest, RefusesSamplesOfAnotherSource) {
  expectRefusedAfter(
      [&] {
        std::vector<Sample> samples = makeSamples(1, 500, 1);  // view 0 has source 1
        samples[123].source = 2;
        writeSamplesFile(dir / "forged.bin", samples);
        fs::rename(dir / "forged.bin", sidecars / "forged.bin");
        editManifest([&](json& j) {
          j["views"][0]["samples"]["file"] = "forged.bin";
          j["views"][0]["samples"]["checksum"] = hashHex(contentHash(bytesOf(samples)));
        });
      },
      inSidecars("forged.bin") + ": ", {"sample 123 of view \"top\" has source 2, expected 1"});
}

TEST_F(ProjectTest, RefusesNonFiniteSamples) {
  expectRefusedAfter(
      [&] {
        std::vector<Sample> samples = makeSamples(2, 77, 2);  // view 1 has source 2
        samples[5].t = std::numeric_limits<float>::infinity();
        const fs::path file = samplesFileOf(1);
        writeSamplesFile(file, samples);
        editManifest([&](json& j) {
          j["views"][1]["samples"]["checksum"] = hashHex(contentHash(bytesOf(samples)));
        });
      },
      inSidecars(), {"sample 5 of view \"side-2\" has a non-finite s, t or colour"});
}

}  // namespace
}  // namespace aspect::project
