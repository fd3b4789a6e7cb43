#include "aspect/project/project_lock.h"

#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <thread>
#include <utility>

#include "aspect/project/project.h"

namespace aspect::project {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

namespace {

constexpr const char* kLockFileName = ".lock";
constexpr auto kFirstPoll = std::chrono::milliseconds(1);
constexpr auto kLongestPoll = std::chrono::milliseconds(50);

std::string errnoText() {
  return std::strerror(errno);
}

bool isAlive(long pid) {
  return pid > 0 && (::kill(pid_t(pid), 0) == 0 || errno == EPERM);
}

std::string seconds(std::chrono::milliseconds wait) {
  char text[32];
  std::snprintf(text, sizeof text, "%g", double(wait.count()) / 1000.0);
  return text;
}

// The refusal once `wait` has passed, naming the holder when the lock file says who it is and
// that process still lives (a holder killed mid-save leaves its line behind).
std::string busyMessage(int fd, const std::string& display, std::chrono::milliseconds wait) {
  char text[512] = {};
  const ssize_t n = ::pread(fd, text, sizeof text - 1, 0);
  std::string who = "another program";
  if (n > 0) {
    const std::string line(text, size_t(n));
    char* end = nullptr;
    const long pid = std::strtol(line.c_str(), &end, 10);
    if (end != line.c_str() && isAlive(pid)) {
      std::string description(end);
      description.erase(0, std::min(description.size(), description.find_first_not_of(' ')));
      description.erase(std::min(description.size(), description.find('\n')));
      who =
          "process " + std::to_string(pid) + (description.empty() ? "" : " (" + description + ")");
    }
  }
  std::string message = display + ": in use by " + who;
  if (wait.count() > 0) message += "; gave up after " + seconds(wait) + " s";
  return message;
}

bool sameFile(int fd, const fs::path& path) {
  struct stat opened {
  }, named{};
  return ::fstat(fd, &opened) == 0 && ::stat(path.c_str(), &named) == 0 &&
         opened.st_dev == named.st_dev && opened.st_ino == named.st_ino;
}

}  // namespace

fs::path lockFilePath(const fs::path& manifestPath) {
  return sidecarFolder(resolveManifestPath(manifestPath)) / kLockFileName;
}

Expected<ProjectLock> ProjectLock::acquire(const fs::path& manifestPath, Mode mode,
                                           std::chrono::milliseconds wait,
                                           std::string_view holder) {
  const std::string display = manifestPath.string();
  const fs::path manifest = resolveManifestPath(manifestPath);
  const fs::path folder = sidecarFolder(manifest);
  const fs::path lockPath = folder / kLockFileName;
  const bool exclusive = mode == Mode::Exclusive;
  const auto deadline = Clock::now() + wait;
  auto poll = std::chrono::duration_cast<Clock::duration>(kFirstPoll);

  // A lock taken on a file that was removed meanwhile (by the release of a failed `new`) guards
  // nothing, so the file is opened again until the lock is on the one at the path.
  for (;;) {
    if (exclusive && ::mkdir(folder.c_str(), 0777) != 0 && errno != EEXIST)
      return Error{display + ": cannot lock the project: " + folder.string() +
                   ": cannot create the folder (" + errnoText() + ")"};
    int fd = ::open(lockPath.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
    if (fd < 0 && !exclusive && (errno == EACCES || errno == EROFS || errno == EPERM))
      fd = ::open(lockPath.c_str(), O_RDONLY | O_CLOEXEC);
    if (fd < 0) {
      if (errno == ENOTDIR)
        return Error{display + ": cannot lock the project: " + folder.string() +
                     ": exists and is not a folder"};
      if (!exclusive && (errno == ENOENT || errno == EACCES || errno == EROFS || errno == EPERM))
        return ProjectLock();  // see the header: nothing to protect, or nobody can write
      return Error{display + ": cannot lock the project: " + lockPath.string() + ": " +
                   errnoText()};
    }
    // Owns fd until the lock is taken; only then does it become a lock that releases as one.
    struct Closer {
      int fd;
      ~Closer() {
        if (fd >= 0) ::close(fd);
      }
    } closer{fd};
    for (;;) {
      if (::flock(fd, (exclusive ? LOCK_EX : LOCK_SH) | LOCK_NB) == 0) break;
      if (errno == EINTR) continue;
      if (errno != EWOULDBLOCK)
        return Error{display + ": cannot lock the project: " + lockPath.string() + ": " +
                     errnoText()};
      const auto now = Clock::now();
      if (now >= deadline) return Error{busyMessage(fd, display, wait)};
      std::this_thread::sleep_for(std::min(poll, deadline - now));
      poll = std::min(2 * poll, std::chrono::duration_cast<Clock::duration>(kLongestPoll));
    }
    if (!sameFile(fd, lockPath)) continue;
    if (exclusive) {  // advisory: a holder that cannot say who it is still holds the lock
      const std::string line = std::to_string(::getpid()) + " " + std::string(holder) + "\n";
      if (::ftruncate(fd, 0) == 0) (void)!::pwrite(fd, line.data(), line.size(), 0);
    }
    ProjectLock lock;
    lock.fd_ = std::exchange(closer.fd, -1);
    lock.mode_ = mode;
    lock.manifest_ = manifest;
    return lock;
  }
}

ProjectLock::ProjectLock(ProjectLock&& other) noexcept
    : fd_(std::exchange(other.fd_, -1)),
      mode_(other.mode_),
      manifest_(std::move(other.manifest_)) {}

ProjectLock& ProjectLock::operator=(ProjectLock&& other) noexcept {
  if (this != &other) {
    release();
    fd_ = std::exchange(other.fd_, -1);
    mode_ = other.mode_;
    manifest_ = std::move(other.manifest_);
  }
  return *this;
}

ProjectLock::~ProjectLock() {
  release();
}

void ProjectLock::release() {
  if (fd_ < 0) return;
  if (mode_ == Mode::Exclusive) {
    (void)!::ftruncate(fd_, 0);
    // Still holding the lock: a folder that holds only the lock file and no manifest beside it
    // (a `new` that failed) goes, so that a refused command leaves nothing behind.
    std::error_code ec;
    const fs::path folder = sidecarFolder(manifest_);
    if (fs::symlink_status(manifest_, ec).type() == fs::file_type::not_found) {
      bool onlyTheLock = true;
      for (fs::directory_iterator it(folder, ec), end; !ec && it != end; it.increment(ec))
        onlyTheLock &= it->path().filename() == kLockFileName;
      if (!ec && onlyTheLock) {
        fs::remove(folder / kLockFileName, ec);
        if (!ec) fs::remove(folder, ec);
      }
    }
  }
  ::close(std::exchange(fd_, -1));
}

}  // namespace aspect::project
