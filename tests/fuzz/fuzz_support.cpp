#include "fuzz_support.h"

#include <unistd.h>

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
    std::string pattern = (base / "aspect-fuzz-XXXXXX").string();
    ASPECT_CHECK_MSG(::mkdtemp(pattern.data()) != nullptr, "cannot create a scratch folder");
    path = pattern;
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
