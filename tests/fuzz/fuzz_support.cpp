#include "fuzz_support.h"

#include <signal.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <fstream>
#include <iterator>

#include "aspect/util/check.h"
#include "aspect/util/log.h"

namespace aspect::fuzz {
namespace fs = std::filesystem;

namespace {

struct Scratch {
  fs::path path;
  pid_t owner = ::getpid();
  Scratch() {
    std::error_code ec;
    const fs::path base =
        fs::is_directory("/dev/shm", ec) ? fs::path("/dev/shm") : fs::temp_directory_path();
    removeAbandoned(base);
    std::string pattern = (base / ("aspect-fuzz-" + std::to_string(owner) + "-XXXXXX")).string();
    ASPECT_CHECK_MSG(::mkdtemp(pattern.data()) != nullptr, "cannot create a scratch folder");
    path = pattern;
  }
  // A fuzzer that finds a crash exits without destructors: its folder goes when the next starts.
  static void removeAbandoned(const fs::path& base) {
    std::error_code ec;
    for (fs::directory_iterator it(base, ec), end; !ec && it != end; it.increment(ec)) {
      const std::string name = it->path().filename().string();
      if (!name.starts_with("aspect-fuzz-")) continue;
      const long pid = std::strtol(name.c_str() + 12, nullptr, 10);
      std::error_code ignored;
      if (pid > 0 && ::kill(pid_t(pid), 0) != 0 && errno == ESRCH)
        fs::remove_all(it->path(), ignored);
    }
  }
  ~Scratch() {
    // libFuzzer's -fork mode and a test's death tests fork: only the creator cleans up.
    if (::getpid() != owner) return;
    std::error_code ec;
    fs::remove_all(path, ec);
  }
};

}  // namespace

const fs::path& scratchFolder() {
  static const Scratch scratch;
  return scratch.path;
}

void writeFile(const fs::path& path, std::string_view bytes) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(bytes.data(), std::streamsize(bytes.size()));
  out.close();
  ASPECT_CHECK_MSG(out.good(), "cannot write " + path.string());
}

std::string readFile(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  ASPECT_CHECK_MSG(in.good(), "cannot read " + path.string());
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

void silenceLog() {
  static const bool silenced = [] {
    setLogSink([](LogLevel, std::string_view) {});
    return true;
  }();
  (void)silenced;
}

bool refused(const Error& error, std::string_view name) {
  ASPECT_CHECK_MSG(
      std::string_view(error.message).starts_with(name),
      "the message does not start with \"" + std::string(name) + "\": " + error.message);
  return false;
}

}  // namespace aspect::fuzz
