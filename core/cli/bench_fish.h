#pragma once
// What the benchmarks on the fish share: its nine drawn views captured into a sample store, the
// six cameras between them, and the surface queries those cameras make.

#include <tbb/parallel_for.h>

#include <filesystem>
#include <vector>

#include "aspect/camera/camera.h"
#include "aspect/io/image_io.h"
#include "aspect/raycast/ray_scene.h"
#include "aspect/samples/sample_store.h"
#include "bench.h"
#include "cli_support.h"

namespace aspect::cli {

inline const char* const kFishViews[] = {"top",     "front",     "back",     "left",      "right",
                                         "left-up", "left-down", "right-up", "right-down"};
inline const char* const kFishBetween[] = {"right_right-up", "right_front",  "top_right-down",
                                           "back_left",      "left-up_left", "front_top"};
// The report's Table 2: the fish's image representation, in floats.
inline constexpr double kPaperFishFloats = 8670000;

// The nine views, each captured as its own source (1 to 9, in kFishViews' order).
struct FishViews {
  std::vector<camera::Camera> cameras;
  std::vector<io::ImageRGBA> drawings;
};
FishViews captureFishViews(const LoadedSurface& surface, const raycast::RayScene& scene,
                           const std::filesystem::path& views, samples::SampleStore& store);
std::vector<camera::Camera> fishBetweenCameras(const std::filesystem::path& views);

struct SurfaceQuery {
  subd::PtexCoord ptex;
  Vec3 outgoing;
};
// Up to `count` hits of the in-between views, shuffled so threads do not share coherence.
std::vector<SurfaceQuery> betweenQueries(const raycast::RayScene& scene,
                                         const std::filesystem::path& views, size_t count);

// Queries answered per second on `threads` threads by `answer`.
template <class Answer>
double queryRate(const std::vector<SurfaceQuery>& queries, int threads, double minSeconds,
                 const Answer& answer) {
  const double seconds = inArena(threads, [&] {
    return secondsPerRun(
        [&] {
          tbb::parallel_for(tbb::blocked_range<size_t>(0, queries.size(), 256),
                            [&](const tbb::blocked_range<size_t>& r) {
                              for (size_t i = r.begin(); i < r.end(); ++i)
                                answer(queries[i].ptex, queries[i].outgoing);
                            });
        },
        minSeconds);
  });
  return double(queries.size()) / seconds;
}

}  // namespace aspect::cli
