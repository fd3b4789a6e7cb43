#include "document/project_document.h"

#include <algorithm>
#include <cmath>

#include "aspect/camera/preset_views.h"
#include "aspect/capture/snapshot.h"
#include "aspect/util/check.h"
#include "document/commands.h"

namespace aspect::editor {
namespace {

constexpr char kLockHolder[] = "aspect-editor";

std::string quoted(const std::string& name) {
  return "\"" + name + "\"";
}

}  // namespace

ProjectDocument::ProjectDocument(workspace::Workspace workspace,
                                 std::optional<project::ProjectLock> lock)
    : workspace_(std::move(workspace)), lock_(std::move(lock)) {
  strokeFlush_.setSingleShot(true);
  strokeFlush_.setInterval(kStrokeFlushMs);
  connect(&strokeFlush_, &QTimer::timeout, this, &ProjectDocument::flushStroke);
  connect(&undoStack_, &QUndoStack::cleanChanged, this, [this] {
    notify({ChangeEvent::Kind::Saved, {}, {}});
  });
}

ProjectDocument::~ProjectDocument() {
  // The commands refer to the document: they go first.
  undoStack_.clear();
}

Expected<std::unique_ptr<ProjectDocument>> ProjectDocument::open(
    const std::filesystem::path& manifestPath, std::chrono::milliseconds lockWait) {
  auto lock = project::ProjectLock::acquire(manifestPath, project::ProjectLock::Mode::Exclusive,
                                            lockWait, kLockHolder);
  if (!lock) return lock.error();
  auto workspace = workspace::Workspace::open(manifestPath);
  if (!workspace) return workspace.error();
  return std::unique_ptr<ProjectDocument>(
      new ProjectDocument(std::move(*workspace), std::move(*lock)));
}

Expected<std::unique_ptr<ProjectDocument>> ProjectDocument::create(
    const std::filesystem::path& meshPath) {
  auto project = project::Project::create(meshPath);
  if (!project) return project.error();
  auto workspace = workspace::Workspace::of(std::move(*project));
  if (!workspace) return workspace.error();
  return std::unique_ptr<ProjectDocument>(new ProjectDocument(std::move(*workspace), std::nullopt));
}

Expected<std::unique_ptr<ProjectDocument>> ProjectDocument::recover(
    const std::filesystem::path& autosaveManifest, const std::filesystem::path& original) {
  std::optional<project::ProjectLock> lock;
  if (!original.empty()) {
    auto held = project::ProjectLock::acquire(original, project::ProjectLock::Mode::Exclusive,
                                              std::chrono::milliseconds(2000), kLockHolder);
    if (!held) return held.error();
    lock = std::move(*held);
  }
  auto workspace = workspace::Workspace::open(autosaveManifest);
  if (!workspace) return workspace.error();
  workspace->manifestPath = original;
  auto document =
      std::unique_ptr<ProjectDocument>(new ProjectDocument(std::move(*workspace), std::move(lock)));
  document->recovered_ = true;
  return document;
}

Status ProjectDocument::save() {
  if (path().empty()) return Error{"the project has not been saved yet: choose where (save as)"};
  if (Status s = workspace_.project.save(path()); !s.ok()) return s;
  recovered_ = false;
  undoStack_.setClean();
  notify({ChangeEvent::Kind::Saved, {}, {}});
  return {};
}

Status ProjectDocument::saveAs(const std::filesystem::path& manifestPath) {
  if (!path().empty() &&
      project::resolveManifestPath(manifestPath) == project::resolveManifestPath(path()))
    return save();
  auto lock = project::ProjectLock::acquire(manifestPath, project::ProjectLock::Mode::Exclusive,
                                            std::chrono::milliseconds(2000), kLockHolder);
  if (!lock) return lock.error();
  if (Status s = workspace_.project.save(manifestPath); !s.ok()) return s;
  workspace_.manifestPath = manifestPath;
  lock_ = std::move(*lock);
  recovered_ = false;
  undoStack_.setClean();
  notify({ChangeEvent::Kind::Saved, {}, {}});
  return {};
}

// ---- Edits ------------------------------------------------------------------------------------

Status ProjectDocument::addView(const std::string& name, const camera::Camera& camera) {
  // Project::addView checks the name and picks the source id; the view is then taken out again
  // and handed to the command, which puts it back (and back again at every redo).
  auto added = workspace_.project.addView(name, camera);
  if (!added) return added.error();
  project::View view = *workspace_.project.takeView(name);
  undoStack_.push(new AddViewCommand(*this, project().views().size(), std::move(view)));
  return {};
}

Status ProjectDocument::addPresetViews(const std::vector<std::string>& names, int width,
                                       int height) {
  const std::vector<camera::PresetView> presets =
      camera::presetViews(workspace_.scene->tessellation().vertices(),
                          workspace_.scene->tessellation().frame(), width, height);
  std::vector<const camera::PresetView*> chosen;
  for (const camera::PresetView& preset : presets)
    if (names.empty() || std::find(names.begin(), names.end(), preset.name) != names.end())
      chosen.push_back(&preset);
  if (chosen.empty() || (!names.empty() && chosen.size() != names.size()))
    return Error{"no such preset view (the presets are the report's nine fish views)"};
  undoStack_.beginMacro(
      chosen.size() == 1 ? QString("Add the %1 view").arg(QString::fromStdString(chosen[0]->name))
                         : QString("Add %1 preset views").arg(chosen.size()));
  Status added;
  for (const camera::PresetView* preset : chosen) {
    added = addView(freeViewName(preset->name), preset->camera);
    if (!added.ok()) break;
  }
  undoStack_.endMacro();
  if (!added.ok()) undoStack_.undo();  // none of them, rather than some
  return added;
}

Status ProjectDocument::removeView(const std::string& name) {
  if (!project().findView(name)) return Error{"no view named " + quoted(name)};
  undoStack_.push(new RemoveViewCommand(*this, name));
  return {};
}

Status ProjectDocument::renameView(const std::string& from, const std::string& to) {
  if (!project().findView(from)) return Error{"no view named " + quoted(from)};
  if (from == to) return {};
  if (!project::isValidViewName(to))
    return Error{"view name " + quoted(to) + " must be 1 to 64 characters from A-Z a-z 0-9 _ . -"};
  if (project().findView(to)) return Error{"a view named " + quoted(to) + " already exists"};
  undoStack_.push(new RenameViewCommand(*this, from, to));
  return {};
}

Status ProjectDocument::moveView(const std::string& name, size_t index) {
  const auto from = project().indexOf(name);
  if (!from) return Error{"no view named " + quoted(name)};
  index = std::min(index, project().views().size() - 1);
  if (index == *from) return {};
  undoStack_.push(new MoveViewCommand(*this, name, *from, index));
  return {};
}

Status ProjectDocument::setViewCamera(const std::string& name, const camera::Camera& camera,
                                      const QString& actionText, int mergeKey) {
  const project::View* v = project().findView(name);
  if (!v) return Error{"no view named " + quoted(name)};
  if (auto problem = workspace::cameraProblem(*v, camera)) return Error{*problem};
  undoStack_.push(new SetViewCameraCommand(*this, name, v->camera, camera, actionText, mergeKey));
  return {};
}

Status ProjectDocument::setViewWeight(const std::string& name, float weight) {
  const project::View* v = project().findView(name);
  if (!v) return Error{"no view named " + quoted(name)};
  if (!(weight >= 0.0f) || !std::isfinite(weight))
    return Error{"a view's weight must be 0 or more (view " + quoted(name) + ")"};
  if (weight == v->weight) return {};
  undoStack_.push(new SetViewWeightCommand(*this, name, v->weight, weight));
  return {};
}

Status ProjectDocument::setViewImage(const std::string& name, ViewImage image,
                                     const QString& actionText) {
  const project::View* v = project().findView(name);
  if (!v) return Error{"no view named " + quoted(name)};
  for (const samples::Sample& s : image.samples)
    if (s.source != v->source)
      return Error{"samples of another source cannot be given to view " + quoted(name)};
  undoStack_.push(new SetViewImageCommand(*this, name, std::move(image), actionText));
  return {};
}

Status ProjectDocument::setSettings(const project::Settings& settings) {
  if (settings.samplesPerDirection < project::kMinSamplesPerDirection ||
      settings.samplesPerDirection > project::kMaxSamplesPerDirection)
    return Error{"samples per direction must be " +
                 std::to_string(project::kMinSamplesPerDirection) + " to " +
                 std::to_string(project::kMaxSamplesPerDirection)};
  if (settings.directionBinTarget < project::kMinDirectionBins ||
      settings.directionBinTarget > project::kMaxDirectionBins)
    return Error{"direction bins must be " + std::to_string(project::kMinDirectionBins) + " to " +
                 std::to_string(project::kMaxDirectionBins)};
  const project::Settings& now = project().settings();
  if (settings.samplesPerDirection == now.samplesPerDirection && settings.yiq == now.yiq &&
      settings.directionBinTarget == now.directionBinTarget)
    return {};
  undoStack_.push(new SetSettingsCommand(*this, now, settings));
  return {};
}

Status ProjectDocument::setLayerVisible(const std::string& name, bool paintLayer, bool visible) {
  const project::View* v = project().findView(name);
  if (!v) return Error{"no view named " + quoted(name)};
  if ((paintLayer ? v->paintVisible : v->imageVisible) == visible) return {};
  undoStack_.push(new SetLayerVisibleCommand(*this, name, paintLayer, visible));
  return {};
}

Status ProjectDocument::clearPaint(const std::string& name) {
  const project::View* v = project().findView(name);
  if (!v) return Error{"no view named " + quoted(name)};
  if (!v->paint && !layers_.count(v->source)) return {};
  undoStack_.push(new ClearPaintCommand(*this, name));
  return {};
}

const io::ImageRGBA* ProjectDocument::paintLayer(const std::string& name, std::string* problem) {
  project::View* v = workspace_.project.findView(name);
  if (!v) {
    if (problem) *problem = "no view named " + quoted(name);
    return nullptr;
  }
  if (auto it = layers_.find(v->source); it != layers_.end()) return &it->second;
  if (v->paint) {
    auto read = io::readImage(*v->paint);
    if (!read) {
      if (problem) *problem = read.error().message;
      return nullptr;
    }
    if (read->width != v->camera.width() || read->height != v->camera.height()) {
      if (problem) *problem = v->paint->string() + ": the paint layer is not the camera's size";
      return nullptr;
    }
    return &(layers_[v->source] = std::move(*read));
  }
  return &(layers_[v->source] = io::ImageRGBA(v->camera.width(), v->camera.height()));
}

Status ProjectDocument::beginStroke(const std::string& name, const paint::Brush& brush) {
  if (stroke_) return Error{"a stroke is under way"};
  std::string problem;
  if (!paintLayer(name, &problem)) return Error{problem};
  project::View& v = view(name);
  stroke_.emplace();
  stroke_->view = name;
  stroke_->painter = std::make_unique<paint::StrokePainter>(layers_[v.source], brush);
  stroke_->viewHadPaint = v.paint.has_value();
  strokeBrush_ = brush;
  startLiveSamples(v);
  return {};
}

void ProjectDocument::prepareStroke(const std::string& name) {
  project::View* v = workspace_.project.findView(name);
  if (!v) return;
  if (v->image) {
    StrokeImage& cached = strokeImages_[v->source];
    if (cached.path != *v->image || !cached.image) {
      auto image = io::readImage(*v->image);
      cached.path = *v->image;
      cached.image = image ? std::make_shared<const io::ImageRGBA>(std::move(*image)) : nullptr;
    }
  }
  // Splicing a stroke's samples needs each sample's pixel: known after the editor's own
  // captures; after an open or an import the view is captured once more (the same samples, with
  // their pixels).
  auto pixels = samplePixels_.find(v->source);
  if (v->samples.empty()) {
    samplePixels_[v->source].clear();
  } else if (pixels == samplePixels_.end() || pixels->second.size() != v->samples.size()) {
    std::vector<uint32_t> found;
    const auto layer = layers_.find(v->source);
    auto captured = workspace::captureView(
        *workspace_.surface.atlas, *workspace_.scene, *v,
        layer != layers_.end() && v->paint ? &layer->second : nullptr, {}, &found);
    if (!captured) return;
    v->samples = std::move(*captured);
    samplePixels_[v->source] = std::move(found);
  }
}

void ProjectDocument::startLiveSamples(project::View& v) {
  if (!v.paintVisible) return;  // the paint takes no part in the samples
  StrokeInProgress& stroke = *stroke_;
  prepareStroke(v.name);
  if (v.image && v.imageVisible) {
    stroke.image = strokeImages_[v.source].image;
    if (!stroke.image || stroke.image->width != v.camera.width() ||
        stroke.image->height != v.camera.height())
      return;
  }
  const auto pixels = samplePixels_.find(v.source);
  if (pixels == samplePixels_.end() || pixels->second.size() != v.samples.size()) return;
  stroke.composite = paint::composite(stroke.image.get(), &layers_[v.source]);
  stroke.live = true;
}

void ProjectDocument::flushStroke() {
  strokeFlush_.stop();
  if (!stroke_ || !stroke_->live || stroke_->pending.empty()) return;
  StrokeInProgress& stroke = *stroke_;
  const paint::PixelRect rect = stroke.pending;
  stroke.pending = {};
  project::View& v = view(stroke.view);
  paint::compositeInto(stroke.composite, stroke.image.get(), &layers_[v.source], rect);
  capture::SnapshotOptions options;
  options.region = raycast::PixelRect{rect.x0, rect.y0, rect.x1, rect.y1};
  std::vector<uint32_t> newPixels;
  options.samplePixels = &newPixels;
  auto captured = capture::captureSnapshot(*workspace_.surface.atlas, *workspace_.scene, v.camera,
                                           stroke.composite, v.source, v.name, options);
  if (!captured) return;  // the stroke's end captures the whole view again anyway
  // The view's samples outside the region stay; those inside are the region's new ones.
  std::vector<uint32_t>& pixels = samplePixels_[v.source];
  const uint32_t width = uint32_t(v.camera.width());
  std::vector<samples::Sample> kept;
  std::vector<uint32_t> keptPixels;
  kept.reserve(v.samples.size() + captured->size());
  keptPixels.reserve(kept.capacity());
  std::vector<int> charts;
  for (size_t i = 0; i < v.samples.size(); ++i) {
    const int x = int(pixels[i] % width), y = int(pixels[i] / width);
    if (x >= rect.x0 && x < rect.x1 && y >= rect.y0 && y < rect.y1) {
      charts.push_back(int(v.samples[i].chart));
      continue;
    }
    kept.push_back(v.samples[i]);
    keptPixels.push_back(pixels[i]);
  }
  for (const samples::Sample& s : *captured) charts.push_back(int(s.chart));
  kept.insert(kept.end(), captured->begin(), captured->end());
  keptPixels.insert(keptPixels.end(), newPixels.begin(), newPixels.end());
  v.samples = std::move(kept);
  pixels = std::move(keptPixels);
  // The store: the view's samples in the charts the region touches, re-binned there alone.
  std::sort(charts.begin(), charts.end());
  charts.erase(std::unique(charts.begin(), charts.end()), charts.end());
  std::vector<samples::Sample> inCharts;
  for (const samples::Sample& s : v.samples)
    if (std::binary_search(charts.begin(), charts.end(), int(s.chart))) inCharts.push_back(s);
  workspace_.store->setSourceInCharts(v.source, charts, inCharts);
  notify({ChangeEvent::Kind::StrokeSamples, v.name, {}});
}

paint::PixelRect ProjectDocument::strokeTo(const paint::StrokePoint& point) {
  if (!stroke_) return {};
  const paint::PixelRect changed = stroke_->painter->addPoint(point);
  if (changed.empty()) return changed;
  Q_EMIT paintChanged(stroke_->view, changed);
  if (stroke_->live) {
    stroke_->pending.unite(changed);
    if (!strokeFlush_.isActive()) strokeFlush_.start();
  }
  return changed;
}

Status ProjectDocument::endStroke() {
  if (!stroke_) return Error{"no stroke is under way"};
  strokeFlush_.stop();  // the command captures the whole view
  StrokeInProgress stroke = std::move(*stroke_);
  stroke_.reset();
  const paint::PixelRect rect = stroke.painter->changed();
  if (rect.empty()) return {};
  project::View& v = view(stroke.view);
  const io::ImageRGBA& layer = layers_[v.source];
  const io::ImageRGBA& before = stroke.painter->before();
  std::vector<float> oldPixels, newPixels;
  oldPixels.reserve(size_t(rect.x1 - rect.x0) * (rect.y1 - rect.y0) * 4);
  newPixels.reserve(oldPixels.capacity());
  for (int y = rect.y0; y < rect.y1; ++y) {
    oldPixels.insert(oldPixels.end(), before.at(rect.x0, y), before.at(rect.x1 - 1, y) + 4);
    newPixels.insert(newPixels.end(), layer.at(rect.x0, y), layer.at(rect.x1 - 1, y) + 4);
  }
  undoStack_.push(new PaintStrokeCommand(*this, stroke.view, rect, std::move(oldPixels),
                                         std::move(newPixels), strokeBrush_.eraser,
                                         stroke.viewHadPaint));
  return {};
}

std::string ProjectDocument::freeViewName(const std::string& stem) const {
  if (!project().findView(stem)) return stem;
  for (int i = 2;; ++i) {
    const std::string name = stem + "-" + std::to_string(i);
    if (!project().findView(name)) return name;
  }
}

// ---- Applied by the commands ------------------------------------------------------------------

project::View& ProjectDocument::view(const std::string& name) {
  project::View* v = workspace_.project.findView(name);
  ASPECT_CHECK_MSG(v, "the undo stack refers to a view the project lacks: " + name);
  return *v;
}

void ProjectDocument::notify(ChangeEvent event) {
  if (event.kind == ChangeEvent::Kind::ViewAdded || event.kind == ChangeEvent::Kind::ViewRemoved ||
      event.kind == ChangeEvent::Kind::ViewSamples || event.kind == ChangeEvent::Kind::Settings ||
      event.kind == ChangeEvent::Kind::StrokeSamples)
    ++samplesRevision_;
  if (event.kind != ChangeEvent::Kind::Saved) ++editRevision_;
  Q_EMIT changed(event);
}

void ProjectDocument::applyInsertView(size_t index, TakenView taken) {
  project::View& view = taken.view;
  if (taken.layer) layers_[view.source] = std::move(*taken.layer);
  const std::string name = view.name;
  const samples::SourceId source = view.source;
  const float weight = view.weight;
  const std::vector<samples::Sample> samples = view.samples;
  const Status inserted = workspace_.project.insertView(index, std::move(view));
  ASPECT_CHECK_MSG(inserted.ok(), inserted.ok() ? "" : inserted.error().message);
  workspace_.store->setSource(source, samples);
  workspace_.store->setSourceWeight(source, weight);
  notify({ChangeEvent::Kind::ViewAdded, name, {}});
}

TakenView ProjectDocument::applyTakeView(const std::string& name) {
  std::optional<project::View> v = workspace_.project.takeView(name);
  ASPECT_CHECK_MSG(v.has_value(), "the undo stack refers to a view the project lacks: " + name);
  workspace_.store->removeSource(v->source);
  samplePixels_.erase(v->source);
  strokeImages_.erase(v->source);
  // The layer leaves with the view: its source id may be given to a new view.
  TakenView taken{std::move(*v), std::nullopt};
  if (auto layer = layers_.find(taken.view.source); layer != layers_.end()) {
    taken.layer = std::move(layer->second);
    layers_.erase(layer);
  }
  notify({ChangeEvent::Kind::ViewRemoved, name, {}});
  return taken;
}

void ProjectDocument::applyRename(const std::string& from, const std::string& to) {
  const Status renamed = workspace_.project.renameView(from, to);
  ASPECT_CHECK_MSG(renamed.ok(), renamed.ok() ? "" : renamed.error().message);
  notify({ChangeEvent::Kind::ViewRenamed, to, from});
}

void ProjectDocument::applyMove(const std::string& name, size_t index) {
  ASPECT_CHECK(workspace_.project.moveView(name, index));
  notify({ChangeEvent::Kind::ViewMoved, name, {}});
}

void ProjectDocument::applyWeight(const std::string& name, float weight) {
  project::View& v = view(name);
  v.weight = weight;
  workspace_.store->setSourceWeight(v.source, weight);
  notify({ChangeEvent::Kind::ViewSamples, name, {}});
}

void ProjectDocument::applyCamera(const std::string& name, const camera::Camera& camera) {
  project::View& v = view(name);
  v.camera = camera;
  notify({ChangeEvent::Kind::ViewCamera, name, {}});
  recapture(v);
}

ViewImage ProjectDocument::applyViewImage(const std::string& name, ViewImage image) {
  project::View& v = view(name);
  ViewImage previous{std::move(v.image), std::move(v.samples)};
  v.image = std::move(image.image);
  v.samples = std::move(image.samples);
  samplePixels_.erase(v.source);  // captured elsewhere: found again at the next stroke
  strokeImages_.erase(v.source);  // read again too (the same file may hold another picture)
  workspace_.store->setSource(v.source, v.samples);
  notify({ChangeEvent::Kind::ViewSamples, name, {}});
  return previous;
}

io::ImageRGBA& ProjectDocument::layerOf(project::View& v) {
  const io::ImageRGBA* layer = paintLayer(v.name);
  if (layer) return layers_[v.source];
  // A paint file that no longer reads: painting starts a fresh layer (the file stays as it was).
  return layers_[v.source] = io::ImageRGBA(v.camera.width(), v.camera.height());
}

Status ProjectDocument::storeLayer(project::View& v) {
  if (!paintFolder_) {
    paintFolder_ = std::make_unique<QTemporaryDir>();
    if (!paintFolder_->isValid()) {
      paintFolder_.reset();
      return Error{"cannot make a folder for the paint layers in the temporary folder"};
    }
  }
  const std::filesystem::path file = std::filesystem::path(paintFolder_->path().toStdString()) /
                                     ("paint-" + std::to_string(++paintFiles_) + ".png");
  if (Status s = io::writeImage(layers_[v.source], file); !s.ok()) return s;
  v.paint = file;
  return {};
}

void ProjectDocument::recapture(project::View& v) {
  const auto layer = layers_.find(v.source);
  std::vector<uint32_t> pixels;
  auto captured = workspace::captureView(
      *workspace_.surface.atlas, *workspace_.scene, v,
      layer != layers_.end() && v.paint ? &layer->second : nullptr, {}, &pixels);
  captureProblem_ = captured ? std::string() : captured.error().message;
  v.samples = captured ? std::move(*captured) : std::vector<samples::Sample>();
  if (captured)
    samplePixels_[v.source] = std::move(pixels);
  else
    samplePixels_.erase(v.source);
  workspace_.store->setSource(v.source, v.samples);
  notify({ChangeEvent::Kind::ViewSamples, v.name, {}});
}

void ProjectDocument::applyPaint(const std::string& name, const paint::PixelRect& rect,
                                 const std::vector<float>& pixels, bool layerStays) {
  project::View& v = view(name);
  if (!layerStays) {  // the first stroke undone: the view has no paint again
    layers_.erase(v.source);
    v.paint.reset();
    Q_EMIT paintChanged(name, {0, 0, v.camera.width(), v.camera.height()});
    recapture(v);
    return;
  }
  io::ImageRGBA& layer = layerOf(v);
  const size_t row = size_t(rect.x1 - rect.x0) * 4;
  for (int y = rect.y0; y < rect.y1; ++y)
    std::copy_n(pixels.data() + size_t(y - rect.y0) * row, row, layer.at(rect.x0, y));
  if (Status s = storeLayer(v); !s.ok()) captureProblem_ = s.error().message;
  Q_EMIT paintChanged(name, rect);
  recapture(v);
}

void ProjectDocument::applyLayerVisible(const std::string& name, bool paintLayer, bool visible) {
  project::View& v = view(name);
  (paintLayer ? v.paintVisible : v.imageVisible) = visible;
  recapture(v);
}

std::optional<io::ImageRGBA> ProjectDocument::applyPaintLayer(const std::string& name,
                                                              std::optional<io::ImageRGBA> layer) {
  project::View& v = view(name);
  std::optional<io::ImageRGBA> previous;
  if (v.paint || layers_.count(v.source)) previous = layerOf(v);
  if (layer) {
    layers_[v.source] = std::move(*layer);
    if (Status s = storeLayer(v); !s.ok()) captureProblem_ = s.error().message;
  } else {
    layers_.erase(v.source);
    v.paint.reset();
  }
  const paint::PixelRect all{0, 0, v.camera.width(), v.camera.height()};
  Q_EMIT paintChanged(name, all);
  recapture(v);
  return previous;
}

void ProjectDocument::applySettings(const project::Settings& settings) {
  const bool rebin = settings.directionBinTarget != project().settings().directionBinTarget;
  workspace_.project.settings() = settings;
  if (rebin) {  // the bins themselves change: every view's samples are binned again
    samples::BinningOptions binning;
    binning.directionBinTarget = settings.directionBinTarget;
    auto store = std::make_unique<samples::SampleStore>(*workspace_.surface.atlas, binning);
    for (const project::View& v : project().views()) {
      store->setSource(v.source, v.samples);
      store->setSourceWeight(v.source, v.weight);
    }
    workspace_.store = std::move(store);
  }
  notify({ChangeEvent::Kind::Settings, {}, {}});
}

}  // namespace aspect::editor
