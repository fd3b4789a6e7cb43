#include "aspect/project/project.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <bit>
#include <cerrno>
#include <cmath>
#include <cstddef>
#include <cstring>
#include <initializer_list>
#include <limits>
#include <nlohmann/json.hpp>
#include <set>
#include <type_traits>
#include <utility>

#include "aspect/util/atomic_file.h"
#include "aspect/util/check.h"
#include "aspect/util/hash.h"
#include "aspect/util/input_file.h"

namespace aspect::project {

namespace fs = std::filesystem;
using nlohmann::json;
using nlohmann::ordered_json;
using samples::Sample;
using samples::SourceId;

// A samples sidecar is the in-memory array written as is, so its layout is pinned here.
static_assert(std::endian::native == std::endian::little,
              "samples sidecars are little-endian; a big-endian host needs byte swapping here");
static_assert(std::is_trivially_copyable_v<Sample> && std::is_standard_layout_v<Sample>);
static_assert(offsetof(Sample, chart) == 0 && offsetof(Sample, s) == 4 &&
                  offsetof(Sample, t) == 8 && offsetof(Sample, direction) == 12 &&
                  offsetof(Sample, rgb) == 16 && offsetof(Sample, source) == 28 &&
                  offsetof(Sample, reserved) == 30,
              "the samples sidecar layout (project.h) changed");

namespace {

constexpr const char* kFormatName = "aspect-project";
constexpr char kSamplesMagic[8] = {'A', 'S', 'P', 'S', 'M', 'P', 'L', '\0'};
constexpr uint64_t kSamplesHeaderSize = 8 + 4 + 4 + 8;  // magic, version, record size, count
constexpr uint64_t kSamplesTrailerSize = 8;             // checksum
constexpr uint64_t kRecordSize = sizeof(Sample);
// Enough that system calls cost nothing beside hashing; small enough that hashing a small mesh
// does not clear a megabyte of fresh pages (a fifth of each load of a small project).
constexpr size_t kCopyBufferSize = size_t(64) << 10;

uint64_t samplesChecksum(const std::vector<Sample>& samples) {
  return fnv1a(kFnvOffsetBasis, samples.data(), samples.size() * sizeof(Sample));
}

// A name in a message: quoted and escaped, so odd bytes cannot garble the line.
std::string inQuotes(std::string_view text) {
  return json(std::string(text)).dump(-1, ' ', false, json::error_handler_t::replace);
}

std::string errnoText() {
  return std::strerror(errno);
}

// ---- POSIX files ------------------------------------------------------------------------------
// POSIX calls rather than iostreams, so that failures can say why (errno).

class Fd {
 public:
  explicit Fd(int fd) : fd_(fd) {}
  ~Fd() {
    if (fd_ >= 0) ::close(fd_);
  }
  Fd(const Fd&) = delete;
  Fd& operator=(const Fd&) = delete;

  bool ok() const { return fd_ >= 0; }
  int get() const { return fd_; }
  // Closing reports the last write errors of some file systems, so it is checked.
  bool close() {
    const int fd = std::exchange(fd_, -1);
    return ::close(fd) == 0;
  }

