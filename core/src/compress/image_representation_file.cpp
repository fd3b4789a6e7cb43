#include "aspect/compress/image_representation_file.h"

#include <nlohmann/json.hpp>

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
    const std::string name = stem + "-" + std::to_string(p) + "." + extensionOf(options.format);
    const fs::path path = layoutPath.parent_path() / name;
    // Full chroma: a tile's neighbouring cells are unrelated, and 4:2:0 would bleed their colours.
    if (Status s = io::writeImage(image, path, {options.jpegQuality, false}); !s.ok()) return s;
    auto bytes = readInputFile(path, kPageFileLimit);
    if (!bytes.ok()) return bytes.error();
    pages.push_back({{"file", name},
                     {"width", w},
                     {"height", h},
                     {"hash", project::hashHex(project::contentHash(*bytes))}});
  }
  json tiles = json::array(), empty = json::array();
  for (int c = 0; c < rep.chartCount(); ++c) {
    const ChartLayout& L = rep.chart(c);
    tiles.push_back({L.cells, L.directions, L.radius, L.page, L.x, L.y});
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
                 {"empty_cells", std::move(empty)}};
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
};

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
          key != "empty_cells")
        return Error{name + ": unknown field \"" + key + "\""};
    const int version = j.at("version").get<int>();
    if (version > kVersion)
      return Error{name + ": format version " + std::to_string(version) +
                   " is newer than this Aspect supports (" + std::to_string(kVersion) + ")"};
    if (version < 1) return Error{name + ": bad format version"};
    out.info.key = j.at("key").get<std::string>();
    auto format = parsePixelFormat(j.at("pixel_format").get<std::string>());
    if (!format.ok()) return Error{name + ": " + format.error().message};
    out.info.format = *format;
    out.info.quality = j.at("quality").get<int>();
    if (out.info.quality < 1 || out.info.quality > 100)
      return Error{name + ": quality out of range"};
    out.charts = j.at("charts").get<int>();
    if (out.charts < 0) return Error{name + ": bad chart count"};
    std::error_code ec;
    out.info.bytes = bytes->size();
    for (const json& page : j.at("pages")) {
      const std::string file = page.at("file").get<std::string>();
      if (file.empty() || file.find('/') != std::string::npos || file == "." || file == "..")
        return Error{name + ": page file \"" + file + "\" is not a plain name"};
      const int w = page.at("width").get<int>(), h = page.at("height").get<int>();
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
      L.cells = t[0].get<int>();
      L.directions = t[1].get<int>();
      L.radius = t[2].get<float>();
      L.page = t[3].get<int>();
      L.x = t[4].get<int>();
      L.y = t[5].get<int>();
      out.tiles.push_back(L);
    }
    out.emptyCells.assign(size_t(out.charts), {});
    for (const json& row : j.at("empty_cells")) {
      if (!row.is_array() || row.empty()) return Error{name + ": bad \"empty_cells\" row"};
      const int chart = row[0].get<int>();
      if (chart < 0 || chart >= out.charts || !out.emptyCells[chart].empty())
        return Error{name + ": bad chart in \"empty_cells\""};
      for (size_t i = 1; i < row.size(); ++i)
        out.emptyCells[chart].push_back(row[i].get<uint32_t>());
    }
  } catch (const json::exception& e) {
    return Error{name + ": malformed layout (" + e.what() + ")"};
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
  auto rep =
      ImageRepresentation::assemble(atlas, std::move(parsed->tiles), std::move(parsed->pageSizes),
                                    std::move(pages), std::move(parsed->emptyCells));
  if (!rep.ok()) return Error{name + ": " + rep.error().message};
  return rep;
}

}  // namespace aspect::compress
