#include "aspect/compress/image_representation_file.h"

#include <nlohmann/json.hpp>

#include <cmath>
#include <limits>
#include <optional>

#include "aspect/io/image_io.h"
#include "aspect/project/project.h"
#include "aspect/util/atomic_file.h"
#include "aspect/util/input_file.h"

namespace aspect::compress {
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

constexpr int kVersion = 1;
constexpr const char* kFormat = "aspect-image-representation";
// A layout names at most a few thousand pages and lists every chart: far below this.
constexpr InputLimit kLayoutFileLimit{256 * kMiB, "an image representation layout"};
// A page of at most 65536 x 65536 pixels (they are 4096 wide by default).
constexpr InputLimit kPageFileLimit{32 * kGiB, "an image representation page"};

const char* formatName(PixelFormat f) {
  switch (f) {
    case PixelFormat::Exr:
      return "exr";
    case PixelFormat::Png:
      return "png";
    case PixelFormat::Jpeg:
      return "jpeg";
  }
  return "exr";
}

}  // namespace

const char* extensionOf(PixelFormat format) {
  return format == PixelFormat::Jpeg ? "jpg" : formatName(format);
}

Expected<PixelFormat> parsePixelFormat(const std::string& name) {
  if (name == "exr") return PixelFormat::Exr;
  if (name == "png") return PixelFormat::Png;
  if (name == "jpeg" || name == "jpg") return PixelFormat::Jpeg;
  return Error{"unknown pixel format \"" + name + "\" (exr, png or jpeg)"};
}

Status writeImageRepresentation(const ImageRepresentation& rep, const fs::path& layoutPath,
                                const StoreOptions& options) {
  if (options.jpegQuality < 1 || options.jpegQuality > 100)
    return Error{layoutPath.string() + ": JPEG quality must be 1 to 100 (got " +
                 std::to_string(options.jpegQuality) + ")"};
  json pages = json::array();
  const std::string stem = layoutPath.stem().string();
  for (int p = 0; p < rep.pageCount(); ++p) {
    const int w = rep.pageWidth(p), h = rep.pageHeight(p);
    io::ImageRGBA image(w, h);
    const std::vector<float>& rgb = rep.page(p);
    for (size_t i = 0; i < size_t(w) * h; ++i) {
      for (int c = 0; c < 3; ++c) image.pixels[i * 4 + c] = rgb[i * 3 + c];
      image.pixels[i * 4 + 3] = 1.0f;
    }
    // Written under a working name, then named by its content: a new bake's pages never replace
    // the pages the old layout names, so until the new layout lands the old bake stays whole.
    const std::string ext = extensionOf(options.format);
    const fs::path written =
        layoutPath.parent_path() / (stem + "-new-" + std::to_string(p) + "." + ext);
    // Full chroma: a tile's neighbouring cells are unrelated, and 4:2:0 would bleed their colours.
    if (Status s = io::writeImage(image, written, {options.jpegQuality, false}); !s.ok()) return s;
    auto bytes = readInputFile(written, kPageFileLimit);
    if (!bytes.ok()) return bytes.error();
    const std::string hash = project::hashHex(project::contentHash(*bytes));
    const std::string name = stem + "-" + hash + "." + ext;
    std::error_code ec;
    fs::rename(written, layoutPath.parent_path() / name, ec);
    if (ec) return Error{written.string() + ": cannot rename: " + ec.message()};
    pages.push_back({{"file", name}, {"width", w}, {"height", h}, {"hash", hash}});
  }
  json tiles = json::array(), empty = json::array(), keys = json::array();
  for (int c = 0; c < rep.chartCount(); ++c) {
    const ChartLayout& L = rep.chart(c);
    tiles.push_back({L.cells, L.directions, L.radius, L.page, L.x, L.y});
    keys.push_back(project::hashHex(rep.chartKey(c)));
    if (L.cells == 0) continue;
    const std::vector<uint32_t> cells = rep.emptyCells(c);
    if (cells.empty()) continue;
    json row = json::array({c});
    for (uint32_t e : cells) row.push_back(e);
    empty.push_back(std::move(row));
  }
  json layout = {{"format", kFormat},
                 {"version", kVersion},
                 {"key", options.key},
                 {"charts", rep.chartCount()},
                 {"pixel_format", formatName(options.format)},
                 {"quality", options.format == PixelFormat::Jpeg ? options.jpegQuality : 100},
                 {"pages", std::move(pages)},
                 {"tiles", std::move(tiles)},
                 {"empty_cells", std::move(empty)},
                 {"chart_keys", std::move(keys)}};
  return writeFileAtomically(layoutPath, layout.dump() + "\n");
}