 private:
  int fd_;
};

Fd openForReading(const fs::path& path) {
  return Fd(::open(path.c_str(), O_RDONLY | O_CLOEXEC));
}

Fd openForWriting(const fs::path& path) {
  return Fd(::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644));
}

// Reads until `size` bytes or the end of the file; the count read, or -1 on an error.
ssize_t readUpTo(int fd, void* data, size_t size) {
  auto* bytes = static_cast<char*>(data);
  size_t done = 0;
  while (done < size) {
    const ssize_t n = ::read(fd, bytes + done, size - done);
    if (n < 0) {
      if (errno == EINTR) continue;
      return -1;
    }
    if (n == 0) break;
    done += size_t(n);
  }
  return ssize_t(done);
}

bool writeAll(int fd, const void* data, size_t size) {
  const auto* bytes = static_cast<const char*>(data);
  size_t done = 0;
  while (done < size) {
    const ssize_t n = ::write(fd, bytes + done, size - done);
    if (n < 0) {
      if (errno == EINTR) continue;
      return false;
    }
    done += size_t(n);
  }
  return true;
}

// Best effort: makes renames inside `dir` durable before the next step depends on them. Some
// file systems refuse fsync on folders; the renames are then as durable as the system makes them.
void syncFolder(const fs::path& dir) {
  const fs::path path = dir.empty() ? fs::path(".") : dir;
  const int fd = ::open(path.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (fd < 0) return;
  (void)::fsync(fd);
  ::close(fd);
}

fs::path absoluteNormal(const fs::path& path) {
  std::error_code ec;
  fs::path abs = fs::absolute(path, ec);
  return (ec ? path : abs).lexically_normal();
}

// Size and modification time, taken before hashing: if the file changes while it is hashed, the
// recorded time is stale and the next save hashes it again.
struct FileStamp {
  uintmax_t size = 0;
  fs::file_time_type time;
};

Expected<FileStamp> stampOf(const fs::path& path, const std::string& display) {
  std::error_code ec;
  FileStamp stamp;
  stamp.size = fs::file_size(path, ec);
  if (!ec) stamp.time = fs::last_write_time(path, ec);
  if (ec) return Error{display + ": cannot open the file (" + ec.message() + ")"};
  return stamp;
}

Expected<uint64_t> hashFile(const fs::path& path, const std::string& display) {
  Fd in = openForReading(path);
  if (!in.ok()) return Error{display + ": cannot open the file (" + errnoText() + ")"};
  std::vector<char> buffer(kCopyBufferSize);
  uint64_t hash = kFnvOffsetBasis;
  for (;;) {
    const ssize_t n = readUpTo(in.get(), buffer.data(), buffer.size());
    if (n < 0) return Error{display + ": cannot read the file (" + errnoText() + ")"};
    hash = fnv1a(hash, buffer.data(), size_t(n));
    if (size_t(n) < buffer.size()) return hash;
  }
}

// Copies `from` onto `to` atomically, hashing on the way: a file that changed since it was
// hashed for its name is not stored under that name.
Status copyFileAtomically(const fs::path& from, const fs::path& to, uint64_t expectedHash) {
  return replaceFileAtomically(to, [&](const fs::path& temp) -> Status {
    Fd in = openForReading(from);
    if (!in.ok()) return Error{from.string() + ": cannot open the file (" + errnoText() + ")"};
    Fd out = openForWriting(temp);
    if (!out.ok()) return Error{to.string() + ": cannot write: " + errnoText()};
    std::vector<char> buffer(kCopyBufferSize);
    uint64_t hash = kFnvOffsetBasis;
    for (;;) {
      const ssize_t n = readUpTo(in.get(), buffer.data(), buffer.size());
      if (n < 0) return Error{from.string() + ": cannot read the file (" + errnoText() + ")"};
      hash = fnv1a(hash, buffer.data(), size_t(n));
      if (!writeAll(out.get(), buffer.data(), size_t(n)))
        return Error{to.string() + ": cannot write: " + errnoText()};
      if (size_t(n) < buffer.size()) break;
    }
    if (hash != expectedHash) return Error{from.string() + ": changed while being saved"};
    if (!out.close()) return Error{to.string() + ": cannot write: " + errnoText()};
    return {};
  });
}

// ---- Samples sidecar --------------------------------------------------------------------------

uint64_t samplesFileSize(uint64_t count) {
  return kSamplesHeaderSize + count * kRecordSize + kSamplesTrailerSize;
}

Status writeSamplesFile(const fs::path& path, const std::vector<Sample>& samples,
                        uint64_t checksum) {
  return replaceFileAtomically(path, [&](const fs::path& temp) -> Status {
    char header[kSamplesHeaderSize];
    const uint32_t version = kSamplesFormatVersion, recordSize = uint32_t(kRecordSize);
    const uint64_t count = samples.size();
    std::memcpy(header, kSamplesMagic, 8);
    std::memcpy(header + 8, &version, 4);
    std::memcpy(header + 12, &recordSize, 4);
    std::memcpy(header + 16, &count, 8);
    Fd out = openForWriting(temp);
    const bool written = out.ok() && writeAll(out.get(), header, sizeof header) &&
                         writeAll(out.get(), samples.data(), samples.size() * sizeof(Sample)) &&
                         writeAll(out.get(), &checksum, sizeof checksum) && out.close();
    if (!written) return Error{path.string() + ": cannot write: " + errnoText()};
    return {};
  });
}

// What is wrong with a view's samples (as load() would refuse them), or nothing.
std::optional<std::string> checkSamples(const std::vector<Sample>& samples, SourceId source,
                                        const std::string& viewName) {
  for (size_t i = 0; i < samples.size(); ++i) {
    const Sample& x = samples[i];
    const std::string which = "sample " + std::to_string(i) + " of view " + inQuotes(viewName);
    if (x.source != source)
      return which + " has source " + std::to_string(x.source) + ", expected " +
             std::to_string(source);
    if (!std::isfinite(x.s) || !std::isfinite(x.t) || !std::isfinite(x.rgb[0]) ||
        !std::isfinite(x.rgb[1]) || !std::isfinite(x.rgb[2]))
      return which + " has a non-finite s, t or colour";
    if (x.reserved != 0) return which + " has a non-zero reserved field";
  }
  return std::nullopt;
}

struct SamplesRef {
  std::string file;
  uint64_t count = 0;
  uint64_t checksum = 0;
};

Expected<std::vector<Sample>> readSamplesFile(const fs::path& path, const std::string& display,
                                              const SamplesRef& ref, SourceId source,
                                              const std::string& viewName) {
  if (auto checked = checkInputFile(path, kSamplesFileLimit); !checked) return checked.error();
  Fd in = openForReading(path);
  if (!in.ok()) return Error{display + ": cannot open the file (" + errnoText() + ")"};
  struct stat info {};
  if (::fstat(in.get(), &info) != 0)
    return Error{display + ": cannot read the file (" + errnoText() + ")"};
  const uint64_t size = uint64_t(info.st_size);
  const std::string damaged = display + ": damaged (";

  char header[kSamplesHeaderSize];
  const ssize_t got = readUpTo(in.get(), header, sizeof header);
  if (got < 0) return Error{display + ": cannot read the file (" + errnoText() + ")"};
  if (got >= 8 && std::memcmp(header, kSamplesMagic, 8) != 0)
    return Error{display + ": not an Aspect samples file (wrong magic)"};
  if (size < kSamplesHeaderSize + kSamplesTrailerSize || uint64_t(got) < kSamplesHeaderSize)
    return Error{damaged + "truncated: " + std::to_string(size) + " bytes)"};
  uint32_t version = 0, recordSize = 0;
  uint64_t count = 0;
  std::memcpy(&version, header + 8, 4);
  std::memcpy(&recordSize, header + 12, 4);
  std::memcpy(&count, header + 16, 8);
  if (version > kSamplesFormatVersion)
    return Error{display + ": samples format version " + std::to_string(version) +
                 " is newer than this Aspect supports (" + std::to_string(kSamplesFormatVersion) +
                 ")"};
  if (version == 0) return Error{damaged + "samples format version 0)"};
  if (recordSize != kRecordSize)
    return Error{damaged + "record size " + std::to_string(recordSize) + ", expected " +
                 std::to_string(kRecordSize) + ")"};
  // The size is checked before `count` samples are allocated, so a damaged count cannot ask for
  // more memory than the file holds; the first test keeps the multiplication from overflowing.
  const uint64_t maxRepresentable =
      (std::numeric_limits<uint64_t>::max() - kSamplesHeaderSize - kSamplesTrailerSize) /
      kRecordSize;
  if (count > maxRepresentable)
    return Error{damaged + "impossible count " + std::to_string(count) + ")"};
  if (const uint64_t expected = samplesFileSize(count); expected != size)
    return Error{damaged + (size < expected ? "truncated: " : "") + std::to_string(size) +
                 " bytes, expected " + std::to_string(expected) + " for " + std::to_string(count) +
                 " samples)"};
  if (count != ref.count)
    return Error{display + ": holds " + std::to_string(count) + " samples, the manifest says " +
                 std::to_string(ref.count)};

  std::vector<Sample> samples(count);
  const size_t payload = size_t(count) * sizeof(Sample);
  uint64_t trailer = 0;
  const ssize_t gotPayload = readUpTo(in.get(), samples.data(), payload);
  const ssize_t gotTrailer =
      gotPayload == ssize_t(payload) ? readUpTo(in.get(), &trailer, sizeof trailer) : 0;
  if (gotPayload < 0 || gotTrailer < 0)
    return Error{display + ": cannot read the file (" + errnoText() + ")"};
  if (gotPayload != ssize_t(payload) || gotTrailer != ssize_t(sizeof trailer))
    return Error{display + ": cannot read the file (it shrank while being read)"};
  const uint64_t checksum = samplesChecksum(samples);
  if (checksum != trailer) return Error{damaged + "checksum mismatch)"};
  if (checksum != ref.checksum)
    return Error{display + ": does not match the manifest (checksum " + hashHex(checksum) +
                 ", the manifest says " + hashHex(ref.checksum) + ")"};
  if (auto problem = checkSamples(samples, source, viewName))
    return Error{display + ": " + *problem};
  return samples;
}

// ---- Sidecar names ----------------------------------------------------------------------------

bool isHex16(std::string_view text) {
  return text.size() == 16 && std::all_of(text.begin(), text.end(), [](char c) {
           return (c >= '0' && c <= '9') || (c >= 'a' && c <= 'f');
         });
}

bool isExtension(std::string_view ext) {  // without the dot
  return !ext.empty() && ext.size() <= 16 && std::all_of(ext.begin(), ext.end(), [](char c) {
    return (c >= '0' && c <= '9') || (c >= 'a' && c <= 'z');
  });
}

// The sidecar's extension: the original's, lowercased, so that readers that go by the extension
// (OpenImageIO, the OBJ reader) still recognise the copy.
std::string sidecarExtension(const fs::path& original) {
  std::string ext = original.extension().string();
  if (ext.empty()) return {};
  ext.erase(0, 1);
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](char c) { return (c >= 'A' && c <= 'Z') ? char(c - 'A' + 'a') : c; });
  return isExtension(ext) ? "." + ext : std::string();
}

