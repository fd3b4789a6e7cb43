#include "preview/preview_engine.h"

#include <QtConcurrent/QtConcurrentRun>

#include <chrono>
#include <cmath>

#include "aspect/compress/representation_cache.h"
#include "aspect/reconstruct/reconstructor.h"

namespace aspect::editor {
namespace {

// What one bake reads: copies, so edits can go on while it runs.
struct BakeInput {
  samples::SampleStore store;
  compress::BakeOptions options;
  std::shared_ptr<const compress::ImageRepresentation> previous;
  // The preview shown (kept alive while this bake reads it): its meshes and its slice's surface
  // points are reused where the charts with data and the tiles are unchanged.
  std::shared_ptr<const Preview> shown;
  std::filesystem::path manifest;  // empty: no project bake to look up
  std::string key;
  uint64_t revision = 0;
};

std::shared_ptr<Preview> bakePreview(BakeInput input, std::shared_ptr<std::atomic<bool>> cancel,
                                     ProgressCallback progress) {
  auto preview = std::make_shared<Preview>();
  preview->revision = input.revision;
  const manifold::Atlas& atlas = input.store.atlas();
  if (!input.manifest.empty()) {
    compress::CacheLookup cached =
        compress::lookUpCachedRepresentation(input.manifest, input.key, atlas);
    if (cached.representation) {
      preview->representation =
          std::make_shared<compress::ImageRepresentation>(std::move(*cached.representation));
      preview->fromProjectBake = true;
    } else if (cached.stale && !input.previous) {
      input.previous = std::make_shared<compress::ImageRepresentation>(std::move(*cached.stale));
    }
  }
  if (!preview->representation) {
    const reconstruct::Reconstructor reconstructor(input.store);
    auto keepGoing = [&](double fraction) { return !*cancel && progress(fraction); };
    auto rep = input.previous
                   ? compress::ImageRepresentation::update(
                         *input.previous, reconstructor, input.options, keepGoing, &preview->stats)
                   : compress::ImageRepresentation::bake(reconstructor, input.options, keepGoing,
                                                         &preview->stats);
    if (!rep) return nullptr;
    preview->representation = std::make_shared<compress::ImageRepresentation>(std::move(*rep));
  }
  if (*cancel) return nullptr;
  const compress::ImageRepresentation& rep = *preview->representation;
  auto hasData = [&](int c) { return rep.chart(c).cells > 0; };
  const Preview* shown = input.shown.get();
  bool sameCharts = shown && shown->representation && &shown->representation->atlas() == &atlas &&
                    shown->representation->chartCount() == rep.chartCount();
  for (int c = 0; sameCharts && c < rep.chartCount(); ++c)
    sameCharts = hasData(c) == (shown->representation->chart(c).cells > 0);
  if (sameCharts) {  // a mesh depends on the atlas and which charts it draws, nothing else
    preview->mesh = shown->mesh;
    preview->navigationMesh = shown->navigationMesh;
  } else {
    preview->mesh = drawable::ChartMesh::buildForDisplay(atlas, hasData);
    preview->navigationMesh =
        drawable::ChartMesh::buildForDisplay(atlas, hasData, drawable::kNavigationRelativeTolerance,
                                             drawable::kNavigationMinSegmentsPerEdge);
  }
  if (*cancel) return nullptr;
  preview->slice = std::make_unique<drawable::EyeSlice>(
      rep, drawable::EyeSliceOptions{}, shown && shown->slice ? shown->slice.get() : nullptr);
  return preview;
}

}  // namespace

PreviewEngine::PreviewEngine(ProjectDocument& document, QObject* parent)
    : QObject(parent), document_(document) {
  delay_.setSingleShot(true);
  connect(&delay_, &QTimer::timeout, this, &PreviewEngine::start);
  connect(&watcher_, &QFutureWatcher<std::shared_ptr<Preview>>::finished, this,
          &PreviewEngine::finished);
  connect(&store_, &QFutureWatcher<Status>::finished, this, [this] {
    storing_ = false;
    const Status s = store_.result();
    Q_EMIT bakeKept(s.ok() ? QString() : QString::fromStdString(s.error().message));
  });
  connect(&document_, &ProjectDocument::changed, this, [this](const ChangeEvent& e) {
    using Kind = ChangeEvent::Kind;
    const bool samplesEdit = e.kind == Kind::ViewSamples || e.kind == Kind::StrokeSamples ||
                             e.kind == Kind::Settings || e.kind == Kind::ViewRemoved ||
                             e.kind == Kind::ViewAdded || e.kind == Kind::ViewCamera;
    // A save, a rename or a reorder changes no samples: it leaves a wait under way alone.
    if (!samplesEdit) {
      if (!upToDate() && !delay_.isActive() && !baking_) schedule(pendingMs_);
      return;
    }
    // Prompt for an edit on its own (an undo, an import) and for a stroke's end (its samples
    // right after the stroke's own); the gather for edits in runs (slider drags, a camera
    // alignment, a stroke under way), which come within a moment of the one before.
    const bool strokeEnd = e.kind == Kind::ViewSamples && lastKind_ == Kind::StrokeSamples;
    const bool alone =
        e.kind == Kind::ViewSamples && (!lastEdit_.isValid() || lastEdit_.elapsed() > kRunGapMs);
    lastKind_ = e.kind;
    lastEdit_.start();
    if (upToDate()) return;
    schedule(strokeEnd || alone ? std::min(gatherMs_, kPromptDelayMs) : gatherMs_);
  });
  QTimer::singleShot(0, this, &PreviewEngine::start);
}

PreviewEngine::~PreviewEngine() {
  if (cancel_) *cancel_ = true;
  watcher_.waitForFinished();
  store_.waitForFinished();
}

bool PreviewEngine::keepBakeInProject() {
  if (storing_ || !preview_ || !upToDate() || preview_->fromProjectBake || document_.path().empty())
    return false;
  compress::StoreOptions options;
  options.key = compress::bakeKey(document_.project(),
                                  workspace::bakeOptions(document_.project().settings()));
  std::shared_ptr<const compress::ImageRepresentation> rep = preview_->representation;
  const std::filesystem::path manifest = document_.path();
  storing_ = true;
  store_.setFuture(QtConcurrent::run([rep, manifest, options] {
    // The document holds the project's lock for writing, as storing needs.
    return compress::storeCachedRepresentation(*rep, manifest, options);
  }));
  return true;
}

bool PreviewEngine::upToDate() const {
  if (document_.store().sampleCount() == 0) return !preview_;
  return preview_ && preview_->revision == document_.samplesRevision();
}

void PreviewEngine::schedule(int milliseconds) {
  pendingMs_ = milliseconds;
  if (cancel_ && baking_) *cancel_ = true;  // its result is out of date already
  delay_.start(milliseconds);
}

void PreviewEngine::start() {
  if (baking_) return;  // finished() starts the next one
  if (document_.store().sampleCount() == 0) {
    if (preview_) {
      preview_.reset();
      Q_EMIT previewReady();
    }
    Q_EMIT statusChanged(tr("No samples yet: import an image into a view"));
    return;
  }
  if (upToDate()) return;
  BakeInput input{document_.store(),
                  workspace::bakeOptions(document_.project().settings()),
                  preview_ ? preview_->representation : nullptr,
                  preview_,
                  {},
                  {},
                  document_.samplesRevision()};
  // The project's bake can only be current before the first edit.
  if (firstBake_ && !document_.path().empty() && !document_.isModified()) {
    input.manifest = document_.path();
    input.key = compress::bakeKey(document_.project(), input.options);
  }
  firstBake_ = false;
  cancel_ = std::make_shared<std::atomic<bool>>(false);
  // Progress is reported to the UI thread at each whole percent.
  auto lastPercent = std::make_shared<std::atomic<int>>(-1);
  ProgressCallback progress = [this, lastPercent](double fraction) {
    const int percent = int(std::floor(fraction * 100.0));
    if (lastPercent->exchange(percent) != percent)
      QMetaObject::invokeMethod(
          this, [this, fraction] { Q_EMIT progressChanged(fraction); }, Qt::QueuedConnection);
    return true;
  };
  Q_EMIT statusChanged(tr("Baking the preview\u2026"));
  Q_EMIT progressChanged(0.0);
  baking_ = true;
  watcher_.setFuture(QtConcurrent::run(bakePreview, std::move(input), cancel_, progress));
}

void PreviewEngine::finished() {
  baking_ = false;
  std::shared_ptr<Preview> result = watcher_.result();
  if (result) {
    preview_ = std::move(result);
    Q_EMIT progressChanged(1.0);
    const QString how = preview_->fromProjectBake ? tr("the project's bake")
                                                  : tr("%1 charts baked, %2 kept, %3 s")
                                                        .arg(preview_->stats.bakedCharts)
                                                        .arg(preview_->stats.keptCharts)
                                                        .arg(preview_->stats.seconds, 0, 'f', 1);
    Q_EMIT statusChanged(tr("Preview ready (%1)").arg(how));
    Q_EMIT previewReady();
  }
  if (!upToDate()) delay_.start(pendingMs_);
}

}  // namespace aspect::editor
