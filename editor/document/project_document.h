#pragma once
// The project an editor window works on (Tiled's shape, DESIGN.md section 2): it owns the core
// workspace (project, surface, ray scene, binned samples) and the undo stack. Every edit is a
// QUndoCommand (document/commands.h) that calls one of the apply* functions below, which keep
// the project and the sample store in step and emit changed(). The command line makes the same
// core calls, so an editing session and a batch run mean the same thing.
//
// The document holds the project's lock exclusively while it is open: another program's save
// would remove sidecars this one's manifest names.

#include <QObject>
#include <QUndoStack>

#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <QTemporaryDir>
#include <QTimer>

#include <map>

#include "aspect/paint/brush.h"
#include "aspect/project/project_lock.h"
#include "aspect/workspace/workspace.h"

namespace aspect::editor {

struct ChangeEvent {
  enum class Kind {
    ViewAdded,      // view: its name
    ViewRemoved,    // view: the name it had
    ViewRenamed,    // view: the new name, previousName: the old
    ViewMoved,      // the order of the views changed
    ViewSamples,    // a view's image, samples or weight changed
    StrokeSamples,  // a stroke under way changed a view's samples (ViewSamples follows at its end)
    ViewCamera,     // a view's camera changed (its samples follow with ViewSamples)
    Settings,       // samples per direction, YIQ, direction bins
    Saved,          // path() or the clean state changed
  };
  Kind kind;
  std::string view;
  std::string previousName;
};

// A view's image and the samples captured from it (both empty: a camera only).
struct ViewImage {
  std::optional<std::filesystem::path> image;
  std::vector<samples::Sample> samples;
};

// A view out of the project (deleted, or added and undone) with its paint layer as it was in
// memory: the layer's file holds it only to 8 bits, so an undo brings back exactly what was
// there, not its file.
struct TakenView {
  project::View view;
  std::optional<io::ImageRGBA> layer;
};

class ProjectDocument : public QObject {
  Q_OBJECT

 public:
  // Opens a saved project (waiting up to `lockWait` for another program using it). The error
  // names the file and the problem.
  static Expected<std::unique_ptr<ProjectDocument>> open(
      const std::filesystem::path& manifestPath,
      std::chrono::milliseconds lockWait = std::chrono::milliseconds(2000));
  // A new, unsaved project on a mesh (OBJ); refused when the mesh does not load.
  static Expected<std::unique_ptr<ProjectDocument>> create(const std::filesystem::path& meshPath);
  // A project recovered from an autosave (document/autosave.h): loaded from `autosaveManifest`,
  // to be saved to `original` (empty: a project never saved, saved with save as). It counts as
  // modified until then.
  static Expected<std::unique_ptr<ProjectDocument>> recover(
      const std::filesystem::path& autosaveManifest, const std::filesystem::path& original);
  ~ProjectDocument() override;

  const workspace::Workspace& workspace() const { return workspace_; }
  const project::Project& project() const { return workspace_.project; }
  const samples::SampleStore& store() const { return *workspace_.store; }
  // The manifest, or empty while the project has never been saved.
  const std::filesystem::path& path() const { return workspace_.manifestPath; }
  QUndoStack& undoStack() { return undoStack_; }
  bool isModified() const { return !undoStack_.isClean() || recovered_; }
  // Grows at every change of samples, weights or settings: what a preview must redraw for.
  uint64_t samplesRevision() const { return samplesRevision_; }
  // Grows at every change of the project (what an autosave must save again for).
  uint64_t editRevision() const { return editRevision_; }

  // Saves (atomically: project/project.h) to path(), or to a new path (save as: the lock moves
  // to it). On failure nothing on disk or in memory changes.
  Status save();
  Status saveAs(const std::filesystem::path& manifestPath);

  // ---- Edits: each checks its input, then pushes one undo command that applies it. ----------
  Status addView(const std::string& name, const camera::Camera& camera);
  // Some of the report's nine fish views (camera/preset_views.h; `names` empty: all nine),
  // framed on this surface at `width` x `height`, as one undo step. A name in use gets -2, -3...
  Status addPresetViews(const std::vector<std::string>& names, int width, int height);
  Status removeView(const std::string& name);
  Status renameView(const std::string& from, const std::string& to);
  Status moveView(const std::string& name, size_t index);
  // Weight 0 hides the view's samples from the blend without removing them.
  Status setViewWeight(const std::string& name, float weight);
  // Gives the view another camera; its image and paint stay as they are and its samples are
  // captured again. Changes with the same `mergeKey` (> 0: one camera dialog's session, an
  // alignment being dragged) merge into one undo step.
  Status setViewCamera(const std::string& name, const camera::Camera& camera,
                       const QString& actionText, int mergeKey = 0);
  // Replaces the view's image and samples (captured by document/image_import.h).
  Status setViewImage(const std::string& name, ViewImage image, const QString& actionText);
  // Consecutive changes of the same setting merge into one undo step (a slider's drag).
  Status setSettings(const project::Settings& settings);
  // Shows or hides a view's image or paint layer (its samples are captured again).
  Status setLayerVisible(const std::string& name, bool paintLayer, bool visible);
  // Removes a view's paint (undo brings it back).
  Status clearPaint(const std::string& name);

