#include "aspect/paint/brush.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

namespace aspect::paint {
namespace {

float maxAlpha(const io::ImageRGBA& image) {
  float m = 0.0f;
  for (size_t i = 3; i < image.pixels.size(); i += 4) m = std::max(m, image.pixels[i]);
  return m;
}

TEST(Brush, CoverageIsFullInsideTheHardCoreAndFallsSmoothlyToTheRim) {
  EXPECT_EQ(dabCoverage(0.0, 10.0, 0.5), 1.0);
  EXPECT_EQ(dabCoverage(5.0, 10.0, 0.5), 1.0);
  EXPECT_EQ(dabCoverage(10.0, 10.0, 0.5), 0.0);
  double last = 1.0;
  for (double d = 5.0; d <= 10.0; d += 0.25) {
    const double c = dabCoverage(d, 10.0, 0.5);
    EXPECT_LE(c, last);
    last = c;
  }
  // A fully hard brush still has a one-pixel antialiased rim.
  EXPECT_EQ(dabCoverage(8.9, 10.0, 1.0), 1.0);
  EXPECT_GT(dabCoverage(9.5, 10.0, 1.0), 0.0);
  EXPECT_LT(dabCoverage(9.5, 10.0, 1.0), 1.0);
}

TEST(Brush, AStrokeCrossingItselfStaysAtItsOpacity) {
  io::ImageRGBA layer(100, 100);
  Brush brush{Vec3(1.0, 0.0, 0.0), 6.0, 0.5, 0.5, false};
  StrokePainter painter(layer, brush);
  for (int i = 0; i < 6; ++i) painter.addPoint({Vec2(i % 2 ? 80.0 : 20.0, 50.0), 1.0});
  EXPECT_NEAR(maxAlpha(layer), 0.5f, 1e-6f);
  EXPECT_NEAR(layer.at(50, 50)[3], 0.5f, 1e-6f);
  EXPECT_FLOAT_EQ(layer.at(50, 50)[0], 1.0f);  // straight alpha: the colour is the brush's
  EXPECT_EQ(layer.at(50, 20)[3], 0.0f);
  // A second stroke builds on the first.
  StrokePainter again(layer, brush);
  again.addPoint({Vec2(50.0, 50.0), 1.0});
  EXPECT_NEAR(layer.at(50, 50)[3], 0.75f, 1e-6f);
}

TEST(Brush, AFastStrokeLeavesNoGaps) {
  io::ImageRGBA layer(200, 40);
  StrokePainter painter(layer, Brush{Vec3(0, 0, 1), 3.0, 1.0, 1.0, false});
  painter.addPoint({Vec2(5.5, 20.5), 1.0});
  const PixelRect changed = painter.addPoint({Vec2(195.5, 20.5), 1.0});  // one mouse move
  for (int x = 5; x <= 195; ++x) EXPECT_EQ(layer.at(x, 20)[3], 1.0f) << x;
  EXPECT_LE(changed.x0, 5);
  EXPECT_GE(changed.x1, 196);
  EXPECT_EQ(painter.changed().y0, changed.y0);
}

// A stroke that leaves the layer for a million pixels and comes back costs a few steps out there
// (not millions of dabs), and paints inside as a stroke that stays in would.
TEST(Brush, AStrokeFarOffTheLayerPaintsOnlyWhereItCrossesIt) {
  io::ImageRGBA layer(100, 60);
  Brush brush{Vec3(0.0, 0.0, 1.0), 4.0, 1.0, 1.0, false};
  StrokePainter painter(layer, brush);
  painter.addPoint({Vec2(10.0, 20.0), 1.0});
  painter.addPoint({Vec2(9.9e6, 20.0), 1.0});
  painter.addPoint({Vec2(9.9e6, 40.0), 1.0});
  const PixelRect changed = painter.addPoint({Vec2(10.0, 40.0), 1.0});
  for (int x = 10; x < 100; ++x) {
    EXPECT_EQ(layer.at(x, 20)[3], 1.0f) << x;  // out along one row ...
    EXPECT_EQ(layer.at(x, 40)[3], 1.0f) << x;  // ... and back along another
  }
  EXPECT_EQ(layer.at(50, 30)[3], 0.0f);
  EXPECT_EQ(changed.x1, 100);
  // Points beyond ten million pixels are refused when strokes are read.
  auto far = parseStrokes(R"([{"colour": [1, 0, 0], "radius": 2, "points": [[0, 0], [2e7, 0]]}])",
                          "far.json");
  ASSERT_FALSE(far.ok());
  EXPECT_NE(far.error().message.find("10,000,000 pixels"), std::string::npos);
}

TEST(Brush, PressureScalesTheRadius) {
  io::ImageRGBA light(60, 60), firm(60, 60);
  StrokePainter(light, Brush{Vec3(1, 1, 1), 20.0, 1.0, 1.0, false}).addPoint({Vec2(30, 30), 0.25});
  StrokePainter(firm, Brush{Vec3(1, 1, 1), 20.0, 1.0, 1.0, false}).addPoint({Vec2(30, 30), 1.0});
  EXPECT_EQ(light.at(30 + 8, 30)[3], 0.0f);  // radius 5
  EXPECT_EQ(firm.at(30 + 8, 30)[3], 1.0f);   // radius 20
}

TEST(Brush, TheEraserLowersAlphaByItsOpacity) {
  io::ImageRGBA layer(50, 50);
  for (size_t i = 0; i < layer.pixels.size(); i += 4) {
    layer.pixels[i] = 0.2f;
    layer.pixels[i + 3] = 1.0f;
  }
  StrokePainter(layer, Brush{Vec3(0, 0, 0), 8.0, 1.0, 0.5, true}).addPoint({Vec2(25, 25), 1.0});
  EXPECT_NEAR(layer.at(25, 25)[3], 0.5f, 1e-6f);
  EXPECT_FLOAT_EQ(layer.at(25, 25)[0], 0.2f);  // the colour stays
  EXPECT_EQ(layer.at(2, 2)[3], 1.0f);
}

TEST(Brush, CompositeIsPaintOverTheImage) {
  io::ImageRGBA image(2, 1), paint(2, 1);
  image.at(0, 0)[1] = 1.0f, image.at(0, 0)[3] = 1.0f;  // opaque green
  image.at(1, 0)[1] = 1.0f, image.at(1, 0)[3] = 0.0f;  // transparent
  paint.at(0, 0)[0] = 1.0f, paint.at(0, 0)[3] = 0.25f;
  paint.at(1, 0)[0] = 1.0f, paint.at(1, 0)[3] = 0.5f;
  const io::ImageRGBA out = composite(&image, &paint);
  EXPECT_NEAR(out.at(0, 0)[0], 0.25f, 1e-6f);
  EXPECT_NEAR(out.at(0, 0)[1], 0.75f, 1e-6f);
  EXPECT_NEAR(out.at(0, 0)[3], 1.0f, 1e-6f);
  EXPECT_NEAR(out.at(1, 0)[0], 1.0f, 1e-6f);
  EXPECT_NEAR(out.at(1, 0)[3], 0.5f, 1e-6f);
  EXPECT_EQ(composite(nullptr, &paint).pixels, paint.pixels);
  EXPECT_EQ(composite(&image, nullptr).pixels, image.pixels);
  EXPECT_EQ(composite(nullptr, nullptr).width, 0);
}

// A rectangle composited in place is the whole composite there; elsewhere it stays.
TEST(Brush, CompositingARectangleIsTheWholeCompositeThere) {
  io::ImageRGBA image(6, 5), paint(6, 5);
  for (int y = 0; y < 5; ++y)
    for (int x = 0; x < 6; ++x)
      for (int c = 0; c < 4; ++c) {
        image.at(x, y)[c] = float((x * 7 + y * 3 + c) % 5) / 4.0f;
        paint.at(x, y)[c] = float((x * 2 + y * 5 + c) % 7) / 6.0f;
      }
  for (const io::ImageRGBA* under :
       {static_cast<const io::ImageRGBA*>(&image), static_cast<const io::ImageRGBA*>(nullptr)}) {
    io::ImageRGBA partial(image.width, image.height);
    const PixelRect rect{1, 2, 5, 9};  // clipped to the image
    compositeInto(partial, under, &paint, rect);
    const io::ImageRGBA whole = composite(under, &paint);
    for (int y = 0; y < image.height; ++y)
      for (int x = 0; x < image.width; ++x)
        for (int c = 0; c < 4; ++c) {
          const bool in = x >= rect.x0 && x < rect.x1 && y >= rect.y0 && y < rect.y1;
          EXPECT_EQ(partial.at(x, y)[c], in ? whole.at(x, y)[c] : 0.0f) << x << "," << y;
        }
  }
}

TEST(Brush, StrokesRoundTripThroughJson) {
  std::vector<Stroke> strokes(2);
  strokes[0].brush = Brush{Vec3(0.5, 0.25, 0.0), 7.5, 0.3, 0.8, false};
  strokes[0].points = {{Vec2(1, 2), 1.0}, {Vec2(3.5, 4), 0.5}};
  strokes[1].brush = Brush{Vec3(0, 0, 0), 2.0, 1.0, 1.0, true};
  strokes[1].points = {{Vec2(9, 9), 0.0}};
  auto parsed = parseStrokes(strokesToJson(strokes), "s.json");
  ASSERT_TRUE(parsed.ok()) << parsed.error().message;
  ASSERT_EQ(parsed->size(), 2u);
  for (size_t i = 0; i < 2; ++i) {
    const Stroke &a = strokes[i], &b = (*parsed)[i];
    EXPECT_TRUE(a.brush.colour.isApprox(b.brush.colour, 1e-5) || a.brush.colour.isZero());
    EXPECT_EQ(a.brush.radius, b.brush.radius);
    EXPECT_EQ(a.brush.hardness, b.brush.hardness);
    EXPECT_EQ(a.brush.opacity, b.brush.opacity);
    EXPECT_EQ(a.brush.eraser, b.brush.eraser);
    ASSERT_EQ(a.points.size(), b.points.size());
    for (size_t p = 0; p < a.points.size(); ++p) {
      EXPECT_EQ(a.points[p].position, b.points[p].position);
      EXPECT_EQ(a.points[p].pressure, b.points[p].pressure);
    }
  }
}

TEST(Brush, BadStrokesAreRefusedByNameAndField) {
  const struct {
    const char* json;
    const char* message;
  } cases[] = {
      {"{", "s.json: invalid JSON"},
      {"{}", "s.json: expected an array of strokes"},
      {"[{\"radius\": 3, \"points\": [[0, 0]]}]", "s.json: stroke 0: \"colour\" must be [r, g, b]"},
      {"[{\"colour\": [1, 0, 2], \"radius\": 3, \"points\": [[0, 0]]}]",
       "s.json: stroke 0: \"colour\" values must be 0 to 1"},
      {"[{\"colour\": [1, 0, 0], \"points\": [[0, 0]]}]",
       "s.json: stroke 0: \"radius\" (pixels) is missing"},
      {"[{\"colour\": [1, 0, 0], \"radius\": 0, \"points\": [[0, 0]]}]",
       "s.json: stroke 0: radius must be above 0 and at most 4096"},
      {"[{\"colour\": [1, 0, 0], \"radius\": 2, \"opacity\": 1.5, \"points\": [[0, 0]]}]",
       "s.json: stroke 0: opacity must be 0 to 1"},
      {"[{\"colour\": [1, 0, 0], \"radius\": 2, \"points\": []}]",
       "s.json: stroke 0: \"points\" must be a non-empty array of [x, y] or [x, y, pressure]"},
      {"[{\"colour\": [1, 0, 0], \"radius\": 2, \"points\": [[0, 0, 2]]}]",
       "s.json: stroke 0: pressure must be 0 to 1"},
      {"[{\"colour\": [1, 0, 0], \"radius\": 2, \"points\": [[0]]}]",
       "s.json: stroke 0: a point must be [x, y] or [x, y, pressure]"},
      {"[{\"colour\": [1, 0, 0], \"radius\": 2, \"size\": 3, \"points\": [[0, 0]]}]",
       "s.json: stroke 0: unknown field \"size\""},
  };
  for (const auto& c : cases) {
    auto parsed = parseStrokes(c.json, "s.json");
    ASSERT_FALSE(parsed.ok()) << c.json;
    EXPECT_EQ(parsed.error().message, c.message);
  }
  io::ImageRGBA layer(4, 4);
  std::vector<Stroke> bad(1);
  bad[0].brush.radius = -1.0;
  bad[0].points = {{Vec2(1, 1), 1.0}};
  auto painted = paintStrokes(layer, bad, "mine");
  ASSERT_FALSE(painted.ok());
  EXPECT_EQ(painted.error().message, "mine: stroke 0: radius must be above 0 and at most 4096");
}

}  // namespace
}  // namespace aspect::paint