// Names save() creates: mesh-<hash>[.ext], image-<hash>[.ext], samples-<hash>.bin. Only these are
// ever removed from a sidecar folder.
bool isSidecarName(std::string_view name) {
  for (std::string_view prefix : {"mesh-", "image-", "paint-", "samples-"}) {
    if (!name.starts_with(prefix)) continue;
    std::string_view rest = name.substr(prefix.size());
    if (rest.size() < 16 || !isHex16(rest.substr(0, 16))) return false;
    rest.remove_prefix(16);
    if (prefix == "samples-") return rest == ".bin";
    return rest.empty() || (rest[0] == '.' && isExtension(rest.substr(1)));
  }
  return false;
}

// A temporary that a crashed save left behind (aspect/util/atomic_file.cpp names them
// ".<name>.tmp-<pid>-<random><ext>").
bool isSidecarTemporary(std::string_view name) {
  const size_t tmp = name.find(".tmp-");
  return name.starts_with(".") && tmp != std::string_view::npos && tmp > 1 &&
         isSidecarName(name.substr(1, tmp - 1));
}

// A temporary of the manifest `manifestName` that a killed save left beside it:
// ".<name>.tmp-<pid>-<random><ext>", as aspect/util/atomic_file.cpp names them.
bool isManifestTemporary(std::string_view name, const fs::path& manifestName) {
  const std::string prefix = "." + manifestName.string() + ".tmp-";
  const std::string ext = manifestName.extension().string();
  if (!name.starts_with(prefix) || !name.ends_with(ext)) return false;
  std::string_view rest = name.substr(prefix.size(), name.size() - prefix.size() - ext.size());
  const size_t dash = rest.find('-');
  auto digits = [](std::string_view t) {
    return !t.empty() &&
           std::all_of(t.begin(), t.end(), [](char c) { return c >= '0' && c <= '9'; });
  };
  return dash != std::string_view::npos && digits(rest.substr(0, dash)) &&
         digits(rest.substr(dash + 1));
}

bool isPlainFileName(const std::string& name) {
  return !name.empty() && name != "." && name != ".." && name.find('/') == std::string::npos &&
         name.find('\\') == std::string::npos && name.find('\0') == std::string::npos;
}

// ---- Manifest reading -------------------------------------------------------------------------

// The fields of one JSON object; messages name the manifest and the field's full path, e.g.
// `fish.aspect: field "views[2].weight" must be a number >= 0`.
class ObjectReader {
 public:
  ObjectReader(const json& object, const std::string& file, std::string path)
      : j_(&object), file_(&file), path_(std::move(path)) {}

  std::string fieldPath(std::string_view field) const {
    return path_.empty() ? std::string(field) : path_ + "." + std::string(field);
  }
  Error error(std::string_view field, const std::string& what) const {
    return Error{*file_ + ": field " + inQuotes(fieldPath(field)) + " " + what};
  }

  Status onlyFields(std::initializer_list<std::string_view> known) const {
    for (const auto& [key, value] : j_->items())
      if (std::find(known.begin(), known.end(), key) == known.end())
        return error(key, "is not part of the format (misspelt?)");
    return {};
  }

  Expected<const json*> field(const char* name) const {
    auto it = j_->find(name);
    if (it == j_->end()) return error(name, "is missing");
    return &*it;
  }

