#include "aspect/compress/representation_cache.h"

#include <algorithm>
#include <set>
#include <string_view>

namespace aspect::compress {
namespace fs = std::filesystem;

namespace {

constexpr const char* kCacheFolder = "cache";
constexpr const char* kLayoutName = "image.json";

}  // namespace

std::string bakeKey(const project::Project& project, const BakeOptions& options) {
  // The parts as text, hashed: readable to debug, short to store.
  std::string text = "bake " + std::to_string(kBakeVersion) + "; mesh " +
                     project.meshPath().filename().string() + "; bins " +
                     std::to_string(project.settings().directionBinTarget);
  std::vector<const project::View*> views;
  for (const project::View& v : project.views()) views.push_back(&v);
  std::sort(views.begin(), views.end(),
            [](const project::View* a, const project::View* b) { return a->source < b->source; });
  for (const project::View* v : views) {
    const std::string_view bytes(reinterpret_cast<const char*>(v->samples.data()),
                                 v->samples.size() * sizeof(samples::Sample));
    text += "; view " + std::to_string(v->source) + " weight " + std::to_string(v->weight) +
            " samples " + project::hashHex(project::contentHash(bytes));
  }
  const reconstruct::ReconstructOptions& r = options.reconstruct;
  const ImageLayoutOptions& l = options.layout;
  text += "; k " + std::to_string(r.samplesPerDirection) + " n " + std::to_string(r.directionBins) +
          " fit " + std::to_string(int(r.fit)) + " yiq " + std::to_string(r.yiq) + " chroma " +
          std::to_string(r.chromaSamples);
  text += "; cells " + std::to_string(l.minCells) + "-" + std::to_string(l.maxCells) + "/" +
          std::to_string(l.fixedCells) + " directions " + std::to_string(l.minDirections) + "-" +
          std::to_string(l.maxDirections) + "/" + std::to_string(l.fixedDirections) + " spacing " +
          std::to_string(l.cellsPerSampleSpacing) + " budget " +
          std::to_string(l.maxPixelsPerSample) + " page " + std::to_string(l.pageSize);
  text += "; fit " + std::to_string(options.fitSamples) + " " +
          std::to_string(options.fitStiffness) + " " + std::to_string(options.fitIterations);
  return "bake-" + std::to_string(kBakeVersion) + "-" +
         project::hashHex(project::contentHash(text));
}

fs::path cachedLayoutPath(const fs::path& manifestPath) {
  return project::sidecarFolder(manifestPath) / kCacheFolder / kLayoutName;
}

CacheLookup lookUpCachedRepresentation(const fs::path& manifestPath, const std::string& key,
                                       const manifold::Atlas& atlas) {
  CacheLookup result;
  const fs::path layout = cachedLayoutPath(manifestPath);
  std::error_code ec;
  if (!fs::exists(layout, ec)) {
    result.reason = "none";
    return result;
  }
  auto info = readImageRepresentationInfo(layout);
  if (!info) {
    result.reason = info.error().message;
    return result;
  }
  result.info = *info;
  if (info->key != key) {
    result.reason = "stale (baked from other samples or settings)";
    return result;
  }
  auto rep = readImageRepresentation(layout, atlas);
  if (!rep) {
    result.reason = rep.error().message;
    return result;
  }
  result.representation = std::move(*rep);
  return result;
}

Status storeCachedRepresentation(const ImageRepresentation& representation,
                                 const fs::path& manifestPath, const StoreOptions& options) {
  const fs::path layout = cachedLayoutPath(manifestPath);
  std::error_code ec;
  fs::create_directories(layout.parent_path(), ec);
  if (ec)
    return Error{layout.parent_path().string() +
                 ": cannot create the cache folder: " + ec.message()};
  if (Status s = writeImageRepresentation(representation, layout, options); !s) return s;
  // Pages of an earlier bake in another format (or with more pages) are no longer named.
  auto info = readImageRepresentationInfo(layout);
  if (!info) return info.error();
  std::set<fs::path> keep(info->pages.begin(), info->pages.end());
  keep.insert(fs::absolute(layout));
  std::vector<fs::path> doomed;
  for (fs::directory_iterator it(layout.parent_path(), ec), end; !ec && it != end;
       it.increment(ec)) {
    const std::string name = it->path().filename().string();
    if (name.starts_with("image-") && !keep.count(fs::absolute(it->path())))
      doomed.push_back(it->path());
  }
  for (const fs::path& p : doomed) fs::remove(p, ec);
  return {};
}

}  // namespace aspect::compress