  // ---- Painting: a stroke is one undo step, its dabs applied as they come. ------------------
  // The view's paint layer (transparent at the camera's size if it has none); nullptr (with
  // the error in `problem`) when its file no longer reads.
  const io::ImageRGBA* paintLayer(const std::string& name, std::string* problem = nullptr);
  Status beginStroke(const std::string& name, const paint::Brush& brush);
  // What beginStroke needs to know of the view's samples, found ahead (a capture of the view
  // after an open or an import, ~0.1 s): called when the viewport starts looking through it.
  void prepareStroke(const std::string& name);
  // Dabs to `point` (view pixels); returns the pixels changed, and emits paintChanged. The
  // stroke becomes samples as it goes: its latest dabs are captured a moment later
  // (flushStroke, kStrokeFlushMs), so the blend, the coverage and the bake follow the stroke.
  paint::PixelRect strokeTo(const paint::StrokePoint& point);
  // Captures the dabs since the last flush into the view's samples now: the region under them
  // only (capture::SnapshotOptions::region), spliced into the view's samples and the store's
  // charts there (samples::SampleStore::setSourceInCharts). Emits StrokeSamples.
  void flushStroke();
  static constexpr int kStrokeFlushMs = 100;
  // Pushes the stroke as one command; the view's samples are captured from the new layer.
  Status endStroke();
  bool stroking() const { return stroke_.has_value(); }

  // A name for a new view: `stem`, else stem-2, stem-3, ...
  std::string freeViewName(const std::string& stem) const;

  // ---- Applied by the undo commands; each emits changed(). -----------------------------------
  void applyInsertView(size_t index, TakenView taken);
  TakenView applyTakeView(const std::string& name);
  void applyRename(const std::string& from, const std::string& to);
  void applyMove(const std::string& name, size_t index);
  void applyWeight(const std::string& name, float weight);
  void applyCamera(const std::string& name, const camera::Camera& camera);
  // Returns what the view had.
  ViewImage applyViewImage(const std::string& name, ViewImage image);
  void applySettings(const project::Settings& settings);
  // Writes `pixels` (rect-sized, RGBA) into the view's layer at `rect`, saves the layer to a
  // session file and captures the view's samples again.
  // `layerStays` false: the view had no paint before this stroke, and has none now.
  void applyPaint(const std::string& name, const paint::PixelRect& rect,
                  const std::vector<float>& pixels, bool layerStays = true);
  void applyLayerVisible(const std::string& name, bool paintLayer, bool visible);
  // Replaces the view's whole paint layer (nullopt: no paint) and captures again; returns the
  // layer it had (nullopt: none).
  std::optional<io::ImageRGBA> applyPaintLayer(const std::string& name,
                                               std::optional<io::ImageRGBA> layer);
  // Why the last capture of a view's layers gave no samples (empty when it gave some).
  const std::string& captureProblem() const { return captureProblem_; }

 Q_SIGNALS:
  void changed(const aspect::editor::ChangeEvent& event);
  // Pixels of a view's paint layer changed (during a stroke, before the samples follow).
  void paintChanged(const std::string& view, const aspect::paint::PixelRect& rect);

 private:
  ProjectDocument(workspace::Workspace workspace, std::optional<project::ProjectLock> lock);
  project::View& view(const std::string& name);
  void notify(ChangeEvent event);
  io::ImageRGBA& layerOf(project::View& view);
  // Writes the view's layer to a new session file and points the view at it.
  Status storeLayer(project::View& view);
  // The view's samples from its visible layers.
  void recapture(project::View& view);
  // Readies a stroke's samples as it goes (StrokeInProgress::live).
  void startLiveSamples(project::View& view);

  struct StrokeInProgress {
    std::string view;
    std::unique_ptr<paint::StrokePainter> painter;
    bool viewHadPaint = false;  // undoing the stroke leaves the view without paint if not
    // Samples as the stroke goes (flushStroke): whether its paint takes part in the view's
    // samples, the view's image (read once) and its layers composited, and the dabs since the
    // last flush.
    bool live = false;
    std::shared_ptr<const io::ImageRGBA> image;
    io::ImageRGBA composite;
    paint::PixelRect pending;
  };

  workspace::Workspace workspace_;
  std::optional<project::ProjectLock> lock_;
  QUndoStack undoStack_;
  uint64_t samplesRevision_ = 0;
  uint64_t editRevision_ = 0;
  bool recovered_ = false;  // loaded from an autosave and not saved since
  // Paint layers in memory, by source id (stable across renames), and the session folder their
  // files go to until a save copies them into the project.
  std::map<samples::SourceId, io::ImageRGBA> layers_;
  std::unique_ptr<QTemporaryDir> paintFolder_;
  int paintFiles_ = 0;
  std::optional<StrokeInProgress> stroke_;
  QTimer strokeFlush_;
  // Each view's samples' pixels (y * width + x), in the order of View::samples, by source, as the
  // last capture gave them; a stroke splices its samples by them.
  std::map<samples::SourceId, std::vector<uint32_t>> samplePixels_;
  // The image file a view's strokes composite over, read once (prepareStroke).
  struct StrokeImage {
    std::filesystem::path path;
    std::shared_ptr<const io::ImageRGBA> image;
  };
  std::map<samples::SourceId, StrokeImage> strokeImages_;
  paint::Brush strokeBrush_;
  std::string captureProblem_;
};

}  // namespace aspect::editor

Q_DECLARE_METATYPE(aspect::editor::ChangeEvent)
Q_DECLARE_METATYPE(aspect::paint::PixelRect)