  Expected<int64_t> integer(const char* name, int64_t lo, int64_t hi) const {
    ASPECT_CHECK(0 <= lo && lo <= hi);
    auto v = field(name);
    if (!v) return v.error();
    const json& x = **v;
    const std::string range = "[" + std::to_string(lo) + ", " + std::to_string(hi) + "]";
    // The parser stores every non-negative integer as unsigned; hi >= lo >= 0 here.
    const bool inRange = x.is_number_unsigned() && x.get<uint64_t>() >= uint64_t(lo) &&
                         x.get<uint64_t>() <= uint64_t(hi);
    if (!inRange) return error(name, "must be an integer in " + range);
    return x.get<int64_t>();
  }

  Expected<bool> boolean(const char* name) const {
    auto v = field(name);
    if (!v) return v.error();
    if (!(*v)->is_boolean()) return error(name, "must be true or false");
    return (*v)->get<bool>();
  }

  Expected<std::string> string(const char* name) const {
    auto v = field(name);
    if (!v) return v.error();
    if (!(*v)->is_string()) return error(name, "must be a string");
    return (*v)->get<std::string>();
  }

  Expected<uint64_t> hash(const char* name) const {
    auto text = string(name);
    if (!text) return text.error();
    if (!isHex16(*text)) return error(name, "must be 16 lowercase hexadecimal digits");
    return std::stoull(*text, nullptr, 16);
  }

  Expected<std::string> fileName(const char* name) const {
    auto text = string(name);
    if (!text) return text.error();
    if (!isPlainFileName(*text)) return error(name, "must be a file name in the sidecar folder");
    return text;
  }

  // A nested object (or null when `nullable`, then nullopt).
  Expected<std::optional<ObjectReader>> object(const char* name, bool nullable = false) const {
    auto v = field(name);
    if (!v) return v.error();
    if (nullable && (*v)->is_null()) return std::optional<ObjectReader>();
    if (!(*v)->is_object())
      return error(name, nullable ? "must be an object or null" : "must be an object");
    return std::optional<ObjectReader>(ObjectReader(**v, *file_, fieldPath(name)));
  }

 private:
  const json* j_;
  const std::string* file_;
  std::string path_;
};

// json::exception::what() starts with "[json.exception.parse_error.101] "; the rest is the news.
std::string jsonReason(const json::exception& e) {
  std::string_view what = e.what();
  const size_t bracket = what.find("] ");
  if (what.starts_with("[") && bracket != std::string_view::npos) what.remove_prefix(bracket + 2);
  return std::string(what);
}

// A view as the manifest describes it, before its sidecars are read.
struct ViewEntry {
  View view;
  std::optional<std::pair<std::string, uint64_t>> image;  // file, hash
  std::optional<std::pair<std::string, uint64_t>> paint;
  std::optional<SamplesRef> samples;
};

Expected<ViewEntry> readView(const json& j, const std::string& display, size_t index, int version) {
  const std::string where = "views[" + std::to_string(index) + "]";
  if (!j.is_object()) return Error{display + ": field " + inQuotes(where) + " must be an object"};
  const ObjectReader in(j, display, where);
  if (auto s = version >= 2
                   ? in.onlyFields({"name", "source", "camera", "weight", "image", "image_visible",
                                    "paint", "paint_visible", "samples"})
                   : in.onlyFields({"name", "source", "camera", "weight", "image", "samples"});
      !s)
    return s.error();
  auto name = in.string("name");
  if (!name) return name.error();
  if (!isValidViewName(*name))
    return in.error("name", "must be 1 to 64 characters from A-Z a-z 0-9 _ . -");
  auto source = in.integer("source", 1, std::numeric_limits<SourceId>::max());
  if (!source) return source.error();
  auto cameraJson = in.field("camera");
  if (!cameraJson) return cameraJson.error();
  auto camera = camera::Camera::fromJson(**cameraJson, display + ": " + where + ".camera");
  if (!camera) return camera.error();
  auto weightJson = in.field("weight");
  if (!weightJson) return weightJson.error();
  const json& w = **weightJson;
  // Checked against the float range before the conversion, which is undefined beyond it.
  if (!w.is_number() || !(w.get<double>() >= 0.0) ||
      !(w.get<double>() <= double(std::numeric_limits<float>::max())))
    return in.error("weight",
                    "must be a number from 0 to 3.4e38, the largest float (got " + w.dump() + ")");

  ViewEntry entry{
      View{*name, SourceId(*source), *camera, std::nullopt, float(w.get<double>()), {}, {}},
      std::nullopt, std::nullopt, std::nullopt};
  // {"file": ..., "hash": ...} or null.
  auto fileRef =
      [&](const char* field) -> Expected<std::optional<std::pair<std::string, uint64_t>>> {
    auto object = in.object(field, true);
    if (!object) return object.error();
    if (!*object) return std::optional<std::pair<std::string, uint64_t>>();
    const ObjectReader& im = **object;
    if (auto s = im.onlyFields({"file", "hash"}); !s) return s.error();
    auto file = im.fileName("file");
    if (!file) return file.error();
    auto hash = im.hash("hash");
    if (!hash) return hash.error();
    return std::optional(std::make_pair(*file, *hash));
  };
  auto image = fileRef("image");
  if (!image) return image.error();
  entry.image = *image;
  if (version >= 2) {
    auto imageVisible = in.boolean("image_visible");
    if (!imageVisible) return imageVisible.error();
    auto paint = fileRef("paint");
    if (!paint) return paint.error();
    auto paintVisible = in.boolean("paint_visible");
    if (!paintVisible) return paintVisible.error();
    entry.paint = *paint;
    entry.view.imageVisible = *imageVisible;
    entry.view.paintVisible = *paintVisible;
  }
  auto samples = in.object("samples", true);
  if (!samples) return samples.error();
  if (*samples) {
    const ObjectReader& sm = **samples;
    if (auto s = sm.onlyFields({"file", "count", "checksum"}); !s) return s.error();
    auto file = sm.fileName("file");
    if (!file) return file.error();
    auto count = sm.integer("count", 0, std::numeric_limits<int64_t>::max());
    if (!count) return count.error();
    auto checksum = sm.hash("checksum");
    if (!checksum) return checksum.error();
    entry.samples = SamplesRef{*file, uint64_t(*count), *checksum};
  }
  return entry;
}

