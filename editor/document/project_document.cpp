#include "document/project_document.h"

#include <algorithm>
#include <cmath>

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
      event.kind == ChangeEvent::Kind::ViewSamples || event.kind == ChangeEvent::Kind::Settings)
    ++samplesRevision_;
  if (event.kind != ChangeEvent::Kind::Saved) ++editRevision_;
  Q_EMIT changed(event);
}

void ProjectDocument::applyInsertView(size_t index, project::View view) {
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

project::View ProjectDocument::applyTakeView(const std::string& name) {
  std::optional<project::View> v = workspace_.project.takeView(name);
  ASPECT_CHECK_MSG(v.has_value(), "the undo stack refers to a view the project lacks: " + name);
  workspace_.store->removeSource(v->source);
  notify({ChangeEvent::Kind::ViewRemoved, name, {}});
  return std::move(*v);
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

ViewImage ProjectDocument::applyViewImage(const std::string& name, ViewImage image) {
  project::View& v = view(name);
  ViewImage previous{std::move(v.image), std::move(v.samples)};
  v.image = std::move(image.image);
  v.samples = std::move(image.samples);
  workspace_.store->setSource(v.source, v.samples);
  notify({ChangeEvent::Kind::ViewSamples, name, {}});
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
