#pragma once
// The project lock: one program writes a project at a time, and nobody reads it while it does.
//
// A project `NAME.aspect` is locked through the file `NAME.aspect.d/.lock` with flock(2). The
// kernel drops the lock when its holder ends in any way, kill -9 included, so a lock is never
// stale. Writers hold it exclusively for the whole load-modify-save (loading only after they hold
// it, so that they never save changes to a stale manifest); readers hold it shared while they
// load, since a save removes the sidecars the previous manifest named. The exclusive holder
// writes "PID DESCRIPTION" into the file so that a program refused the lock can name it, and
// empties it when it lets go. A symlinked manifest is locked as its target
// (resolveManifestPath), like load() and save().
//
// Policy: acquire() retries for up to `wait` and then is refused with a message naming the holder:
//   "fish.aspect: in use by process 1234 (aspect add-view); gave up after 60 s"
// (or "in use by another program" when the holder is a reader or has not said who it is).
//
// The folder is created by an exclusive lock if missing (not its parents), and removed again with
// the lock file when that lock ends without a manifest having been saved (a failed `new`). A
// shared lock creates nothing: without a folder there is nothing to protect, and in a folder this
// process may not write to, no writer can save either, so the reader goes on unlocked.
// POSIX only, like aspect/util/atomic_file.h. flock locks belong to an open file, so two locks
// taken in one process exclude each other as they would across processes.

#include <chrono>
#include <filesystem>
#include <string>
#include <string_view>

#include "aspect/util/expected.h"

namespace aspect::project {

class ProjectLock {
 public:
  enum class Mode { Shared, Exclusive };

  // Takes the lock of the project whose manifest is `manifestPath` (it need not exist yet).
  // `holder` describes this program to others (e.g. "aspect add-view"); exclusive locks only.
  // Fails after `wait` with the message above, or when the lock file cannot be made or opened.
  static Expected<ProjectLock> acquire(const std::filesystem::path& manifestPath, Mode mode,
                                       std::chrono::milliseconds wait,
                                       std::string_view holder = {});

  ProjectLock(ProjectLock&& other) noexcept;
  ProjectLock& operator=(ProjectLock&& other) noexcept;
  ProjectLock(const ProjectLock&) = delete;
  ProjectLock& operator=(const ProjectLock&) = delete;
  ~ProjectLock();

  // False for a reader that goes on unlocked (see above).
  bool held() const { return fd_ >= 0; }
  Mode mode() const { return mode_; }

 private:
  ProjectLock() = default;
  void release();

  int fd_ = -1;
  Mode mode_ = Mode::Shared;
  std::filesystem::path manifest_;  // resolved
};

// The lock file of a manifest: "fish.aspect" -> "fish.aspect.d/.lock" (after resolving links).
std::filesystem::path lockFilePath(const std::filesystem::path& manifestPath);

}  // namespace aspect::project