// A sidecar the manifest names must exist as a file; `what` says where it is referenced.
Status checkPresent(const fs::path& path, const std::string& display, const std::string& what) {
  std::error_code ec;
  const fs::file_status status = fs::status(path, ec);
  if (status.type() == fs::file_type::not_found)
    return Error{display + ": missing (the manifest's " + what + ")"};
  if (status.type() != fs::file_type::regular)
    return Error{display + ": is not a regular file (the manifest's " + what + ")"};
  return {};
}

}  // namespace

// ---- Public helpers ---------------------------------------------------------------------------

uint64_t contentHash(std::string_view bytes) {
  return fnv1a(kFnvOffsetBasis, bytes.data(), bytes.size());
}

std::string hashHex(uint64_t hash) {
  static const char kDigits[] = "0123456789abcdef";
  std::string text(16, '0');
  for (int i = 15; i >= 0; --i, hash >>= 4) text[size_t(i)] = kDigits[hash & 0xf];
  return text;
}

bool isValidViewName(std::string_view name) {
  return !name.empty() && name.size() <= kMaxViewNameLength &&
         std::all_of(name.begin(), name.end(), [](char c) {
           return (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') ||
                  c == '_' || c == '.' || c == '-';
         });
}

fs::path sidecarFolder(const fs::path& manifestPath) {
  fs::path folder = manifestPath;
  folder += ".d";
  return folder;
}

fs::path resolveManifestPath(const fs::path& manifestPath) {
  constexpr int kMaxLinks = 40;  // as the kernel's limit on nested links (ELOOP)
  fs::path path = manifestPath;
  for (int i = 0; i < kMaxLinks; ++i) {
    std::error_code ec;
    if (!fs::is_symlink(fs::symlink_status(path, ec))) break;
    const fs::path to = fs::read_symlink(path, ec);
    if (ec) break;
    path = to.is_absolute() ? to : path.parent_path() / to;
  }
  return path;
}

namespace {

// "X.d" with a file X beside it and, inside, a lock file or a mesh sidecar.
bool isSidecarFolder(const fs::path& folder) {
  const std::string name = folder.filename().string();
  if (name.size() <= 2 || !name.ends_with(".d")) return false;
  std::error_code ec;
  const fs::path manifest = folder.parent_path() / name.substr(0, name.size() - 2);
  if (!fs::is_regular_file(manifest, ec) || !fs::is_directory(folder, ec)) return false;
  if (fs::exists(folder / ".lock", ec)) return true;
  for (fs::directory_iterator it(folder, ec), end; !ec && it != end; it.increment(ec)) {
    const std::string file = it->path().filename().string();
    if (file.starts_with("mesh-") && isSidecarName(file)) return true;
  }
  return false;
}

}  // namespace

std::optional<fs::path> sidecarFolderContaining(const fs::path& path) {
  std::error_code ec;
  fs::path p = fs::weakly_canonical(fs::absolute(path, ec), ec);
  if (ec) return std::nullopt;
  for (; !p.empty(); p = p.parent_path()) {
    if (isSidecarFolder(p)) return p;
    if (p == p.root_path()) break;
  }
  return std::nullopt;
}

bool isProjectManifest(const fs::path& path) {
  std::error_code ec;
  const fs::path p = fs::weakly_canonical(fs::absolute(path, ec), ec);
  return !ec && isSidecarFolder(sidecarFolder(p));
}

// ---- Project ----------------------------------------------------------------------------------

Expected<Project> Project::create(const fs::path& meshPath) {
  const std::string display = meshPath.string();
  std::error_code ec;
  if (fs::is_directory(meshPath, ec)) return Error{display + ": is a folder, not a mesh file"};
  if (auto checked = checkInputFile(meshPath, kMeshFileLimit); !checked) return checked.error();
  Project project;
  project.meshPath_ = absoluteNormal(meshPath);
  return project;
}

View* Project::findView(const std::string& name) {
  auto it =
      std::find_if(views_.begin(), views_.end(), [&](const View& v) { return v.name == name; });
  return it == views_.end() ? nullptr : &*it;
}

const View* Project::findView(const std::string& name) const {
  return const_cast<Project*>(this)->findView(name);
}

Expected<View*> Project::addView(const std::string& name, const camera::Camera& camera) {
  if (!isValidViewName(name))
    return Error{"view name " + inQuotes(name) +
                 " must be 1 to 64 characters from A-Z a-z 0-9 _ . -"};
  if (findView(name)) return Error{"a view named " + inQuotes(name) + " already exists"};
  constexpr int kMaxSource = std::numeric_limits<SourceId>::max();
  int source = 1;
  for (const View& v : views_) source = std::max(source, int(v.source) + 1);
  if (source > kMaxSource) {  // ids were used up at the top; take a gap left by a removed view
    std::vector<bool> used(size_t(kMaxSource) + 1, false);
    for (const View& v : views_) used[v.source] = true;
    source = 1;
    while (source <= kMaxSource && used[size_t(source)]) ++source;
    if (source > kMaxSource)
      return Error{"cannot add view " + inQuotes(name) + ": all " + std::to_string(kMaxSource) +
                   " source ids are in use"};
  }
  views_.push_back(View{name, SourceId(source), camera, std::nullopt, 1.0f, {}, {}});
  return &views_.back();
}

bool Project::removeView(const std::string& name) {
  return std::erase_if(views_, [&](const View& v) { return v.name == name; }) > 0;
}

std::optional<size_t> Project::indexOf(const std::string& name) const {
  for (size_t i = 0; i < views_.size(); ++i)
    if (views_[i].name == name) return i;
  return std::nullopt;
}

std::optional<View> Project::takeView(const std::string& name) {
  const auto index = indexOf(name);
  if (!index) return std::nullopt;
  View view = std::move(views_[*index]);
  views_.erase(views_.begin() + std::ptrdiff_t(*index));
  return view;
}

Status Project::insertView(size_t index, View view) {
  if (!isValidViewName(view.name))
    return Error{"view name " + inQuotes(view.name) +
                 " must be 1 to 64 characters from A-Z a-z 0-9 _ . -"};
  if (findView(view.name)) return Error{"a view named " + inQuotes(view.name) + " already exists"};
  if (view.source == 0) return Error{"view " + inQuotes(view.name) + " has no source id"};
  for (const View& v : views_)
    if (v.source == view.source)
      return Error{"view " + inQuotes(view.name) + ": source " + std::to_string(view.source) +
                   " is in use by view " + inQuotes(v.name)};
  index = std::min(index, views_.size());
  views_.insert(views_.begin() + std::ptrdiff_t(index), std::move(view));
  return {};
}

bool Project::moveView(const std::string& name, size_t index) {
  auto view = takeView(name);
  if (!view) return false;
  index = std::min(index, views_.size());
  views_.insert(views_.begin() + std::ptrdiff_t(index), std::move(*view));
  return true;
}

Status Project::renameView(const std::string& from, const std::string& to) {
  View* view = findView(from);
  if (!view) return Error{"no view named " + inQuotes(from)};
  if (from == to) return {};
  if (!isValidViewName(to))
    return Error{"view name " + inQuotes(to) +
                 " must be 1 to 64 characters from A-Z a-z 0-9 _ . -"};
  if (findView(to)) return Error{"a view named " + inQuotes(to) + " already exists"};
  view->name = to;
  return {};
}

Expected<Project> Project::load(const fs::path& manifestPath) {
  const std::string display = manifestPath.string();
  auto text = readInputFile(manifestPath, kManifestFileLimit);
  if (!text) return text.error();
  json j;
  try {
    j = json::parse(*text);
  } catch (const json::exception& e) {  // syntax errors, numbers out of range
    return Error{display + ": invalid JSON (" + jsonReason(e) + ")"};
  }

  // Format and version first: a newer file's other fields may mean something else.
  if (!j.is_object()) return Error{display + ": not an Aspect project (not a JSON object)"};
  if (!j.contains("format"))
    return Error{display + ": not an Aspect project (\"format\" is missing)"};
  if (j["format"] != kFormatName)
    return Error{display + ": not an Aspect project (\"format\" is " +
                 j["format"].dump(-1, ' ', false, json::error_handler_t::replace) + ")"};
  const ObjectReader root(j, display, "");
  auto versionJson = root.field("version");
  if (!versionJson) return versionJson.error();
  if (!(*versionJson)->is_number_integer()) return root.error("version", "must be an integer");
  const json& version = **versionJson;
  if (version.is_number_unsigned() ? version.get<uint64_t>() > uint64_t(kFormatVersion)
                                   : version.get<int64_t>() > kFormatVersion)
    return Error{display + ": format version " + version.dump() +
                 " is newer than this Aspect supports (" + std::to_string(kFormatVersion) + ")"};
  if (version.get<int64_t>() < 1)
    return Error{display + ": format version " + version.dump() + " is not valid"};
  if (auto s = root.onlyFields({"format", "version", "mesh", "settings", "views"}); !s)
    return s.error();

  // The whole manifest is checked before any sidecar is read (images can be large).
  auto mesh = root.object("mesh");
  if (!mesh) return mesh.error();
  if (auto s = (*mesh)->onlyFields({"file", "hash"}); !s) return s.error();
  auto meshFile = (*mesh)->fileName("file");
  if (!meshFile) return meshFile.error();
  auto meshHash = (*mesh)->hash("hash");
  if (!meshHash) return meshHash.error();

  Project project;
  auto settings = root.object("settings");
  if (!settings) return settings.error();
  const ObjectReader& st = **settings;
  if (auto s = st.onlyFields({"direction_bins", "samples_per_direction", "yiq"}); !s)
    return s.error();
  auto bins = st.integer("direction_bins", kMinDirectionBins, kMaxDirectionBins);
  if (!bins) return bins.error();
  auto perDirection =
      st.integer("samples_per_direction", kMinSamplesPerDirection, kMaxSamplesPerDirection);
  if (!perDirection) return perDirection.error();
  auto yiq = st.boolean("yiq");
  if (!yiq) return yiq.error();
  project.settings_ = Settings{int(*bins), int(*perDirection), *yiq};

  auto viewsJson = root.field("views");
  if (!viewsJson) return viewsJson.error();
  if (!(*viewsJson)->is_array()) return root.error("views", "must be an array");
  std::vector<ViewEntry> entries;
  std::map<std::string, size_t> names;
  std::map<SourceId, std::string> sources;
  for (size_t i = 0; i < (*viewsJson)->size(); ++i) {
    auto entry = readView((**viewsJson)[i], display, i, int(version.get<int64_t>()));
    if (!entry) return entry.error();
    const View& v = entry->view;
    if (!names.emplace(v.name, i).second)
      return Error{display + ": duplicate view name " + inQuotes(v.name)};
    if (auto [it, fresh] = sources.emplace(v.source, v.name); !fresh)
      return Error{display + ": duplicate view source " + std::to_string(v.source) + " (views " +
                   inQuotes(it->second) + " and " + inQuotes(v.name) + ")"};
    entries.push_back(std::move(*entry));
  }

  // Sidecars: present, and their bytes what the manifest says.
  const fs::path folder = sidecarFolder(resolveManifestPath(manifestPath));
  auto verifyFile = [&](const std::string& file, uint64_t hash,
                        const std::string& what) -> Expected<fs::path> {
    const fs::path path = folder / file;
    const std::string name = path.string();
    if (auto s = checkPresent(path, name, what); !s) return s.error();
    auto stamp = stampOf(path, name);
    if (!stamp) return stamp.error();
    const fs::path absolute = absoluteNormal(path);
    if (auto seen = project.knownFiles_.find(absolute);  // an image several views share
        seen != project.knownFiles_.end() && seen->second.hash == hash)
      return absolute;
    auto actual = hashFile(path, name);
    if (!actual) return actual.error();
    if (*actual != hash) return Error{name + ": damaged (hash mismatch)"};
    project.knownFiles_[absolute] = KnownFile{hash, stamp->size, stamp->time};
    return absolute;
  };
  auto meshPath = verifyFile(*meshFile, *meshHash, "mesh");
  if (!meshPath) return meshPath.error();
  project.meshPath_ = *meshPath;
  for (size_t i = 0; i < entries.size(); ++i) {
    ViewEntry& e = entries[i];
    const std::string where = "views[" + std::to_string(i) + "]";
    if (e.image) {
      auto image = verifyFile(e.image->first, e.image->second, where + ".image");
      if (!image) return image.error();
      e.view.image = *image;
    }
    if (e.paint) {
      auto paint = verifyFile(e.paint->first, e.paint->second, where + ".paint");
      if (!paint) return paint.error();
      e.view.paint = *paint;
    }
    if (e.samples) {
      const fs::path path = folder / e.samples->file;
      const std::string name = path.string();
      if (auto s = checkPresent(path, name, where + ".samples"); !s) return s.error();
      auto samples = readSamplesFile(path, name, *e.samples, e.view.source, e.view.name);
      if (!samples) return samples.error();
      e.view.samples = std::move(*samples);
    }
    project.views_.push_back(std::move(e.view));
  }
  return project;
}

namespace {

// Sidecars a save wrote where no file was before; removed again unless the save commits, so a
// failed save leaves the folder as it was (and removes the folder if it made it and it is empty).
class SaveRollback {
 public:
  ~SaveRollback() {
    if (committed_) return;
    std::error_code ec;
    for (const fs::path& p : created_) fs::remove(p, ec);
    if (!createdFolder_.empty()) fs::remove(createdFolder_, ec);  // only if empty
  }
  void created(const fs::path& p) { created_.push_back(p); }
  void createdFolder(const fs::path& p) { createdFolder_ = p; }
  void commit() { committed_ = true; }

 private:
  std::vector<fs::path> created_;
  fs::path createdFolder_;
  bool committed_ = false;
};

// Removes files of ours that `keep` does not name; failures only cost disk space, so they are
// ignored (the save has succeeded).
void removeUnreferenced(const fs::path& folder, const std::set<std::string>& keep) {
  std::error_code ec;
  std::vector<fs::path> doomed;  // collected first: removing while iterating is unspecified
  for (fs::directory_iterator it(folder, ec), end; !ec && it != end; it.increment(ec)) {
    const std::string name = it->path().filename().string();
    if (keep.count(name) || !(isSidecarName(name) || isSidecarTemporary(name))) continue;
    std::error_code typeError;
    if (it->is_regular_file(typeError)) doomed.push_back(it->path());
  }
  for (const fs::path& p : doomed) fs::remove(p, ec);
}

// Removes the manifest's temporaries that killed saves left in its folder (the caller holds the
// lock, so no save of this manifest is under way).
void removeManifestTemporaries(const fs::path& manifest) {
  const fs::path dir = manifest.parent_path().empty() ? fs::path(".") : manifest.parent_path();
  std::error_code ec;
  std::vector<fs::path> doomed;
  for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) {
    std::error_code typeError;
    if (isManifestTemporary(it->path().filename().string(), manifest.filename()) &&
        it->is_regular_file(typeError))
      doomed.push_back(it->path());
  }
  for (const fs::path& p : doomed) fs::remove(p, ec);
}

}  // namespace

