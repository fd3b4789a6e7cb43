#include "aspect/util/atomic_file.h"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <random>
#include <string>

namespace aspect {
namespace fs = std::filesystem;
namespace {

fs::path temporaryBeside(const fs::path& path) {
  std::random_device rd;
  return path.parent_path() /
         ("." + path.filename().string() + ".tmp-" + std::to_string(::getpid()) + "-" +
          std::to_string(rd() & 0xffffff) + path.extension().string());
}

Status syncFile(const fs::path& path) {
  int fd = ::open(path.c_str(), O_RDONLY);
  if (fd < 0) return Error{path.string() + ": cannot reopen to sync: " + std::strerror(errno)};
  int rc = ::fsync(fd);
  ::close(fd);
  if (rc != 0) return Error{path.string() + ": fsync failed: " + std::strerror(errno)};
  return {};
}

}  // namespace

Status replaceFileAtomically(const fs::path& path,
                             const std::function<Status(const fs::path&)>& write) {
  // Renaming a file onto a folder fails, and std::filesystem reports that as "Success".
  std::error_code ec;
  if (fs::is_directory(path, ec))
    return Error{path.string() + ": cannot write: it is a folder (give a file name)"};
  const fs::path temp = temporaryBeside(path);
  Status written = write(temp);
  if (written.ok()) written = syncFile(temp);
  if (!written.ok()) {
    fs::remove(temp, ec);
    return written;
  }
  if (::rename(temp.c_str(), path.c_str()) != 0) {
    const std::string why = std::strerror(errno);
    fs::remove(temp, ec);
    return Error{path.string() + ": cannot write: " + why};
  }
  return {};
}

Status writeFileAtomically(const fs::path& path, std::string_view bytes) {
  return replaceFileAtomically(path, [&](const fs::path& temp) -> Status {
    int fd = ::open(temp.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    if (fd < 0) return Error{path.string() + ": cannot write: " + std::strerror(errno)};
    size_t done = 0;
    while (done < bytes.size()) {
      ssize_t n = ::write(fd, bytes.data() + done, bytes.size() - done);
      if (n < 0) {
        if (errno == EINTR) continue;
        std::string why = std::strerror(errno);
        ::close(fd);
        return Error{path.string() + ": cannot write: " + why};
      }
      done += static_cast<size_t>(n);
    }
    if (::close(fd) != 0) return Error{path.string() + ": cannot write: " + std::strerror(errno)};
    return {};
  });
}

}  // namespace aspect
