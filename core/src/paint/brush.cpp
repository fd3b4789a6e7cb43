#include "aspect/paint/brush.h"

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>

namespace aspect::paint {
namespace {

using nlohmann::json;

// Dabs a quarter of the radius apart: closer adds cost, farther shows beads on fast strokes.
constexpr double kSpacing = 0.25;
constexpr double kMaxRadius = 4096.0;
// Points farther off than this are surely mistakes, and the path's arithmetic stays exact.
constexpr double kMaxCoordinate = 1e7;

// Straight-alpha "over" of colour c at alpha a onto pixel p.
void over(float* p, const Vec3& c, float a) {
  const float da = p[3] * (1.0f - a);
  const float out = a + da;
  if (out <= 0.0f) {
    p[0] = p[1] = p[2] = p[3] = 0.0f;
    return;
  }
  for (int i = 0; i < 3; ++i) p[i] = (float(c[i]) * a + p[i] * da) / out;
  p[3] = out;
}

std::string checkBrush(const Brush& b) {
  if (!(b.radius > 0.0 && b.radius <= kMaxRadius)) return "radius must be above 0 and at most 4096";
  if (!(b.hardness >= 0.0 && b.hardness <= 1.0)) return "hardness must be 0 to 1";
  if (!(b.opacity >= 0.0 && b.opacity <= 1.0)) return "opacity must be 0 to 1";
  for (int i = 0; i < 3; ++i)
    if (!std::isfinite(b.colour[i])) return "colour must be finite";
  return {};
}

}  // namespace

void PixelRect::unite(const PixelRect& other) {
  if (other.empty()) return;
  if (empty()) {
    *this = other;
    return;
  }
  x0 = std::min(x0, other.x0);
  y0 = std::min(y0, other.y0);
  x1 = std::max(x1, other.x1);
  y1 = std::max(y1, other.y1);
}

double dabCoverage(double d, double r, double hardness) {
  const double inner = std::min(hardness * r, r - 1.0);
  if (d <= inner) return 1.0;
  if (d >= r) return 0.0;
  const double t = (d - inner) / (r - inner);  // 0 at the inner edge, 1 at the rim
  return 1.0 - t * t * (3.0 - 2.0 * t);
}

StrokePainter::StrokePainter(io::ImageRGBA& layer, const Brush& brush)
    : layer_(layer),
      brush_(brush),
      before_(layer),
      coverage_(size_t(layer.width) * size_t(layer.height), 0.0f) {}

void StrokePainter::dab(const Vec2& centre, double radius, PixelRect& changed) {
  radius = std::max(radius, 0.5);
  PixelRect r{std::max(0, int(std::floor(centre.x() - radius))),
              std::max(0, int(std::floor(centre.y() - radius))),
              std::min(layer_.width, int(std::ceil(centre.x() + radius)) + 1),
              std::min(layer_.height, int(std::ceil(centre.y() + radius)) + 1)};
  if (r.empty()) return;
  for (int y = r.y0; y < r.y1; ++y)
    for (int x = r.x0; x < r.x1; ++x) {
      const double d = (Vec2(x + 0.5, y + 0.5) - centre).norm();
      float& c = coverage_[size_t(y) * layer_.width + x];
      c = std::max(c, float(dabCoverage(d, radius, brush_.hardness)));
    }
  changed.unite(r);
}

void StrokePainter::composite(const PixelRect& rect) {
  const float opacity = float(brush_.opacity);
  for (int y = rect.y0; y < rect.y1; ++y)
    for (int x = rect.x0; x < rect.x1; ++x) {
      const float a = coverage_[size_t(y) * layer_.width + x] * opacity;
      float* p = layer_.at(x, y);
      const float* b = before_.at(x, y);
      std::copy(b, b + 4, p);
      if (a <= 0.0f) continue;
      if (brush_.eraser)
        p[3] = b[3] * (1.0f - a);
      else
        over(p, brush_.colour, a);
    }
}

double StrokePainter::distanceOffLayer(const Vec2& p) const {
  const double dx = std::max({0.0, -p.x(), p.x() - layer_.width});
  const double dy = std::max({0.0, -p.y(), p.y() - layer_.height});
  return std::hypot(dx, dy);
}

PixelRect StrokePainter::addPoint(const StrokePoint& point) {
  PixelRect changed;
  const double pressure = std::clamp(point.pressure, 0.0, 1.0);
  auto spacing = [&](double p) { return std::max(0.5, kSpacing * brush_.radius * p); };
  if (!last_) {
    dab(point.position, brush_.radius * pressure, changed);
    toNextDab_ = spacing(pressure);
  } else {
    // Dabs along the segment at the spacing, the radius following the pressure; what is left
    // of the spacing carries over to the next segment.
    const Vec2 from = last_->position, to = point.position;
    const double length = (to - from).norm();
    double at = 0.0;
    while (toNextDab_ <= length - at) {
      if (at + toNextDab_ == at) break;  // no step is small enough to move (never in range)
      at += toNextDab_;
      const double t = at / length;
      const double p = last_->pressure + t * (pressure - last_->pressure);
      const Vec2 centre = from + t * (to - from);
      toNextDab_ = spacing(p);
      // Far off the layer a dab touches nothing: step over as many as stay that far off, so
      // that a point a million pixels away costs a few steps rather than millions of dabs.
      const double clear = distanceOffLayer(centre) - brush_.radius - 1.0;
      if (clear > toNextDab_) {
        toNextDab_ *= std::floor(clear / toNextDab_);
        continue;
      }
      dab(centre, brush_.radius * p, changed);
    }
    toNextDab_ -= length - at;
  }
  last_ = StrokePoint{point.position, pressure};
  composite(changed);
  changed_.unite(changed);
  return changed;
}

Expected<PixelRect> paintStrokes(io::ImageRGBA& layer, const std::vector<Stroke>& strokes,
                                 const std::string& sourceName) {
  PixelRect changed;
  for (size_t i = 0; i < strokes.size(); ++i) {
    if (const std::string problem = checkBrush(strokes[i].brush); !problem.empty())
      return Error{sourceName + ": stroke " + std::to_string(i) + ": " + problem};
    StrokePainter painter(layer, strokes[i].brush);
    for (const StrokePoint& p : strokes[i].points) painter.addPoint(p);
    changed.unite(painter.changed());
  }
  return changed;
}

Expected<std::vector<Stroke>> parseStrokes(std::string_view text, const std::string& sourceName) {
  const json j = json::parse(text, nullptr, false);
  if (j.is_discarded()) return Error{sourceName + ": invalid JSON"};
  if (!j.is_array()) return Error{sourceName + ": expected an array of strokes"};
  std::vector<Stroke> strokes;
  for (size_t i = 0; i < j.size(); ++i) {
    const json& s = j[i];
    const std::string where = sourceName + ": stroke " + std::to_string(i) + ": ";
    if (!s.is_object()) return Error{where + "expected an object"};
    for (const auto& [key, value] : s.items())
      if (key != "colour" && key != "radius" && key != "hardness" && key != "opacity" &&
          key != "eraser" && key != "points")
        return Error{where + "unknown field \"" + key + "\""};
    Stroke stroke;
    if (!s.contains("colour") || !s["colour"].is_array() || s["colour"].size() != 3)
      return Error{where + "\"colour\" must be [r, g, b]"};
    for (int c = 0; c < 3; ++c) {
      if (!s["colour"][c].is_number()) return Error{where + "\"colour\" must be numbers"};
      const double v = s["colour"][c].get<double>();
      if (!(v >= 0.0 && v <= 1.0)) return Error{where + "\"colour\" values must be 0 to 1"};
      stroke.brush.colour[c] = io::srgbToLinear(float(v));
    }
    if (!s.contains("radius") || !s["radius"].is_number())
      return Error{where + "\"radius\" (pixels) is missing"};
    stroke.brush.radius = s["radius"].get<double>();
    if (s.contains("hardness")) {
      if (!s["hardness"].is_number()) return Error{where + "\"hardness\" must be a number"};
      stroke.brush.hardness = s["hardness"].get<double>();
    }
    if (s.contains("opacity")) {
      if (!s["opacity"].is_number()) return Error{where + "\"opacity\" must be a number"};
      stroke.brush.opacity = s["opacity"].get<double>();
    }
    if (s.contains("eraser")) {
      if (!s["eraser"].is_boolean()) return Error{where + "\"eraser\" must be true or false"};
      stroke.brush.eraser = s["eraser"].get<bool>();
    }
    if (const std::string problem = checkBrush(stroke.brush); !problem.empty())
      return Error{where + problem};
    if (!s.contains("points") || !s["points"].is_array() || s["points"].empty())
      return Error{where + "\"points\" must be a non-empty array of [x, y] or [x, y, pressure]"};
    for (const json& p : s["points"]) {
      if (!p.is_array() || p.size() < 2 || p.size() > 3)
        return Error{where + "a point must be [x, y] or [x, y, pressure]"};
      for (const json& v : p)
        if (!v.is_number() || !std::isfinite(v.get<double>()))
          return Error{where + "a point's values must be finite numbers"};
      if (std::abs(p[0].get<double>()) > kMaxCoordinate ||
          std::abs(p[1].get<double>()) > kMaxCoordinate)
        return Error{where + "a point must lie within 10,000,000 pixels of the image"};
      StrokePoint point{Vec2(p[0].get<double>(), p[1].get<double>()),
                        p.size() == 3 ? p[2].get<double>() : 1.0};
      if (!(point.pressure >= 0.0 && point.pressure <= 1.0))
        return Error{where + "pressure must be 0 to 1"};
      stroke.points.push_back(point);
    }
    strokes.push_back(std::move(stroke));
  }
  return strokes;
}

std::string strokesToJson(const std::vector<Stroke>& strokes) {
  json j = json::array();
  for (const Stroke& s : strokes) {
    json points = json::array();
    for (const StrokePoint& p : s.points)
      points.push_back({p.position.x(), p.position.y(), p.pressure});
    j.push_back(
        {{"colour",
          {io::linearToSrgb(float(s.brush.colour[0])), io::linearToSrgb(float(s.brush.colour[1])),
           io::linearToSrgb(float(s.brush.colour[2]))}},
         {"radius", s.brush.radius},
         {"hardness", s.brush.hardness},
         {"opacity", s.brush.opacity},
         {"eraser", s.brush.eraser},
         {"points", points}});
  }
  return j.dump(1) + "\n";
}

io::ImageRGBA composite(const io::ImageRGBA* image, const io::ImageRGBA* paint) {
  if (!image && !paint) return {};
  if (!paint) return *image;
  if (!image) return *paint;
  io::ImageRGBA out = *image;
  compositeInto(out, image, paint, {0, 0, out.width, out.height});
  return out;
}

void compositeInto(io::ImageRGBA& out, const io::ImageRGBA* image, const io::ImageRGBA* paint,
                   const PixelRect& rect) {
  const int x0 = std::max(rect.x0, 0), x1 = std::min(rect.x1, out.width);
  for (int y = std::max(rect.y0, 0); y < std::min(rect.y1, out.height); ++y)
    for (int x = x0; x < x1; ++x) {
      // Exactly as composite() has it: one layer alone is copied as it is.
      float* o = out.at(x, y);
      const float* under = image ? image->at(x, y) : paint ? paint->at(x, y) : nullptr;
      if (under)
        std::copy_n(under, 4, o);
      else
        std::fill_n(o, 4, 0.0f);
      if (!image || !paint) continue;
      const float* p = paint->at(x, y);
      if (p[3] > 0.0f) over(o, Vec3(p[0], p[1], p[2]), p[3]);
    }
}

}  // namespace aspect::paint
