#pragma once
// Autosave: while a document has changes no save holds, a copy of its project is saved every
// interval, in the background, into a folder of its own under the user's data folder, beside a
// note naming the project it is a copy of. The autosave is an ordinary project (saved by the
// core's atomic Project::save), so a crash or kill -9 at any moment leaves the previous autosave
// whole. A save of the document, or a close without changes, empties the folder.
//
// Each editor session holds the lock of its own autosave (project/project_lock.h; the kernel
// drops it when the process dies), so an autosave whose lock is free was left by an editor that
// did not close normally: findOrphanedAutosaves lists those, for the window to offer at start.

#include <QDateTime>
#include <QFutureWatcher>
#include <QObject>
#include <QTimer>

#include <filesystem>
#include <optional>
#include <vector>

#include "document/project_document.h"

namespace aspect::editor {

struct Autosave {
  std::filesystem::path folder;    // the autosave's own folder
  std::filesystem::path manifest;  // the project saved in it
  std::filesystem::path original;  // the project it is a copy of; empty: never saved
  QDateTime savedAt;
};

// QStandardPaths' application data folder + "/autosave".
std::filesystem::path defaultAutosaveRoot();

// The autosaves under `root` whose editor is gone (their lock is free), newest first. Each is
// returned locked, so two editors starting together do not both offer it.
struct OrphanedAutosave {
  Autosave autosave;
  project::ProjectLock lock;
};
std::vector<OrphanedAutosave> findOrphanedAutosaves(const std::filesystem::path& root);
// Removes an autosave's folder.
void discardAutosave(const Autosave& autosave);

class Autosaver : public QObject {
  Q_OBJECT

 public:
  // Saves `document` every `intervalSeconds` while it has unsaved changes.
  Autosaver(ProjectDocument& document, const std::filesystem::path& root, int intervalSeconds);
  ~Autosaver() override;  // waits for a save under way; removes the folder

  // Saves now, on this thread, when the project changed since the last autosave.
  Status saveNow();
  // The folder this session autosaves into, and when it last did (null: never).
  const std::filesystem::path& folder() const { return folder_; }
  QDateTime lastSaved() const { return lastSaved_; }
  // An autosave this document was recovered from: kept (the document's files are in it) until
  // the document is saved, then removed.
  void adopt(OrphanedAutosave recovered);

 Q_SIGNALS:
  void saved(const QString& manifest);
  void failed(const QString& message);

 private:
  void tick();
  void clear();
  void documentChanged(const ChangeEvent& event);
  std::string note(const QDateTime& when) const;  // the autosave.json text

  ProjectDocument& document_;
  std::filesystem::path folder_, manifest_;
  std::optional<project::ProjectLock> lock_;
  std::optional<OrphanedAutosave> adopted_;
  QTimer timer_;
  QFutureWatcher<Status> job_;
  uint64_t savedRevision_ = 0;  // the document's editRevision() of the last autosave
  uint64_t jobRevision_ = 0;
  QDateTime lastSaved_;
};

}  // namespace aspect::editor
