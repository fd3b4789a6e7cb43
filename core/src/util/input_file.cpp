#include "aspect/util/input_file.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <utility>

namespace aspect {
namespace fs = std::filesystem;
namespace {

class Fd {
 public:
  explicit Fd(int fd) : fd_(fd) {}
  ~Fd() {
    if (fd_ >= 0) ::close(fd_);
  }
  Fd(const Fd&) = delete;
  Fd& operator=(const Fd&) = delete;
  int get() const { return fd_; }
  int release() { return std::exchange(fd_, -1); }

 private:
  int fd_;
};

// `size` is exact, or with `atLeast` a lower bound (the file went on past the limit).
std::string tooLarge(const std::string& name, uint64_t size, InputLimit limit, bool atLeast) {
  return name + ": too large (" +
         (atLeast ? "more than " + byteSizeText(size) : std::to_string(size) + " bytes") + "); " +
         limit.noun + " may have at most " + byteSizeText(limit.bytes);
}

// Opens without blocking (opening a FIFO would wait for a writer) and refuses anything that is not
// a regular file within the limit.
Expected<uint64_t> openChecked(const fs::path& path, InputLimit limit, int* fdOut) {
  const std::string name = path.string();
  const int fd = ::open(path.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC);
  if (fd < 0) return Error{name + ": cannot open the file (" + std::strerror(errno) + ")"};
  Fd guard(fd);
  struct stat info {};
  if (::fstat(fd, &info) != 0)
    return Error{name + ": cannot read the file (" + std::strerror(errno) + ")"};
  const char* kind = S_ISDIR(info.st_mode)                            ? "a directory"
                     : S_ISCHR(info.st_mode) || S_ISBLK(info.st_mode) ? "a device"
                     : S_ISFIFO(info.st_mode)                         ? "a FIFO (pipe)"
                     : S_ISSOCK(info.st_mode)                         ? "a socket"
                                                                      : nullptr;
  if (kind) return Error{name + ": is " + kind + ", not " + limit.noun};
  if (!S_ISREG(info.st_mode)) return Error{name + ": is not a regular file"};
  const uint64_t size = uint64_t(info.st_size);
  if (size > limit.bytes) return Error{tooLarge(name, size, limit, false)};
  // Regular files ignore O_NONBLOCK; it is cleared anyway so reads behave the ordinary way.
  ::fcntl(fd, F_SETFL, ::fcntl(fd, F_GETFL) & ~O_NONBLOCK);
  *fdOut = guard.release();
  return size;
}

}  // namespace

std::string byteSizeText(uint64_t bytes) {
  const char* units[] = {"KiB", "MiB", "GiB", "TiB"};
  if (bytes < 1024) return std::to_string(bytes) + (bytes == 1 ? " byte" : " bytes");
  double value = double(bytes);
  int unit = -1;
  while (value >= 1024 && unit < 3) {
    value /= 1024;
    ++unit;
  }
  char text[32];
  if (value == double(uint64_t(value)))
    std::snprintf(text, sizeof text, "%llu %s", static_cast<unsigned long long>(value),
                  units[unit]);
  else
    std::snprintf(text, sizeof text, "%.1f %s", value, units[unit]);
  return text;
}

Expected<uint64_t> checkInputFile(const fs::path& path, InputLimit limit) {
  int fd = -1;
  auto size = openChecked(path, limit, &fd);
  if (size.ok()) ::close(fd);
  return size;
}

Expected<std::string> readInputFile(const fs::path& path, InputLimit limit) {
  const std::string name = path.string();
  int rawFd = -1;
  auto size = openChecked(path, limit, &rawFd);
  if (!size.ok()) return size.error();
  const Fd fd(rawFd);
  // The size is a hint (files in /proc say 0); reading stops one byte past the limit.
  std::string text;
  text.resize(size_t(*size) + 1);
  size_t done = 0;
  for (;;) {
    if (done == text.size()) {
      if (done > limit.bytes) return Error{tooLarge(name, limit.bytes, limit, true)};
      text.resize(std::min<uint64_t>(limit.bytes + 1, std::max<uint64_t>(2 * done, 65536)));
    }
    const ssize_t n = ::read(fd.get(), text.data() + done, text.size() - done);
    if (n < 0) {
      if (errno == EINTR) continue;
      return Error{name + ": cannot read the file (" + std::strerror(errno) + ")"};
    }
    if (n == 0) break;
    done += size_t(n);
  }
  if (done > limit.bytes) return Error{tooLarge(name, limit.bytes, limit, true)};
  text.resize(done);
  return text;
}

}  // namespace aspect