Status Project::save(const fs::path& manifestPath) {
  const std::string display = manifestPath.string();
  auto refuse = [&](const std::string& why) { return Error{display + ": cannot save: " + why}; };

  // Refuse what load() would refuse, before anything touches the disk.
  const Settings& st = settings_;
  if (st.directionBinTarget < kMinDirectionBins || st.directionBinTarget > kMaxDirectionBins)
    return refuse("direction bins " + std::to_string(st.directionBinTarget) + " not in [" +
                  std::to_string(kMinDirectionBins) + ", " + std::to_string(kMaxDirectionBins) +
                  "]");
  if (st.samplesPerDirection < kMinSamplesPerDirection ||
      st.samplesPerDirection > kMaxSamplesPerDirection)
    return refuse("samples per direction " + std::to_string(st.samplesPerDirection) + " not in [" +
                  std::to_string(kMinSamplesPerDirection) + ", " +
                  std::to_string(kMaxSamplesPerDirection) + "]");
  std::set<std::string> names;
  std::set<SourceId> sources;
  for (const View& v : views_) {
    const std::string which = "view " + inQuotes(v.name);
    if (!isValidViewName(v.name))
      return refuse(which + ": a name must be 1 to 64 characters from A-Z a-z 0-9 _ . -");
    if (!names.insert(v.name).second) return refuse("duplicate view name " + inQuotes(v.name));
    if (v.source == 0) return refuse(which + ": source 0 is not valid");
    if (!sources.insert(v.source).second)
      return refuse("duplicate view source " + std::to_string(v.source));
    if (!(v.weight >= 0.0f) || !std::isfinite(v.weight))
      return refuse(which + ": weight must be a finite number >= 0");
    if (auto problem = checkSamples(v.samples, v.source, v.name)) return refuse(*problem);
  }

  // Through a symbolic link to its target: replacing the link would leave the target stale.
  const fs::path manifestFile = resolveManifestPath(manifestPath);
  const fs::path folder = sidecarFolder(manifestFile);
  SaveRollback rollback;
  std::error_code ec;
  const fs::file_status folderStatus = fs::status(folder, ec);
  if (folderStatus.type() == fs::file_type::not_found) {
    // Not create_directories: a manifest in a folder that does not exist is a typo.
    if (!fs::create_directory(folder, ec) || ec)
      return refuse(folder.string() + ": cannot create the folder (" +
                    (ec ? ec.message() : std::string("unknown error")) + ")");
    rollback.createdFolder(folder);
  } else if (folderStatus.type() != fs::file_type::directory) {
    return refuse(folder.string() + ": exists and is not a folder");
  }

  std::map<fs::path, KnownFile> known;  // knownFiles_ after this save
  std::set<std::string> referenced;
  auto noteStored = [&](const fs::path& target, const std::string& name, uint64_t hash) {
    referenced.insert(name);
    if (auto stamp = stampOf(target, name))  // else the next save hashes it again
      known[absoluteNormal(target)] = KnownFile{hash, stamp->size, stamp->time};
  };

  struct Stored {
    std::string file;
    uint64_t hash = 0;
    fs::path path;  // absolute
  };
  // Copies a user's (or a previous save's) file into the folder under its content name.
  auto storeFile = [&](const fs::path& source, const char* prefix) -> Expected<Stored> {
    const fs::path absolute = absoluteNormal(source);
    auto stamp = stampOf(source, source.string());
    if (!stamp) return stamp.error();
    uint64_t hash = 0;
    auto cached = knownFiles_.find(absolute);
    if (cached != knownFiles_.end() && cached->second.size == stamp->size &&
        cached->second.time == stamp->time) {
      hash = cached->second.hash;
    } else {
      auto computed = hashFile(source, source.string());
      if (!computed) return computed.error();
      hash = *computed;
    }
    const std::string name = prefix + hashHex(hash) + sidecarExtension(source);
    const fs::path target = folder / name;
    std::error_code e;
    const fs::file_status targetStatus = fs::status(target, e);
    const bool present =
        fs::is_regular_file(targetStatus) && fs::file_size(target, e) == stamp->size;
    if (!present) {
      if (auto s = copyFileAtomically(source, target, hash); !s) return s.error();
      if (targetStatus.type() == fs::file_type::not_found) rollback.created(target);
    }
    noteStored(target, name, hash);
    return Stored{name, hash, absoluteNormal(target)};
  };

  auto mesh = storeFile(meshPath_, "mesh-");
  if (!mesh) return refuse(mesh.error().message);

  ordered_json viewsJson = ordered_json::array();
  std::vector<std::optional<fs::path>> imagePaths, paintPaths;
  for (const View& v : views_) {
    ordered_json view;
    view["name"] = v.name;
    view["source"] = v.source;
    view["camera"] = ordered_json(v.camera.toJson());
    view["weight"] = v.weight;
    if (v.image) {
      auto image = storeFile(*v.image, "image-");
      if (!image) return refuse(image.error().message);
      view["image"] = {{"file", image->file}, {"hash", hashHex(image->hash)}};
      imagePaths.push_back(image->path);
    } else {
      view["image"] = nullptr;
      imagePaths.push_back(std::nullopt);
    }
    view["image_visible"] = v.imageVisible;
    if (v.paint) {
      auto paint = storeFile(*v.paint, "paint-");
      if (!paint) return refuse(paint.error().message);
      view["paint"] = {{"file", paint->file}, {"hash", hashHex(paint->hash)}};
      paintPaths.push_back(paint->path);
    } else {
      view["paint"] = nullptr;
      paintPaths.push_back(std::nullopt);
    }
    view["paint_visible"] = v.paintVisible;
    if (v.samples.empty()) {
      view["samples"] = nullptr;
    } else {
      const uint64_t checksum = samplesChecksum(v.samples);
      const std::string name = "samples-" + hashHex(checksum) + ".bin";
      const fs::path target = folder / name;
      std::error_code e;
      const fs::file_status targetStatus = fs::status(target, e);
      const bool present = fs::is_regular_file(targetStatus) &&
                           fs::file_size(target, e) == samplesFileSize(v.samples.size());
      if (!present) {
        if (auto s = writeSamplesFile(target, v.samples, checksum); !s)
          return refuse(s.error().message);
        if (targetStatus.type() == fs::file_type::not_found) rollback.created(target);
      }
      referenced.insert(name);
      view["samples"] = {
          {"file", name}, {"count", v.samples.size()}, {"checksum", hashHex(checksum)}};
    }
    viewsJson.push_back(std::move(view));
  }

  ordered_json manifest;
  manifest["format"] = kFormatName;
  manifest["version"] = kFormatVersion;
  manifest["mesh"] = {{"file", mesh->file}, {"hash", hashHex(mesh->hash)}};
  manifest["settings"] = {{"direction_bins", st.directionBinTarget},
                          {"samples_per_direction", st.samplesPerDirection},
                          {"yiq", st.yiq}};
  manifest["views"] = std::move(viewsJson);

  // The sidecars' renames (and a new folder's entry) must not be lost while the manifest's
  // rename survives.
  syncFolder(folder);
  if (folderStatus.type() == fs::file_type::not_found) syncFolder(manifestFile.parent_path());
  if (auto s = writeFileAtomically(manifestFile, manifest.dump(2) + "\n"); !s) return s;
  syncFolder(manifestFile.parent_path());
  rollback.commit();

  meshPath_ = mesh->path;
  for (size_t i = 0; i < views_.size(); ++i) {
    views_[i].image = imagePaths[i];
    views_[i].paint = paintPaths[i];
  }
  knownFiles_ = std::move(known);
  removeUnreferenced(folder, referenced);
  removeManifestTemporaries(manifestFile);
  return {};
}

}  // namespace aspect::project
