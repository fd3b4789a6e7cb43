#pragma once
// Keeps the preview's image representation in step with the document, off the UI thread: at
// open it takes the project's bake when it is fresh (aspect bake, or the editor's last save);
// after each edit (gathered for a moment, so a slider drag bakes once) it bakes again from a
// copy of the samples, keeping every chart whose samples did not change
// (compress::ImageRepresentation::update). A newer edit cancels a bake under way. The result is
// a Preview: the representation, the chart triangles to draw it with and the per-eye slice.

#include <QElapsedTimer>
#include <QFutureWatcher>
#include <QObject>
#include <QTimer>

#include <atomic>
#include <memory>

#include "aspect/compress/image_representation.h"
#include "aspect/drawable/chart_mesh.h"
#include "aspect/drawable/eye_slice.h"
#include "document/project_document.h"

namespace aspect::editor {

struct Preview {
  std::shared_ptr<const compress::ImageRepresentation> representation;
  drawable::ChartMesh mesh;            // the charts with data
  drawable::ChartMesh navigationMesh;  // the same, coarser: drawn while the camera moves
  std::unique_ptr<drawable::EyeSlice> slice;
  uint64_t revision = 0;  // the document's samplesRevision() it shows
  compress::BakeStats stats;
  bool fromProjectBake = false;  // read from the project's cache, not baked here
};

class PreviewEngine : public QObject {
  Q_OBJECT

 public:
  explicit PreviewEngine(ProjectDocument& document, QObject* parent = nullptr);
  ~PreviewEngine() override;  // cancels a bake under way and waits for it

  // The latest finished preview (nullptr before the first, or when there are no samples). Its
  // slice is the viewport's to refill; the engine only reads the representation.
  const std::shared_ptr<Preview>& preview() const { return preview_; }
  bool baking() const { return baking_; }
  // True when the preview shows the document's current samples and settings.
  bool upToDate() const;
  // After a save: keeps the preview's bake in the project's cache (compress/representation_cache.h)
  // when it shows what was saved, in the background, so the next open (and aspect render
  // --method image) need not bake again. True when a store was started.
  bool keepBakeInProject();
  bool storingBake() const { return storing_; }
  // Milliseconds the engine waits after an edit that comes in runs (a slider drag, a camera
  // alignment, a stroke under way: edits within kRunGapMs of the one before) before baking, so
  // that a run bakes once; an edit on its own (an undo, an import) and a stroke's end wait at
  // most kPromptDelayMs.
  void setDelay(int milliseconds) { gatherMs_ = pendingMs_ = milliseconds; }
  static constexpr int kPromptDelayMs = 50;
  static constexpr int kRunGapMs = 300;

 Q_SIGNALS:
  void previewReady();                    // preview() is new
  void progressChanged(double fraction);  // while baking, 0 to 1
  void statusChanged(const QString& text);
  void bakeKept(const QString& problem);  // empty on success

 private:
  void schedule(int milliseconds);
  void start();
  void finished();

  ProjectDocument& document_;
  QTimer delay_;
  int gatherMs_ = 400;
  int pendingMs_ = 400;     // the delay the latest edit asked for
  QElapsedTimer lastEdit_;  // since the latest edit of samples or settings
  ChangeEvent::Kind lastKind_ = ChangeEvent::Kind::Saved;
  QFutureWatcher<std::shared_ptr<Preview>> watcher_;
  QFutureWatcher<Status> store_;
  bool storing_ = false;
  std::shared_ptr<std::atomic<bool>> cancel_;
  std::shared_ptr<Preview> preview_;
  bool firstBake_ = true;
  // From start() until finished() has taken the result (QFutureWatcher::isRunning() turns false
  // before its finished signal is delivered).
  bool baking_ = false;
};

}  // namespace aspect::editor
