// aspect bench synthetic: the report's sphere experiment (section 8.1, Figures 12 and 13) against
// ground truth, with the Unstructured Lumigraph on the same snapshots and geometry as the peer,
// and the image representation baked from the same samples beside the LWR it was baked from.

#include <cmath>
#include <cstdio>
#include <limits>
#include <memory>
#include <optional>

#include "aspect/compress/image_representation.h"
#include "aspect/directions/octahedral.h"
#include "aspect/io/image_io.h"
#include "aspect/raycast/ray_scene.h"
#include "aspect/scene/synthetic_experiment.h"
#include "bench.h"
#include "cli_support.h"

namespace aspect::cli {
namespace {

namespace fs = std::filesystem;
using scene::CaptureStyle;

// PSNR as JSON: infinity (identical images) has no JSON spelling, so it is written as a string.
nlohmann::json psnrJson(double psnr) {
  if (std::isinf(psnr)) return "inf";
  return std::round(psnr * 100) / 100;
}

struct Scores {
  double psnr = 0, ssim = 0, seconds = 0;
  int views = 0;
  void add(const io::ImageComparison& c, double s) {
    // A view whose comparison is exact counts as 100 dB in the mean, so one perfect view does
    // not make the mean infinite.
    psnr += std::isinf(c.psnr) ? 100.0 : c.psnr;
    ssim += c.ssim;
    seconds += s;
    ++views;
  }
  nlohmann::json json() const {
    return {{"psnr", psnrJson(psnr / views)},
            {"ssim", std::round(ssim / views * 10000) / 10000},
            {"seconds_per_view", seconds / views}};
  }
};

// A method of rendering a camera from the experiment.
struct Method {
  std::string name;
  std::function<io::ImageRGBA(scene::SyntheticExperiment&, const camera::Camera&, int leaveOut)>
      render;
};

reconstruct::ReconstructOptions lwr(int k, bool yiq,
                                    reconstruct::FitModel fit = reconstruct::FitModel::Constant) {
  reconstruct::ReconstructOptions o;
  o.samplesPerDirection = k;
  o.directionBins = std::max(3, k);
  o.yiq = yiq;
  o.fit = fit;
  return o;
}

Method aspectMethod(const std::string& name, CaptureStyle style,
                    reconstruct::ReconstructOptions options) {
  return {name,
          [style, options](scene::SyntheticExperiment& e, const camera::Camera& c, int leaveOut) {
            return e.renderAspect(c, style, options, leaveOut);
          }};
}

// The image representation (seed section 7.2) baked from the snapshots at `options`, its layout
// chosen from the samples as `aspect bake` chooses it; baked once, at the first view. Not for
// leave-one-out (that would be a bake per view left out).
Method imageMethod(const std::string& name, reconstruct::ReconstructOptions options) {
  auto baked = std::make_shared<std::optional<compress::ImageRepresentation>>();
  return {name, [options, baked](scene::SyntheticExperiment& e, const camera::Camera& c, int) {
            if (!*baked) {
              const reconstruct::Reconstructor reconstructor(e.store(CaptureStyle::Snapshot));
              compress::BakeOptions bake;
              bake.reconstruct = options;
              *baked = compress::ImageRepresentation::bake(reconstructor, bake);
            }
            const compress::ImageRepresentation& rep = **baked;
            return e.renderRadiance(
                c, [&rep](const subd::PtexCoord& p, const Vec3& d) { return rep.radiance(p, d); });
          }};
}

Method lumigraphMethod() {
  return {"ulr", [](scene::SyntheticExperiment& e, const camera::Camera& c, int leaveOut) {
            return e.renderLumigraph(c, {}, leaveOut);
          }};
}

// The report's Figure 9: one chart's samples on a grid x grid division of its domain; in each
// square, the samples' directions projected stereographically in the frame at the square's
// centre (the outward hemisphere fills the disk) in their colours; grey where there are none.
io::ImageRGBA chartSamplesPicture(const samples::SampleStore& store, int chart, int grid,
                                  int cellPixels) {
  const manifold::Atlas& atlas = store.atlas();
  const samples::ChartBins& cb = store.chart(chart);
  Vec2 lo, hi;
  atlas.domainBounds(chart, &lo, &hi);
  const Vec2 cellSize = (hi - lo) / grid;
  const int size = grid * cellPixels;
  std::vector<Vec3> sum(size_t(size) * size, Vec3::Zero());
  std::vector<int> count(size_t(size) * size, 0);
  std::vector<std::optional<manifold::Frame>> frames(size_t(grid) * grid);
  for (int j = 0; j < grid; ++j)
    for (int i = 0; i < grid; ++i)
      frames[size_t(j) * grid + i] =
          atlas.frame(chart, lo + Vec2((i + 0.5) * cellSize.x(), (j + 0.5) * cellSize.y()));
  for (const samples::BinnedSample& bs : cb.samples) {
    const Vec2 st = cb.st(bs);
    const int i = std::clamp(int((st.x() - lo.x()) / cellSize.x()), 0, grid - 1);
    const int j = std::clamp(int((st.y() - lo.y()) / cellSize.y()), 0, grid - 1);
    const auto& frame = frames[size_t(j) * grid + i];
    if (!frame) continue;
    const Vec2 uv = manifold::stereographic(*frame, directions::decodeOctahedral(bs.direction));
    if (uv.norm() > 1.0) continue;  // pointing into the surface there
    // Each sample a small disc, so sparse samples show.
    const double r = 0.5 * cellPixels - 4;
    const int cx = i * cellPixels + int(std::lround(0.5 * cellPixels + r * uv.x()));
    const int cy = (grid - 1 - j) * cellPixels + int(std::lround(0.5 * cellPixels - r * uv.y()));
    for (int dy = -1; dy <= 1; ++dy)
      for (int dx = -1; dx <= 1; ++dx) {
        const int x = cx + dx, y = cy + dy;
        if (x < 0 || y < 0 || x >= size || y >= size) continue;
        sum[size_t(y) * size + x] += Vec3(bs.rgb[0], bs.rgb[1], bs.rgb[2]);
        ++count[size_t(y) * size + x];
      }
  }
  io::ImageRGBA out(size, size);
  const float grey = io::srgbToLinear(0.5f), line = io::srgbToLinear(0.1f),
              rim = io::srgbToLinear(0.38f);
  for (int y = 0; y < size; ++y)
    for (int x = 0; x < size; ++x) {
      float* p = out.at(x, y);
      const size_t k = size_t(y) * size + x;
      const bool border = x % cellPixels == 0 || y % cellPixels == 0;
      // The rim of the outward hemisphere's disk in each square.
      const double ux = x % cellPixels - 0.5 * cellPixels, uy = y % cellPixels - 0.5 * cellPixels;
      const bool onRim = std::abs(std::hypot(ux, uy) - (0.5 * cellPixels - 4)) < 0.5;
      for (int c = 0; c < 3; ++c)
        p[c] = border ? line : count[k] ? float(sum[k][c] / count[k]) : onRim ? rim : grey;
      p[3] = 1.0f;
    }
  return out;
}

void writePicture(const fs::path& dir, const std::string& name, const io::ImageRGBA& image,
                  nlohmann::json& list) {
  const fs::path path = dir / name;
  orBadInput(io::writeImage(image, path));
  list.push_back(path.string());
}

}  // namespace

// Pictures: images side by side over a dark grey, 8-bit sRGB (high values clip at white).
io::ImageRGBA pictureSheet(const std::vector<const io::ImageRGBA*>& images, int columns) {
  const int gap = 4;
  int cellW = 0, cellH = 0;
  for (const auto* image : images) {
    cellW = std::max(cellW, image->width);
    cellH = std::max(cellH, image->height);
  }
  const int rows = (int(images.size()) + columns - 1) / columns;
  io::ImageRGBA out(columns * cellW + (columns + 1) * gap, rows * cellH + (rows + 1) * gap);
  const float background = io::srgbToLinear(0.16f);
  for (size_t i = 0; i < out.pixels.size(); i += 4) {
    out.pixels[i] = out.pixels[i + 1] = out.pixels[i + 2] = background;
    out.pixels[i + 3] = 1.0f;
  }
  for (size_t n = 0; n < images.size(); ++n) {
    const int x0 = gap + int(n % columns) * (cellW + gap),
              y0 = gap + int(n / columns) * (cellH + gap);
    const io::ImageRGBA& image = *images[n];
    for (int y = 0; y < image.height; ++y)
      for (int x = 0; x < image.width; ++x) {
        const float* p = image.at(x, y);
        float* q = out.at(x0 + x, y0 + y);
        for (int c = 0; c < 3; ++c) q[c] = p[3] * p[c] + (1 - p[3]) * q[c];
      }
  }
  return out;
}

nlohmann::json benchSynthetic(const SyntheticBenchOptions& options) {
  const bool quick = options.quick;
  LoadedSurface s = loadSurface(options.mesh);
  const raycast::RayScene object =
      orBadInput(raycast::RayScene::create(raycast::Tessellation::build(*s.limit)));
  std::vector<scene::NamedCamera> snapshots =
      orBadInput(scene::loadCameraFolder(options.experiment / "snapshots"));
  std::vector<scene::NamedCamera> novel =
      orBadInput(scene::loadCameraFolder(options.experiment / "novel"));
  if (quick && novel.size() > 2) novel.erase(novel.begin() + 2, novel.end());
  capture::UniformOptions uniform;
  uniform.pointsPerSide = quick ? 5 : 9;
  uniform.directionFrequency = quick ? 3 : 5;
  const int leaveOutViews = quick ? 3 : int(snapshots.size());
  if (!options.pictures.empty()) fs::create_directories(options.pictures);

  nlohmann::json figures, materials, pictures = nlohmann::json::array();
  for (const std::string& materialName : options.materials) {
    const scene::Material material = orBadInput(scene::materialByName(materialName));
    const auto start = std::chrono::steady_clock::now();
    scene::SyntheticExperiment experiment = orBadInput(scene::SyntheticExperiment::create(
        *s.limit, *s.atlas, object, material, snapshots, &uniform));
    nlohmann::json m;
    m["setup_seconds"] = secondsSince(start);
    m["snapshot_render_seconds"] = experiment.times().snapshotRenderSeconds;
    m["snapshot_capture_seconds"] = experiment.times().snapshotCaptureSeconds;
    m["uniform_capture_seconds"] = experiment.times().uniformCaptureSeconds;
    m["snapshot_samples"] = experiment.store(CaptureStyle::Snapshot).sampleCount();
    m["uniform_samples"] = experiment.store(CaptureStyle::Uniform).sampleCount();

    // The report used YIQ for every material but the textured one.
    const bool paperYiq = materialName != "textured";
    const std::vector<Method> methods = {
        aspectMethod("snapshot_k1", CaptureStyle::Snapshot, lwr(1, false)),
        aspectMethod("snapshot_k4", CaptureStyle::Snapshot, lwr(4, false)),
        aspectMethod("snapshot_k1_yiq", CaptureStyle::Snapshot, lwr(1, true)),
        aspectMethod("snapshot_k4_yiq", CaptureStyle::Snapshot, lwr(4, true)),
        aspectMethod("uniform_k1", CaptureStyle::Uniform, lwr(1, false)),
        aspectMethod("uniform_k4", CaptureStyle::Uniform, lwr(4, false)),
        aspectMethod("uniform_k4_yiq", CaptureStyle::Uniform, lwr(4, true)),
        aspectMethod("uniform_k4_linear", CaptureStyle::Uniform,
                     lwr(4, false, reconstruct::FitModel::Linear)),
        imageMethod("snapshot_k4_image", lwr(4, paperYiq)),
        lumigraphMethod(),  // last: leave-one-out takes it from the back
    };
    const std::string headline = paperYiq ? "snapshot_k4_yiq" : "snapshot_k4";

    // Novel views against their truth.
    std::vector<io::ImageRGBA> truths;
    for (const auto& view : novel) truths.push_back(experiment.truth(view.camera));
    nlohmann::json novelJson, perView;
    std::map<std::string, std::vector<io::ImageRGBA>> rendered;
    for (const Method& method : methods) {
      Scores scores;
      for (size_t v = 0; v < novel.size(); ++v) {
        const auto t0 = std::chrono::steady_clock::now();
        io::ImageRGBA image = method.render(experiment, novel[v].camera, -1);
        const double seconds = secondsSince(t0);
        const io::ImageComparison c = orBadInput(scene::compareToTruth(truths[v], image));
        scores.add(c, seconds);
        perView[method.name][novel[v].name] = psnrJson(c.psnr);
        rendered[method.name].push_back(std::move(image));
      }
      novelJson[method.name] = scores.json();
    }
    m["novel"] = novelJson;
    m["novel_psnr_per_view"] = perView;
    m["headline"] = headline;

    // Leave-one-out: each snapshot rebuilt from the others.
    nlohmann::json leaveOut;
    for (const Method* method : {&methods[headline == "snapshot_k4" ? 1 : 3], &methods.back()}) {
      Scores scores;
      for (int i = 0; i < leaveOutViews; ++i) {
        const auto t0 = std::chrono::steady_clock::now();
        const io::ImageRGBA image = method->render(experiment, snapshots[size_t(i)].camera, i);
        scores.add(orBadInput(scene::compareToTruth(experiment.snapshotImage(i), image)),
                   secondsSince(t0));
      }
      leaveOut[method->name] = scores.json();
    }
    leaveOut["views"] = leaveOutViews;
    m["leave_one_out"] = leaveOut;

    // An imported view at one sample per direction reproduces its snapshot.
    const io::ImageRGBA own =
        experiment.renderAspect(snapshots[0].camera, CaptureStyle::Snapshot, lwr(1, false));
    m["psnr_imported_k1"] =
        psnrJson(orBadInput(scene::compareToTruth(experiment.snapshotImage(0), own)).psnr);

    const nlohmann::json& best = novelJson[headline];
    figures["psnr_novel_" + materialName] = best["psnr"];
    figures["ssim_novel_" + materialName] = best["ssim"];
    figures["psnr_novel_" + materialName + "_ulr"] = novelJson["ulr"]["psnr"];
    figures["ssim_novel_" + materialName + "_ulr"] = novelJson["ulr"]["ssim"];
    figures["psnr_novel_" + materialName + "_uniform"] = novelJson["uniform_k4"]["psnr"];
    // The image representation beside the LWR it was baked from (the headline's settings).
    figures["sphere_image_psnr_db_" + materialName] = novelJson["snapshot_k4_image"]["psnr"];
    figures["sphere_lwr_psnr_db_" + materialName] = best["psnr"];
    figures["psnr_leave_one_out_" + materialName] = leaveOut[headline]["psnr"];
    figures["psnr_leave_one_out_" + materialName + "_ulr"] = leaveOut["ulr"]["psnr"];
    figures["seconds_per_view_" + materialName] = best["seconds_per_view"];
    figures["seconds_per_view_" + materialName + "_ulr"] = novelJson["ulr"]["seconds_per_view"];

    if (!options.pictures.empty()) {
      std::vector<const io::ImageRGBA*> all;
      for (size_t i = 0; i < snapshots.size(); ++i)
        all.push_back(&experiment.snapshotImage(int(i)));
      writePicture(options.pictures, "figure12-" + materialName + "-snapshots.png",
                   pictureSheet(all, 7), pictures);
      // Figure 13's layout, one row per novel view: truth, Aspect (headline), ULR, Aspect from
      // uniform samples, and a fifth column: the image representation baked from the headline;
      // the first row an original snapshot and its k = 1 reconstruction.
      std::vector<const io::ImageRGBA*> rows = {&experiment.snapshotImage(0), &own};
      const io::ImageRGBA blank(snapshots[0].camera.width(), snapshots[0].camera.height());
      for (int i = 0; i < 3; ++i) rows.push_back(&blank);
      for (size_t v = 0; v < novel.size(); ++v) {
        rows.push_back(&truths[v]);
        rows.push_back(&rendered[headline][v]);
        rows.push_back(&rendered["ulr"][v]);
        rows.push_back(&rendered["uniform_k4"][v]);
        rows.push_back(&rendered["snapshot_k4_image"][v]);
      }
      writePicture(options.pictures, "figure13-" + materialName + ".png", pictureSheet(rows, 5),
                   pictures);
      // Figure 9: one face chart's samples from uniform capture (left) and from the snapshots.
      const int faceChart = s.atlas->chartCount() - 1;
      const io::ImageRGBA uniformSamples =
          chartSamplesPicture(experiment.store(CaptureStyle::Uniform), faceChart, 6, 56);
      const io::ImageRGBA snapshotSamples =
          chartSamplesPicture(experiment.store(CaptureStyle::Snapshot), faceChart, 6, 56);
      writePicture(options.pictures, "figure9-" + materialName + "-chart-samples.png",
                   pictureSheet({&uniformSamples, &snapshotSamples}, 2), pictures);
    }
    materials[materialName] = m;
    std::fprintf(stderr,
                 "bench synthetic: %s, novel views %s dB (Unstructured Lumigraph %s dB), %.0f s\n",
                 materialName.c_str(), best["psnr"].dump().c_str(),
                 novelJson["ulr"]["psnr"].dump().c_str(), secondsSince(start));
  }

  // The torus from inside its hole (the abstract's example), from uniform samples: a view no
  // light slab can represent, since the eye is inside the object's convex hull.
  nlohmann::json torus;
  if (!options.torusMesh.empty()) {
    LoadedSurface t = loadSurface(options.torusMesh);
    const raycast::RayScene torusObject =
        orBadInput(raycast::RayScene::create(raycast::Tessellation::build(*t.limit)));
    const camera::Camera inside =
        orBadInput(camera::Camera::load(options.experiment / "torus-inside.camera.json"));
    const camera::Camera through =
        orBadInput(camera::Camera::load(options.experiment / "torus-through-hole.camera.json"));
    capture::UniformOptions torusUniform;
    torusUniform.pointsPerSide = quick ? 3 : 6;
    torusUniform.directionFrequency = quick ? 3 : 4;
    std::vector<const io::ImageRGBA*> row;
    std::vector<io::ImageRGBA> keep;
    keep.reserve(4 * options.materials.size());
    for (const std::string& materialName : options.materials) {
      const auto start = std::chrono::steady_clock::now();
      scene::SyntheticExperiment e = orBadInput(scene::SyntheticExperiment::create(
          *t.limit, *t.atlas, torusObject, orBadInput(scene::materialByName(materialName)),
          {{"through-hole", through}}, &torusUniform));
      nlohmann::json tm;
      tm["uniform_samples"] = e.store(CaptureStyle::Uniform).sampleCount();
      tm["uniform_capture_seconds"] = e.times().uniformCaptureSeconds;
      for (const auto& [name, cam] : {std::pair{"inside", inside}, {"through_hole", through}}) {
        keep.push_back(e.truth(cam));
        const io::ImageRGBA& truth = keep.back();
        keep.push_back(e.renderAspect(cam, CaptureStyle::Uniform, lwr(4, false)));
        tm[std::string("psnr_") + name] =
            psnrJson(orBadInput(scene::compareToTruth(truth, keep.back())).psnr);
        if (std::string(name) == "inside") {
          row.push_back(&truth);
          row.push_back(&keep.back());
          figures["psnr_torus_inside_" + materialName] = tm["psnr_inside"];
        }
      }
      tm["seconds"] = secondsSince(start);
      torus[materialName] = tm;
    }
    if (!options.pictures.empty())
      writePicture(options.pictures, "torus-inside.png", pictureSheet(row, 2), pictures);
  }

  nlohmann::json inputs = {
      {"mesh", options.mesh.string()},
      {"charts", s.atlas->chartCount()},
      {"snapshots", snapshots.size()},
      {"snapshot_size", std::to_string(snapshots[0].camera.width()) + "x" +
                            std::to_string(snapshots[0].camera.height())},
      {"novel_views", novel.size()},
      {"uniform_points_per_side", uniform.pointsPerSide},
      {"uniform_direction_frequency", uniform.directionFrequency},
      {"psnr",
       "sRGB-encoded, clipped to [0, 1], over pixels both images cover, 2 pixels in from "
       "silhouettes; means over views count an exact view as 100 dB"},
      {"ulr", "Buehler et al. 2001: k = 4, threshold at the 4th penalty, resolution weight 0.2"},
      {"quick", quick}};
  return {{"benchmark", "synthetic"}, {"machine", machineDescription()}, {"inputs", inputs},
          {"figures", figures},       {"materials", materials},          {"torus", torus},
          {"pictures", pictures}};
}

}  // namespace aspect::cli
