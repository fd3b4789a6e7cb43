// An image file as Aspect reads every image: io::readImage, which picks the reader by the file's
// first bytes (whatever its name), checks PNGs with libpng and decodes through OpenImageIO.

#include <cmath>

#include "aspect/io/image_io.h"
#include "aspect/util/check.h"
#include "fuzz_support.h"

namespace aspect::fuzz {

bool imageTarget(Bytes input) {
  silenceLog();
  const std::string_view bytes = asText(input);
  const std::filesystem::path path = scratchFolder() / "fuzz-image";
  writeFile(path, bytes);
  auto image = io::readImage(path);
  if (!image) return refused(image.error(), path.string());
  ASPECT_CHECK(image->width > 0 && image->height > 0);
  ASPECT_CHECK_EQ(image->pixels.size(), size_t(image->width) * size_t(image->height) * 4);
  for (float v : image->pixels) ASPECT_CHECK_MSG(std::isfinite(v), "a non-finite pixel value");
  return true;
}

}  // namespace aspect::fuzz
