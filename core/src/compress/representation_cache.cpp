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
  text += "; " + bakeOptionsText(options);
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
    if (info->format != PixelFormat::Jpeg)
      if (auto rep = readImageRepresentation(layout, atlas)) result.stale = std::move(*rep);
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
  tidyCache(manifestPath);
  return {};
}

void tidyCache(const fs::path& manifestPath) {
  const fs::path layout = cachedLayoutPath(manifestPath);
  std::set<fs::path> keep{fs::absolute(layout)};
  if (auto info = readImageRepresentationInfo(layout))
    for (const fs::path& page : info->pages) keep.insert(fs::absolute(page));
  // Ours: the layout's and the pages' names ("image.json", "image-<hash>.<ext>") and their
  // temporaries (".<name>.tmp-<pid>-<random><ext>", see aspect/util/atomic_file.cpp).
  auto ours = [](std::string_view name) {
    if (name.starts_with("."))
      return name.starts_with(".image") && name.find(".tmp-") != std::string_view::npos;
    return name.starts_with("image-");
  };
  std::error_code ec;
  std::vector<fs::path> doomed;  // collected first: removing while iterating is unspecified
  for (fs::directory_iterator it(layout.parent_path(), ec), end; !ec && it != end;
       it.increment(ec)) {
    std::error_code typeError;
    if (ours(it->path().filename().string()) && !keep.count(fs::absolute(it->path())) &&
        it->is_regular_file(typeError))
      doomed.push_back(it->path());
  }
  for (const fs::path& p : doomed) fs::remove(p, ec);  // a failure costs only disk space
}

}  // namespace aspect::compress
