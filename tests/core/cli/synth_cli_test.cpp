// aspect synth as a user meets it: ground truth written as a linear EXR with the object's
// coverage in alpha; bad input refused with exit status 2, one line on stderr, nothing written.

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "aspect/io/image_io.h"
#include "cli_run.h"

namespace {

namespace fs = std::filesystem;
using aspect::test::CliRun;

CliRun run(const std::string& args) {
  return aspect::test::runCli(args, aspect::test::cliErrFile("synth"));
}

struct SynthCli : ::testing::Test {
  fs::path dir = fs::temp_directory_path() / ("aspect_synth_cli_" + std::to_string(::getpid()));
  std::string cube = std::string(ASPECT_EXAMPLES_DIR) + "/cube.obj";
  void SetUp() override { fs::create_directories(dir); }
  void TearDown() override { fs::remove_all(dir); }
  std::string file(const std::string& name, const std::string& text) {
    std::ofstream(dir / name) << text;
    return (dir / name).string();
  }
  std::string camera(const std::string& name, const std::string& eye) {
    return file(name, R"({"width": 40, "height": 30, "eye": )" + eye +
                          R"(, "target": [0, 0, 0], "up": [0, 1, 0], "fov_y_deg": 35})");
  }
};

TEST_F(SynthCli, WritesHighDynamicRangeTruthWithCoverage) {
  const std::string cam = camera("front.json", "[0.4, 0.3, 3.0]");
  const std::string out = (dir / "metal.exr").string();
  const CliRun r = run("synth --mesh " + cube + " --material metal --camera " + cam + " -o " + out);
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find("metal.exr: 40x30, metal"), std::string::npos) << r.out;
  auto image = aspect::io::readImage(out);
  ASSERT_TRUE(image.ok()) << image.error().message;
  float brightest = 0;
  int covered = 0, empty = 0;
  for (int i = 0; i < 40 * 30; ++i) {
    const float* p = &image->pixels[4 * i];
    brightest = std::max({brightest, p[0], p[1], p[2]});
    covered += p[3] == 1.0f;
    empty += p[3] == 0.0f;
  }
  EXPECT_GT(brightest, 1.5f) << "the windows' reflections are brighter than white";
  EXPECT_GT(covered, 100);
  EXPECT_GT(empty, 100) << "without --room the background is transparent";

  const std::string room = (dir / "room.png").string();
  const CliRun withRoom =
      run("synth --mesh " + cube + " --material plastic --camera " + cam + " --room -o " + room);
  ASSERT_EQ(withRoom.status, 0) << withRoom.err;
  auto picture = aspect::io::readImage(room);
  ASSERT_TRUE(picture.ok());
  for (int i = 0; i < 40 * 30; ++i) ASSERT_EQ(picture->pixels[4 * i + 3], 1.0f);
}

TEST_F(SynthCli, RefusesBadInputAndWritesNothing) {
  const std::string good = camera("good.json", "[0.4, 0.3, 3.0]");
  const std::string away = file(
      "away.json",
      R"({"width": 40, "height": 30, "eye": [0, 0, 3], "target": [0, 0, 6], "up": [0, 1, 0], "fov_y_deg": 35})");
  const std::string broken = file("broken.json", R"({"width": 40, "height": 30, "eye": [0, 0)");
  const std::string badMesh = file("bad.obj", "v 0 0 0\nf 1 2 3\n");
  const std::string out = (dir / "out.exr").string();
  struct Case {
    std::string args, mention;
  };
  const Case cases[] = {
      {"--mesh " + cube + " --material glass --camera " + good, "glass"},
      {"--mesh " + cube + " --material plastic --camera " + away, "away.json"},
      {"--mesh " + cube + " --material plastic --camera " + broken, "broken.json"},
      {"--mesh " + badMesh + " --material plastic --camera " + good, "bad.obj"},
      {"--mesh " + cube + " --material plastic --camera " + (dir / "none.json").string(),
       "none.json"},
  };
  for (const Case& c : cases) {
    const CliRun r = run("synth " + c.args + " -o " + out);
    EXPECT_EQ(r.status, 2) << c.args;
    EXPECT_NE(r.err.find(c.mention), std::string::npos) << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    EXPECT_FALSE(fs::exists(out)) << c.args;
  }
}

}  // namespace
