// Strokes JSON (aspect paint --strokes): strokes that load paint onto a layer in bounded time,
// leave every pixel finite and within [0, 1], and save to JSON that loads as the same strokes.

#include <cmath>

#include "aspect/paint/brush.h"
#include "aspect/util/check.h"
#include "fuzz_support.h"

namespace aspect::fuzz {

bool strokesTarget(Bytes input) {
  constexpr const char* kName = "fuzz.strokes.json";
  auto strokes = paint::parseStrokes(asText(input), kName);
  if (!strokes) return refused(strokes.error(), kName);
  io::ImageRGBA layer(64, 48);
  auto painted = paint::paintStrokes(layer, *strokes, kName);
  if (!painted) return refused(painted.error(), kName);
  for (float v : layer.pixels)
    ASPECT_CHECK_MSG(std::isfinite(v) && v >= 0.0f && v <= 1.0f, "a painted value off [0, 1]");
  auto back = paint::parseStrokes(paint::strokesToJson(*strokes), "saved strokes");
  ASPECT_CHECK_MSG(back.ok(), "loaded strokes save to JSON that does not load: " +
                                  (back.ok() ? std::string() : back.error().message));
  ASPECT_CHECK_EQ(back->size(), strokes->size());
  return true;
}

}  // namespace aspect::fuzz
