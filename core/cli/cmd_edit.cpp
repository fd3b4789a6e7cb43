// aspect show / remove-view / rename-view / set / paint: the command-line twins of the editor's
// edits, on the same core calls, so a batch run and an editing session mean the same thing.

#include <unistd.h>
#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "aspect/io/image_io.h"
#include "aspect/paint/brush.h"
#include "aspect/util/input_file.h"
#include "aspect/workspace/workspace.h"
#include "camera_args.h"
#include "cli_support.h"
#include "project_session.h"

namespace aspect::cli {
namespace {

project::View& existingView(ProjectSession& s, const std::string& name) {
  project::View* v = s.project.findView(name);
  if (!v) throw BadInput{s.manifestPath.string() + ": no view named \"" + name + "\""};
  return *v;
}

void addShow(CLI::App& app) {
  auto* cmd = app.add_subcommand("show", "List a project's settings and views");
  struct Args {
    std::string project;
    bool json = false;
  };
  auto args = std::make_shared<Args>();
  cmd->add_option("PROJECT", args->project, "Project manifest (NAME.aspect)")->required();
  cmd->add_flag("--json", args->json, "Print JSON instead of text");
  cmd->callback([args] {
    // The manifest and its sidecars only: no surface is built.
    const project::ProjectLock lock = orBadInput(project::ProjectLock::acquire(
        args->project, project::ProjectLock::Mode::Shared,
        std::chrono::milliseconds(std::llround(kDefaultLockWaitSeconds * 1000.0))));
    const project::Project p = orBadInput(project::Project::load(args->project));
    const project::Settings& st = p.settings();
    if (args->json) {
      nlohmann::ordered_json j;
      j["project"] = args->project;
      j["mesh"] = p.meshPath().filename().string();
      j["settings"] = {{"samples_per_direction", st.samplesPerDirection},
                       {"direction_bins", st.directionBinTarget},
                       {"yiq", st.yiq}};
      size_t total = 0;
      nlohmann::ordered_json views = nlohmann::ordered_json::array();
      for (const project::View& v : p.views()) {
        total += v.samples.size();
        views.push_back({{"name", v.name},
                         {"source", v.source},
                         {"width", v.camera.width()},
                         {"height", v.camera.height()},
                         {"weight", v.weight},
                         {"image", v.image ? nlohmann::ordered_json(v.image->filename().string())
                                           : nlohmann::ordered_json(nullptr)},
                         {"image_visible", v.imageVisible},
                         {"paint", v.paint.has_value()},
                         {"paint_visible", v.paintVisible},
                         {"samples", v.samples.size()}});
      }
      j["samples"] = total;
      j["views"] = std::move(views);
      std::printf("%s\n", j.dump(2).c_str());
      return;
    }
    size_t total = 0;
    for (const project::View& v : p.views()) total += v.samples.size();
    std::printf("%s: %zu views, %zu samples; %d samples per direction, %d direction bins%s\n",
                args->project.c_str(), p.views().size(), total, st.samplesPerDirection,
                st.directionBinTarget, st.yiq ? ", YIQ" : "");
    for (const project::View& v : p.views()) {
      std::string layers;
      if (v.image) layers += v.imageVisible ? "image" : "image (hidden)";
      if (v.paint)
        layers += std::string(layers.empty() ? "" : " + ") +
                  (v.paintVisible ? "paint" : "paint (hidden)");
      if (layers.empty()) layers = "camera only";
      std::printf("  %-16s %5dx%-5d weight %-5g %-24s %zu samples\n", v.name.c_str(),
                  v.camera.width(), v.camera.height(), double(v.weight), layers.c_str(),
                  v.samples.size());
    }
  });
}

void addRemoveView(CLI::App& app) {
  auto* cmd = app.add_subcommand("remove-view", "Delete a view and its samples");
  struct Args {
    std::string project, name;
    double wait = kDefaultLockWaitSeconds;
  };
  auto args = std::make_shared<Args>();
  cmd->add_option("PROJECT", args->project, "Project manifest (NAME.aspect)")->required();
  cmd->add_option("--name", args->name, "The view")->required();
  addLockWaitOption(*cmd, args->wait);
  cmd->callback([args] {
    ProjectSession s = ProjectSession::openForWriting(args->project, "remove-view", args->wait);
    existingView(s, args->name);
    s.project.removeView(args->name);
    s.save();
    std::printf("%s: view \"%s\" removed\n", args->project.c_str(), args->name.c_str());
  });
}

void addRenameView(CLI::App& app) {
  auto* cmd = app.add_subcommand("rename-view", "Rename a view");
  struct Args {
    std::string project, name, to;
    double wait = kDefaultLockWaitSeconds;
  };
  auto args = std::make_shared<Args>();
  cmd->add_option("PROJECT", args->project, "Project manifest (NAME.aspect)")->required();
  cmd->add_option("--name", args->name, "The view")->required();
  cmd->add_option("--to", args->to, "Its new name")->required();
  addLockWaitOption(*cmd, args->wait);
  cmd->callback([args] {
    ProjectSession s = ProjectSession::openForWriting(args->project, "rename-view", args->wait);
    existingView(s, args->name);
    orBadInput(s.project.renameView(args->name, args->to));
    s.save();
    std::printf("%s: view \"%s\" is now \"%s\"\n", args->project.c_str(), args->name.c_str(),
                args->to.c_str());
  });
}

void addSet(CLI::App& app) {
  auto* cmd =
      app.add_subcommand("set", "Change a project's settings, or a view's weight and layers");
  struct Args {
    std::string project, view, yiq, image, paint, camera;
    int k = 0, bins = 0;
    float weight = -1.0f;
    double wait = kDefaultLockWaitSeconds;
    CameraFitArgs fit;
  };
  auto args = std::make_shared<Args>();
  cmd->add_option("PROJECT", args->project, "Project manifest (NAME.aspect)")->required();
  cmd->add_option("-k,--samples-per-direction", args->k, "Samples per direction")
      ->check(CLI::Range(project::kMinSamplesPerDirection, project::kMaxSamplesPerDirection));
  cmd->add_option("--direction-bins", args->bins, "Icosahedral direction bins")
      ->check(CLI::Range(project::kMinDirectionBins, project::kMaxDirectionBins));
  cmd->add_option("--yiq", args->yiq, "Blend intensity and colour apart: on or off")
      ->check(CLI::IsMember({"on", "off"}));
  auto* view = cmd->add_option("--view", args->view, "The view --weight, --image, --paint change");
  cmd->add_option("--weight", args->weight, "The view's weight in the blend (0 hides it)")
      ->check(CLI::Range(0.0f, 1e30f))
      ->needs(view);
  cmd->add_option("--image", args->image, "Show or hide the view's image: shown or hidden")
      ->check(CLI::IsMember({"shown", "hidden"}))
      ->needs(view);
  cmd->add_option("--paint", args->paint, "Show or hide the view's paint: shown or hidden")
      ->check(CLI::IsMember({"shown", "hidden"}))
      ->needs(view);
  cmd->add_option("--camera", args->camera,
                  "Give the view this camera (JSON; the size of its image and paint, if any) and "
                  "capture its samples again")
      ->needs(view);
  addCameraFitOptions(*cmd, args->fit);
  addLockWaitOption(*cmd, args->wait);
  cmd->callback([args] {
    ProjectSession s = ProjectSession::openForWriting(args->project, "set", args->wait);
    project::Settings& st = s.project.settings();
    if (args->k > 0) st.samplesPerDirection = args->k;
    if (args->bins > 0) st.directionBinTarget = args->bins;
    if (!args->yiq.empty()) st.yiq = args->yiq == "on";
    if (args->fit.given() && args->view.empty())
      throw BadInput{
          "set: --offset, --scale, --rotation and --points fit a view's camera: give "
          "the view (--view)"};
    if (!args->view.empty()) {
      project::View& v = existingView(s, args->view);
      if (args->weight >= 0.0f) v.weight = args->weight;
      const bool cameraChanges = !args->camera.empty() || args->fit.given();
      if (cameraChanges) {
        const camera::Camera start =
            args->camera.empty() ? v.camera : orBadInput(camera::Camera::load(args->camera));
        const camera::Camera fitted = fittedCamera(start, args->fit);
        if (auto problem = workspace::cameraProblem(v, fitted))
          throw BadInput{args->project + ": " + *problem};
        v.camera = fitted;
      }
      const bool layersChange = cameraChanges || !args->image.empty() || !args->paint.empty();
      if (!args->image.empty()) v.imageVisible = args->image == "shown";
      if (!args->paint.empty()) v.paintVisible = args->paint == "shown";
      if (layersChange)  // the samples are the visible layers' composite
        v.samples = orBadInput(workspace::captureView(*s.surface.atlas, *s.scene, v));
    }
    s.save();
    std::printf("%s: %d samples per direction, %d direction bins%s\n", args->project.c_str(),
                st.samplesPerDirection, st.directionBinTarget, st.yiq ? ", YIQ" : "");
  });
}

void addPaint(CLI::App& app) {
  auto* cmd = app.add_subcommand(
      "paint", "Paint recorded strokes onto a view's paint layer and capture it as samples");
  struct Args {
    std::string project, view, strokes;
    double wait = kDefaultLockWaitSeconds;
  };
  auto args = std::make_shared<Args>();
  cmd->add_option("PROJECT", args->project, "Project manifest (NAME.aspect)")->required();
  cmd->add_option("--view", args->view, "The view painted from")->required();
  cmd->add_option("--strokes", args->strokes, "Strokes JSON (see README)")->required();
  addLockWaitOption(*cmd, args->wait);
  cmd->callback([args] {
    const std::string text =
        orBadInput(readInputFile(args->strokes, InputLimit{256 * kMiB, "a strokes file"}));
    const std::vector<paint::Stroke> strokes = orBadInput(paint::parseStrokes(text, args->strokes));
    ProjectSession s = ProjectSession::openForWriting(args->project, "paint", args->wait);
    project::View& v = existingView(s, args->view);
    io::ImageRGBA layer = v.paint ? orBadInput(io::readImage(*v.paint))
                                  : io::ImageRGBA(v.camera.width(), v.camera.height());
    if (layer.width != v.camera.width() || layer.height != v.camera.height())
      throw BadInput{v.paint->string() + ": the paint layer is not the camera's size"};
    const paint::PixelRect changed = orBadInput(paint::paintStrokes(layer, strokes, args->strokes));
    // The layer goes into the project by way of a file, as an editor's does.
    const std::filesystem::path file = std::filesystem::temp_directory_path() /
                                       ("aspect-paint-" + std::to_string(::getpid()) + ".png");
    orBadInput(io::writeImage(layer, file));
    v.paint = file;
    v.samples = orBadInput(workspace::captureView(*s.surface.atlas, *s.scene, v, &layer));
    const size_t samples = v.samples.size();
    try {
      s.save();
    } catch (...) {
      std::error_code ec;
      std::filesystem::remove(file, ec);
      throw;
    }
    std::error_code ec;
    std::filesystem::remove(file, ec);
    std::printf("%s: view \"%s\": %zu strokes painted (%dx%d pixels changed), %zu samples\n",
                args->project.c_str(), args->view.c_str(), strokes.size(), changed.x1 - changed.x0,
                changed.y1 - changed.y0, samples);
  });
}

}  // namespace

void addEditCommands(CLI::App& app) {
  addShow(app);
  addRemoveView(app);
  addRenameView(app);
  addSet(app);
  addPaint(app);
}

}  // namespace aspect::cli
