#include "aspect/workspace/workspace.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "test_meshes.h"

namespace aspect::workspace {
namespace {

namespace fs = std::filesystem;

struct WorkspaceCache : ::testing::Test {
  fs::path dir = fs::temp_directory_path() /
                 ("aspect-workspace-" +
                  std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()));
  fs::path manifest = dir / "cube.aspect";
  fs::path cache = dir / "cube.aspect.d" / "cache";

  void SetUp() override {
    fs::remove_all(dir);
    fs::create_directories(dir);
    auto project = project::Project::create(test::examplePath("cube.obj"));
    ASSERT_TRUE(project.ok()) << project.error().message;
    ASSERT_TRUE(project->save(manifest).ok());
  }
  void TearDown() override { fs::remove_all(dir); }

  std::vector<fs::path> cachedTessellations() const {
    std::vector<fs::path> out;
    std::error_code ec;
    for (fs::directory_iterator it(cache, ec), end; !ec && it != end; it.increment(ec))
      if (it->path().filename().string().starts_with("tessellation-")) out.push_back(it->path());
    return out;
  }
  int openedTriangles() const {
    auto w = Workspace::open(manifest);
    EXPECT_TRUE(w.ok()) << (w.ok() ? "" : w.error().message);
    return w.ok() ? w->scene->tessellation().triangleCount() : -1;
  }
};

TEST_F(WorkspaceCache, TheTessellationIsBuiltOnceAndReadByLaterOpens) {
  EXPECT_TRUE(cachedTessellations().empty());
  const int built = openedTriangles();
  const auto files = cachedTessellations();
  ASSERT_EQ(files.size(), 1u);

  // A later open reads the file: a coarser tessellation stored under the same key is what it
  // gets (as no rebuild would give).
  auto surface = Surface::load(test::examplePath("cube.obj"));
  ASSERT_TRUE(surface.ok());
  raycast::TessellationOptions coarse;
  coarse.relativeTolerance = 0.05;
  const raycast::Tessellation coarser = raycast::Tessellation::build(*surface->limit, coarse);
  ASSERT_NE(coarser.triangleCount(), built);
  ASSERT_TRUE(coarser.write(files[0], raycast::Tessellation::keyOf(*surface->limit)).ok());
  EXPECT_EQ(openedTriangles(), coarser.triangleCount());
}

TEST_F(WorkspaceCache, ADamagedOrStaleTessellationIsBuiltAgainAndReplaced) {
  const int built = openedTriangles();
  const auto files = cachedTessellations();
  ASSERT_EQ(files.size(), 1u);
  {
    std::fstream f(files[0], std::ios::in | std::ios::out | std::ios::binary);
    f.seekp(200);
    f.put('\x7f');
  }
  // Another mesh's tessellation in the folder is removed when this one is stored.
  const fs::path stale = cache / "tessellation-0123456789abcdef.bin";
  std::ofstream(stale) << "old";
  EXPECT_EQ(openedTriangles(), built);
  auto surface = Surface::load(test::examplePath("cube.obj"));
  ASSERT_TRUE(surface.ok());
  auto reread = raycast::Tessellation::read(files[0], *surface->limit,
                                            raycast::Tessellation::keyOf(*surface->limit));
  EXPECT_TRUE(reread.ok()) << reread.error().message;
  EXPECT_FALSE(fs::exists(stale));
  EXPECT_EQ(cachedTessellations().size(), 1u);
}

TEST_F(WorkspaceCache, AProjectThatCannotBeWrittenStillOpens) {
  fs::create_directories(cache.parent_path());
  std::ofstream(cache) << "a file where the cache folder would be";
  EXPECT_GT(openedTriangles(), 0);
  EXPECT_GT(openedTriangles(), 0);
}

}  // namespace
}  // namespace aspect::workspace