namespace {

// The layout's fields, checked; pages not read.
struct ParsedLayout {
  StoredInfo info;
  int charts = 0;
  std::vector<std::pair<int, int>> pageSizes;
  std::vector<std::string> pageHashes;
  std::vector<ChartLayout> tiles;
  std::vector<std::vector<uint32_t>> emptyCells;
  std::vector<uint64_t> chartKeys;  // empty when the layout has none
};

// 16 hex digits, as project::hashHex writes them.
std::optional<uint64_t> parseHashHex(const std::string& text) {
  if (text.size() != 16) return std::nullopt;
  uint64_t value = 0;
  for (char c : text) {
    const int digit = c >= '0' && c <= '9' ? c - '0' : c >= 'a' && c <= 'f' ? c - 'a' + 10 : -1;
    if (digit < 0) return std::nullopt;
    value = value << 4 | uint64_t(digit);
  }
  return value;
}

// nlohmann's get<int>() converts a fraction or an out-of-range number with undefined behaviour
// (the layout fuzzer found 1e56 as a tile's number), so every number is checked first.
struct BadNumber {
  std::string message;
};

template <class T>
T integer(const json& v, const char* what) {
  static_assert(sizeof(T) <= 4, "the range check below works in 64-bit integers");
  const bool inRange = v.is_number_unsigned()
                           ? v.get<uint64_t>() <= uint64_t(std::numeric_limits<T>::max())
                           : v.is_number_integer() &&
                                 v.get<int64_t>() >= int64_t(std::numeric_limits<T>::min()) &&
                                 v.get<int64_t>() <= int64_t(std::numeric_limits<T>::max());
  if (!inRange) throw BadNumber{std::string(what) + " must be an integer in range"};
  return T(v.get<int64_t>());
}

float finiteFloat(const json& v, const char* what) {
  const double d = v.is_number() ? v.get<double>() : std::numeric_limits<double>::quiet_NaN();
  if (!(std::abs(d) <= double(std::numeric_limits<float>::max())))
    throw BadNumber{std::string(what) + " must be a finite number"};
  return float(d);
}

Expected<ParsedLayout> parseLayout(const fs::path& layoutPath) {
  const std::string name = layoutPath.string();
  auto bytes = readInputFile(layoutPath, kLayoutFileLimit);
  if (!bytes.ok()) return Error{bytes.error().message};
  ParsedLayout out;
  try {
    const json j = json::parse(*bytes);
    if (!j.is_object() || j.value("format", "") != kFormat)
      return Error{name + ": not an Aspect image representation layout"};
    for (const auto& [key, value] : j.items())
      if (key != "format" && key != "version" && key != "key" && key != "charts" &&
          key != "pixel_format" && key != "quality" && key != "pages" && key != "tiles" &&
          key != "empty_cells" && key != "chart_keys")
        return Error{name + ": unknown field \"" + key + "\""};
    const int version = integer<int>(j.at("version"), "\"version\"");
    if (version > kVersion)
      return Error{name + ": format version " + std::to_string(version) +
                   " is newer than this Aspect supports (" + std::to_string(kVersion) + ")"};
    if (version < 1) return Error{name + ": bad format version"};
    out.info.key = j.at("key").get<std::string>();
    auto format = parsePixelFormat(j.at("pixel_format").get<std::string>());
    if (!format.ok()) return Error{name + ": " + format.error().message};
    out.info.format = *format;
    out.info.quality = integer<int>(j.at("quality"), "\"quality\"");
    if (out.info.quality < 1 || out.info.quality > 100)
      return Error{name + ": quality out of range"};
    out.charts = integer<int>(j.at("charts"), "\"charts\"");
    if (out.charts < 0) return Error{name + ": bad chart count"};
    std::error_code ec;
    out.info.bytes = bytes->size();
    for (const json& page : j.at("pages")) {
      const std::string file = page.at("file").get<std::string>();
      if (file.empty() || file.find('/') != std::string::npos || file == "." || file == "..")
        return Error{name + ": page file \"" + file + "\" is not a plain name"};
      const int w = integer<int>(page.at("width"), "a page's width"),
                h = integer<int>(page.at("height"), "a page's height");
      if (w < 1 || h < 1 || w > 65536 || h > 65536) return Error{name + ": bad page size"};
      const fs::path path = fs::absolute(layoutPath.parent_path() / file);
      out.info.pages.push_back(path);
      out.pageSizes.push_back({w, h});
      out.pageHashes.push_back(page.at("hash").get<std::string>());
      out.info.bytes += fs::file_size(path, ec);
    }
    const json& tiles = j.at("tiles");
    if (!tiles.is_array() || int(tiles.size()) != out.charts)
      return Error{name + ": \"tiles\" must list each of its " + std::to_string(out.charts) +
                   " charts"};
    for (const json& t : tiles) {
      if (!t.is_array() || t.size() != 6) return Error{name + ": a tile must have six numbers"};
      ChartLayout L;
      L.cells = integer<int>(t[0], "a tile's cells");
      L.directions = integer<int>(t[1], "a tile's directions");
      L.radius = finiteFloat(t[2], "a tile's radius");
      L.page = integer<int>(t[3], "a tile's page");
      L.x = integer<int>(t[4], "a tile's x");
      L.y = integer<int>(t[5], "a tile's y");
      out.tiles.push_back(L);
    }
    out.emptyCells.assign(size_t(out.charts), {});
    for (const json& row : j.at("empty_cells")) {
      if (!row.is_array() || row.empty()) return Error{name + ": bad \"empty_cells\" row"};
      const int chart = integer<int>(row[0], "an \"empty_cells\" chart");
      if (chart < 0 || chart >= out.charts || !out.emptyCells[chart].empty())
        return Error{name + ": bad chart in \"empty_cells\""};
      for (size_t i = 1; i < row.size(); ++i)
        out.emptyCells[chart].push_back(integer<uint32_t>(row[i], "an empty cell"));
    }
    if (j.contains("chart_keys")) {
      const json& keys = j.at("chart_keys");
      if (!keys.is_array() || int(keys.size()) != out.charts)
        return Error{name + ": \"chart_keys\" must list each of its " + std::to_string(out.charts) +
                     " charts"};
      for (const json& k : keys) {
        const auto key = k.is_string() ? parseHashHex(k.get<std::string>()) : std::nullopt;
        if (!key) return Error{name + ": a chart key must be 16 hex digits"};
        out.chartKeys.push_back(*key);
      }
    }
  } catch (const json::exception& e) {
    return Error{name + ": malformed layout (" + e.what() + ")"};
  } catch (const BadNumber& e) {
    return Error{name + ": " + e.message};
  }
  return out;
}

}  // namespace

Expected<StoredInfo> readImageRepresentationInfo(const fs::path& layoutPath) {
  auto parsed = parseLayout(layoutPath);
  if (!parsed.ok()) return parsed.error();
  return parsed->info;
}

Expected<ImageRepresentation> readImageRepresentation(const fs::path& layoutPath,
                                                      const manifold::Atlas& atlas) {
  auto parsed = parseLayout(layoutPath);
  if (!parsed.ok()) return parsed.error();
  const std::string name = layoutPath.string();
  if (parsed->charts != atlas.chartCount())
    return Error{name + ": made for a mesh with " + std::to_string(parsed->charts) +
                 " charts, this one has " + std::to_string(atlas.chartCount())};
  std::vector<std::vector<float>> pages;
  for (size_t p = 0; p < parsed->info.pages.size(); ++p) {
    const fs::path& path = parsed->info.pages[p];
    auto bytes = readInputFile(path, kPageFileLimit);
    if (!bytes.ok()) return bytes.error();
    if (project::hashHex(project::contentHash(*bytes)) != parsed->pageHashes[p])
      return Error{path.string() + ": damaged (its hash does not match " + name + ")"};
    auto image = io::readImage(path);
    if (!image.ok()) return image.error();
    const auto [w, h] = parsed->pageSizes[p];
    if (image->width != w || image->height != h)
      return Error{path.string() + ": is " + std::to_string(image->width) + "x" +
                   std::to_string(image->height) + ", " + name + " says " + std::to_string(w) +
                   "x" + std::to_string(h)};
    std::vector<float> rgb(size_t(w) * h * 3);
    for (size_t i = 0; i < size_t(w) * h; ++i)
      for (int c = 0; c < 3; ++c) rgb[i * 3 + c] = image->pixels[i * 4 + c];
    pages.push_back(std::move(rgb));
  }
  auto rep = ImageRepresentation::assemble(
      atlas, std::move(parsed->tiles), std::move(parsed->pageSizes), std::move(pages),
      std::move(parsed->emptyCells), std::move(parsed->chartKeys));
  if (!rep.ok()) return Error{name + ": " + rep.error().message};
  return rep;
}

}  // namespace aspect::compress
