// make_fish_drawings: the nine "hand-drawn images" of the fish for the report's hand-drawn
// example (Grimm, section 8.3), as scans of coloured-pencil and ink drawings on paper, one per
// camera, drawn by ray casting the limit surface of examples/fish.obj.
//
//   make_fish_drawings MESH DIR            draws DIR/<view>.png from DIR/<view>.camera.json
//   make_fish_drawings --cameras MESH DIR  writes those nine cameras and DIR/between/*.camera.json
//
// The fish's markings are a function of the surface point, so the sheets agree with each other
// the way one artist's drawings of one fish do. What an artist does anew on every sheet (the
// hatching direction, stroke noise, slightly different pencils, the paper, where colour strays
// past the lines) comes from a seed per view, so the output is the same on every run.

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "aspect/camera/camera.h"
#include "aspect/io/image_io.h"
#include "aspect/mesh/control_mesh.h"
#include "aspect/raycast/ray_scene.h"
#include "aspect/raycast/tessellation.h"
#include "aspect/subd/limit_surface.h"

namespace {

using aspect::Vec2;
using aspect::Vec3;
namespace fs = std::filesystem;

constexpr double kPi = aspect::kPi;
constexpr int kWidth = 640, kHeight = 480;
constexpr int kSuper = 2;  // drawn at twice the size and scanned down: soft, antialiased lines

// ---------------------------------------------------------------------------------------------
// Deterministic randomness. Hashes, not <random>: the standard distributions differ between
// standard libraries, and the pictures should not.

uint64_t splitmix(uint64_t x) {
  x += 0x9e3779b97f4a7c15ull;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ull;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebull;
  return x ^ (x >> 31);
}

uint64_t hashOf(uint64_t seed, int64_t a, int64_t b = 0, int64_t c = 0) {
  return splitmix(splitmix(splitmix(seed ^ uint64_t(a)) ^ uint64_t(b)) ^ uint64_t(c));
}

double unit(uint64_t h) {  // [0, 1)
  return double(h >> 11) * 0x1.0p-53;
}

uint64_t seedOf(std::string_view name) {  // FNV-1a, stable across platforms
  uint64_t h = 0xcbf29ce484222325ull;
  for (char c : name) h = (h ^ uint64_t(uint8_t(c))) * 0x100000001b3ull;
  return splitmix(h);
}

double fade(double t) {
  return t * t * t * (t * (t * 6.0 - 15.0) + 10.0);
}

double smoothstep(double e0, double e1, double x) {
  const double t = std::clamp((x - e0) / (e1 - e0), 0.0, 1.0);
  return t * t * (3.0 - 2.0 * t);
}

// Value noise in [-1, 1] with a smooth (C2) fade.
double noise2(double x, double y, uint64_t seed) {
  const double fx = std::floor(x), fy = std::floor(y);
  const auto ix = int64_t(fx), iy = int64_t(fy);
  const double tx = fade(x - fx), ty = fade(y - fy);
  auto v = [&](int64_t a, int64_t b) { return 2.0 * unit(hashOf(seed, a, b)) - 1.0; };
  return std::lerp(std::lerp(v(ix, iy), v(ix + 1, iy), tx),
                   std::lerp(v(ix, iy + 1), v(ix + 1, iy + 1), tx), ty);
}

double noise3(const Vec3& p, uint64_t seed) {
  const Vec3 f(std::floor(p.x()), std::floor(p.y()), std::floor(p.z()));
  const auto ix = int64_t(f.x()), iy = int64_t(f.y()), iz = int64_t(f.z());
  const double tx = fade(p.x() - f.x()), ty = fade(p.y() - f.y()), tz = fade(p.z() - f.z());
  auto v = [&](int64_t a, int64_t b, int64_t c) { return 2.0 * unit(hashOf(seed, a, b, c)) - 1.0; };
  auto plane = [&](int64_t c) {
    return std::lerp(std::lerp(v(ix, iy, c), v(ix + 1, iy, c), tx),
                     std::lerp(v(ix, iy + 1, c), v(ix + 1, iy + 1, c), tx), ty);
  };
  return std::lerp(plane(iz), plane(iz + 1), tz);
}

// ---------------------------------------------------------------------------------------------
// Colour. Pigments and paper are sRGB in [0, 1]; pencil layers multiply (they are transparent).

using Rgb = Vec3;

Rgb rgb(int r, int g, int b) {
  return Rgb(r, g, b) / 255.0;
}

Vec3 toHsv(const Rgb& c) {
  const double mx = c.maxCoeff(), mn = c.minCoeff(), d = mx - mn;
  double h = 0.0;
  if (d > 1e-9) {
    if (mx == c.x())
      h = std::fmod((c.y() - c.z()) / d + 6.0, 6.0);
    else if (mx == c.y())
      h = (c.z() - c.x()) / d + 2.0;
    else
      h = (c.x() - c.y()) / d + 4.0;
  }
  return Vec3(h / 6.0, mx > 0 ? d / mx : 0.0, mx);
}

Rgb fromHsv(Vec3 hsv) {
  const double h = (hsv.x() - std::floor(hsv.x())) * 6.0, s = std::clamp(hsv.y(), 0.0, 1.0);
  const double v = std::clamp(hsv.z(), 0.0, 1.0);
  const double c = v * s, x = c * (1.0 - std::abs(std::fmod(h, 2.0) - 1.0)), m = v - c;
  const int sector = std::min(5, int(h));
  const std::array<Rgb, 6> table = {Rgb(c, x, 0), Rgb(x, c, 0), Rgb(0, c, x),
                                    Rgb(0, x, c), Rgb(x, 0, c), Rgb(c, 0, x)};
  return table[sector] + Rgb::Constant(m);
}

// The pencils in the artist's box. One sheet's set differs a little from the next (Style).
struct Palette {
  Rgb back = rgb(30, 82, 92);           // dark blue-green
  Rgb upper = rgb(74, 128, 98);         // green where the back turns into the flank
  Rgb flank = rgb(236, 180, 52);        // golden yellow
  Rgb belly = rgb(247, 234, 200);       // cream
  Rgb band = rgb(62, 76, 44);           // dark olive bars
  Rgb fin = rgb(240, 128, 40);          // orange
  Rgb finTip = rgb(250, 178, 72);       // lighter toward the edge
  Rgb finRay = rgb(170, 70, 24);        // darker rays
  Rgb gill = rgb(222, 72, 38);          // red-orange
  Rgb iris = rgb(238, 196, 64);         // gold ring round the pupil
  Rgb pupil = rgb(14, 14, 18);          // black
  Rgb lips = rgb(160, 64, 44);          // mouth
  Rgb head = rgb(206, 170, 70);         // olive-gold cheek
  Rgb shadow = rgb(104, 96, 150);       // cool tint the artist shades dark colours with
  Rgb warmShadow = rgb(178, 140, 112);  // and light ones (sepia: grey on cream reads as dirt)
  Rgb ink = rgb(34, 28, 32);            // fineliner
  Rgb paper = rgb(244, 237, 222);       // warm off-white

  Palette varied(double hueShift, double satScale, double valueScale) const {
    Palette p = *this;
    for (Rgb* c : {&p.back, &p.upper, &p.flank, &p.belly, &p.band, &p.fin, &p.finTip, &p.finRay,
                   &p.gill, &p.iris, &p.lips, &p.head, &p.shadow, &p.warmShadow}) {
      Vec3 hsv = toHsv(*c);
      hsv.x() += hueShift;
      hsv.y() *= satScale;
      hsv.z() *= valueScale;
      *c = fromHsv(hsv);
    }
    return p;
  }
};

// ---------------------------------------------------------------------------------------------
// The fish's geometry, as examples/make_fish.py builds it: body rings along x (nose at +x),
// a caudal fin behind x = -1.57, dorsal, anal and two pectoral fins, an eye on each side.

struct Station {
  double x, h, w, yc;  // half height, half width, centre height
};

// make_fish.py's NOSE ring and STATIONS, nose first.
constexpr std::array<Station, 16> kStations = {{
    {1.93, 0.200, 0.130, -0.03},
    {1.80, 0.300, 0.210, -0.02},
    {1.62, 0.420, 0.270, 0.00},
    {1.50, 0.490, 0.300, 0.01},
    {1.38, 0.550, 0.325, 0.02},
    {1.15, 0.630, 0.350, 0.03},
    {0.85, 0.700, 0.370, 0.03},
    {0.50, 0.750, 0.380, 0.03},
    {0.15, 0.750, 0.370, 0.02},
    {-0.20, 0.700, 0.340, 0.01},
    {-0.55, 0.600, 0.290, 0.00},
    {-0.85, 0.480, 0.220, 0.00},
    {-1.10, 0.370, 0.155, 0.00},
    {-1.30, 0.290, 0.110, 0.00},
    {-1.45, 0.245, 0.080, 0.00},
    {-1.57, 0.225, 0.065, 0.00},
}};

Station stationAt(double x) {
  if (x >= kStations.front().x) return kStations.front();
  if (x <= kStations.back().x) return kStations.back();
  size_t i = 1;
  while (kStations[i].x > x) ++i;
  const Station &a = kStations[i - 1], &b = kStations[i];
  const double t = (x - a.x) / (b.x - a.x);
  return {x, std::lerp(a.h, b.h, t), std::lerp(a.w, b.w, t), std::lerp(a.yc, b.yc, t)};
}

// Where a point lies relative to the body's elliptical cross-section at its x: s is the height
// (-1 belly, +1 back), r the sideways offset (+-1 the flanks), angle the way round from the top.
struct BodyCoords {
  double s, r, angle;
};

BodyCoords bodyCoords(const Vec3& p) {
  const Station st = stationAt(p.x());
  const double s = (p.y() - st.yc) / st.h, r = p.z() / st.w;
  return {s, r, std::atan2(std::abs(r), s)};
}

struct Eye {
  Vec3 centre;  // on the limit surface
  double side;  // +1 on the +z flank, -1 on -z
};

// The eyes are the only vertices whose faces are all triangles, six of them (make_fish.py pokes
// each eye patch into a fan); their limit points are the eyes' centres.
std::vector<Eye> findEyes(const aspect::mesh::ControlMesh& mesh,
                          const aspect::subd::LimitSurface& surface) {
  std::vector<Eye> eyes;
  for (int v = 0; v < mesh.vertexCount(); ++v) {
    if (mesh.valence(v) != 6) continue;
    bool fan = true;
    for (int h : mesh.vertexRing(v)) fan = fan && mesh.faceSize(mesh.halfedgeFace(h)) == 3;
    if (!fan) continue;
    const int h = mesh.vertexRing(v)[0], f = mesh.halfedgeFace(h);
    // Sub-face j of an n-gon has (0, 0) at corner j.
    const Vec3 c = surface.position({mesh.firstPtexFace(f) + mesh.halfedgeCorner(h), 0.0, 0.0});
    eyes.push_back({c, c.z() > 0 ? 1.0 : -1.0});
  }
  return eyes;
}

// ---------------------------------------------------------------------------------------------
// The design: what colour the fish is at a surface point. Regions also get an id, so the
// drawing can ink the boundaries between them (fin roots, the eye).

enum class Region : uint8_t { Body, Fin, Eye };

struct Marking {
  Rgb colour;
  Region region = Region::Body;
  double pressure = 1.0;  // how hard the colour is laid down (black pupil: hard)
  double shade = 1.0;     // 0 where the artist leaves the highlight unshaded
  double ink = 0.0;       // pen lines drawn on the design itself (the gill cover's edge)
};

// Tail, dorsal, anal and pectoral fins as weights in [0, 1] that blend into the body.
double finWeight(const Vec3& p, const BodyCoords& b) {
  // The caudal fin's root bows back a little in the middle.
  const double tail = smoothstep(-1.60, -1.72, p.x() + 0.06 * std::max(0.0, 1.0 - b.s * b.s));
  const double dorsal =
      smoothstep(0.98, 1.10, b.s) * smoothstep(-1.0, -0.8, p.x()) * smoothstep(1.05, 0.9, p.x());
  const double anal = smoothstep(-0.98, -1.10, b.s) * smoothstep(-1.6, -1.45, p.x()) *
                      smoothstep(-0.6, -0.75, p.x());
  const double pectoral = smoothstep(1.06, 1.22, std::abs(b.r)) * smoothstep(0.5, 0.2, b.s) *
                          smoothstep(-0.3, 0.0, p.x()) * smoothstep(1.3, 1.1, p.x());
  return std::max({tail, dorsal, anal, pectoral});
}

// Fin rays: stripes across each fin, running from its root to its edge.
double finRays(const Vec3& p, const BodyCoords& b) {
  double phase;
  if (p.x() < -1.55) {  // caudal: rays fan out from the peduncle
    phase = std::atan2(p.y(), -(p.x() + 1.35)) / 0.075;
  } else if (b.s > 0.9) {  // dorsal: rays lean back
    phase = (p.x() + 0.55 * p.y()) / 0.085;
  } else if (b.s < -0.9) {  // anal: rays lean back and down
    phase = (p.x() - 0.6 * p.y()) / 0.07;
  } else {  // pectoral: fan from the root behind the gill
    phase = std::atan2(std::abs(p.z()) - 0.2, 1.15 - p.x()) / 0.09;
  }
  const double f = phase - std::floor(phase);
  return smoothstep(0.22, 0.05, std::abs(f - 0.5));
}

// Overlapping scales: brick rows of "C"s open toward the head, the free edge of each scale.
double scaleArcs(const Vec3& p, const BodyCoords& b) {
  constexpr double kCell = 0.1, kRadius = 0.6;
  const double u = (1.25 - p.x()) / kCell, v = b.angle * 0.56 / kCell;
  double line = 0.0;
  for (int dv = -1; dv <= 1; ++dv) {
    const double row = std::floor(v) + dv;
    const double shift = std::fmod(std::abs(row), 2.0) * 0.5;
    for (int du = -1; du <= 0; ++du) {
      const double col = std::floor(u - shift) + du;
      const Vec2 d(u - (col + shift), v - (row + 0.5));
      const double dist = d.norm();
      // Only the arc within 60 degrees of the tailward direction shows; the rest lies under
      // the neighbouring scales. An artist leaves out a scale here and there.
      const double open = smoothstep(0.45, 0.6, d.x() / std::max(dist, 1e-9));
      const double keep = unit(hashOf(77, int64_t(col), int64_t(row))) < 0.82 ? 1.0 : 0.0;
      line = std::max(line, keep * open * smoothstep(0.08, 0.02, std::abs(dist - kRadius)));
    }
  }
  return line;
}

Marking markingAt(const Vec3& p, const std::vector<Eye>& eyes, const Palette& pal) {
  const BodyCoords b = bodyCoords(p);
  const double wobble = 0.07 * noise3(p * 5.0, 11) + 0.03 * noise3(p * 13.0, 12);
  const double s = b.s + wobble;

  // Body: back, flank and belly by height.
  Rgb c = pal.belly;
  c = (c * (1 - smoothstep(-0.62, -0.3, s)) + pal.flank * smoothstep(-0.62, -0.3, s)).eval();
  c = (c * (1 - smoothstep(0.18, 0.42, s)) + pal.upper * smoothstep(0.18, 0.42, s)).eval();
  c = (c * (1 - smoothstep(0.42, 0.66, s)) + pal.back * smoothstep(0.42, 0.66, s)).eval();

  // Five dark bars on the flanks, wavy, fading out above the belly.
  constexpr std::array<double, 5> kBars = {0.78, 0.32, -0.14, -0.58, -1.00};
  double bar = 0.0;
  for (size_t i = 0; i < kBars.size(); ++i) {
    const double xb = kBars[i] + 0.035 * std::sin(3.0 * b.s + double(i)) + 0.02 * wobble;
    const double halfWidth = 0.085 - 0.008 * double(i);
    bar = std::max(bar, smoothstep(halfWidth, halfWidth - 0.03, std::abs(p.x() - xb)));
  }
  bar *= smoothstep(-0.45, -0.15, s) * 0.8;
  c = c * (1 - bar) + pal.band * bar;

  // Gill cover: the head in front of a crescent that bows toward the tail.
  const double gillX = 1.42 - 0.2 * std::pow(std::max(0.0, 1.0 - b.s * b.s), 0.7);
  const bool head = p.x() > gillX && b.s > -1.1;
  Region region = Region::Body;
  double shade = 1.0;
  if (head) {
    const double cheek = 0.55 * smoothstep(0.5, -0.2, s) * smoothstep(-0.9, -0.5, s);
    c = c * (1 - cheek) + pal.head * cheek;
  }
  // The red-orange gill line behind the cover's edge.
  const double gill = smoothstep(0.045, 0.02, std::abs(p.x() - gillX + 0.03)) *
                      smoothstep(-0.95, -0.7, b.s) * smoothstep(0.8, 0.55, b.s);
  const double fin = finWeight(p, b);
  const double gillRed = 0.85 * gill * (1 - fin);
  c = c * (1 - gillRed) + pal.gill * gillRed;
  // The cover's edge in ink, fading out before it reaches the back and the throat.
  const double coverEdge = smoothstep(0.012, 0.004, std::abs(p.x() - gillX)) *
                           smoothstep(-0.95, -0.7, b.s) * smoothstep(0.85, 0.6, b.s) * (1 - fin);

  // Scales behind the gill, thinning toward the belly and the dark back.
  if (!head) {
    const double fadeOut = smoothstep(-0.7, -0.35, b.s) * smoothstep(0.9, 0.55, b.s) *
                           smoothstep(-1.58, -1.45, p.x()) *
                           smoothstep(gillX - 0.02, gillX - 0.12, p.x());
    const double arcs = 0.5 * fadeOut * scaleArcs(p, b);
    c = c * (1 - arcs) + (c.cwiseProduct(pal.band) * 0.9) * arcs;
  }

  // Mouth: a short dark line across the tip of the nose.
  const double mouth = smoothstep(1.82, 1.88, p.x()) * smoothstep(0.10, 0.03, std::abs(b.s + 0.28));
  c = c * (1 - 0.8 * mouth) + pal.lips * (0.8 * mouth);

  // Fins, orange with darker rays, lighter toward their edges.
  if (fin > 0.0) {
    const double edge = smoothstep(0.3, 0.9, std::max(0.0, 0.6 * noise3(p * 3.0, 13) + 0.5));
    Rgb f = pal.fin * (1 - 0.5 * edge) + pal.finTip * (0.5 * edge);
    const double rays = 0.85 * finRays(p, b);
    f = f * (1 - rays) + pal.finRay * rays;
    c = c * (1 - fin) + f * fin;
    if (fin > 0.5) region = Region::Fin;
    shade = 1 - 0.3 * fin;  // thin fins let light through: less shading
  }

  Marking m{.colour = c, .region = region, .shade = shade, .ink = coverEdge};
  // Eyes: black pupil in a gold ring, with a white highlight up and forward.
  for (const Eye& e : eyes) {
    if (p.z() * e.side <= 0) continue;
    const double d = (p - e.centre).norm();
    if (d > 0.085) continue;
    m.region = Region::Eye;
    m.colour = d < 0.052 ? pal.pupil : pal.iris;
    m.pressure = d < 0.052 ? 1.6 : 1.1;
    const Vec2 toHighlight(p.x() - e.centre.x() - 0.016, p.y() - e.centre.y() - 0.02);
    if (toHighlight.norm() < 0.015) {
      m.colour = Rgb::Ones();
      m.shade = 0.0;
    }
  }
  return m;
}

// ---------------------------------------------------------------------------------------------
// The views. "left" and "right" are the fish's own: facing +x with +y up, its right flank faces
// +z. "-up" views look up at the flank from 40 degrees below, "-down" views down from above.

constexpr double kDistance = 6.5;  // eye to the fish's centre, the same for every view
constexpr double kFill = 0.75;     // fraction of the frame the fish spans (its larger extent)
constexpr double kTilt = 40.0 * kPi / 180.0;

struct ViewSpec {
  std::string name;
  Vec3 direction;  // from the fish's centre to the eye
  Vec3 up;
};

std::vector<ViewSpec> importedViews() {
  const double c = std::cos(kTilt), s = std::sin(kTilt);
  const Vec3 yUp = Vec3::UnitY();
  return {
      // From above, the fish's left flank at the top of the picture: the nose points right,
      // as in the right views.
      {"top", Vec3::UnitY(), -Vec3::UnitZ()}, {"front", Vec3::UnitX(), yUp},  // the face, both eyes
      {"back", -Vec3::UnitX(), yUp},       // the tail edge-on in front of the body
      {"left", -Vec3::UnitZ(), yUp},       // nose to the left
      {"right", Vec3::UnitZ(), yUp},       // nose to the right
      {"left-up", Vec3(0, -s, -c), yUp},   // from below the left flank
      {"left-down", Vec3(0, s, -c), yUp},  // from above the left flank
      {"right-up", Vec3(0, -s, c), yUp},      {"right-down", Vec3(0, s, c), yUp},
  };
}

// In-between cameras: halfway in direction between two neighbouring imported views.
constexpr std::array<std::array<const char*, 2>, 6> kBetween = {{
    {"right", "right-up"},
    {"right", "front"},
    {"top", "right-down"},
    {"back", "left"},
    {"left-up", "left"},
    {"front", "top"},
}};

// The vertical field of view at which the fish's larger extent fills kFill of the frame.
double framingFovDegrees(const aspect::raycast::Tessellation& tess, const Vec3& eye,
                         const Vec3& target, const Vec3& up) {
  const Vec3 f = (target - eye).normalized(), right = f.cross(up).normalized();
  const Vec3 down = f.cross(right);
  const double aspect = double(kWidth) / kHeight;
  double tanHalf = 0.0;
  for (int i = 0; i < tess.vertexCount(); ++i) {
    const Vec3 v(tess.vertices()[3 * i], tess.vertices()[3 * i + 1], tess.vertices()[3 * i + 2]);
    const Vec3 d = v - eye;
    const double z = d.dot(f);
    tanHalf = std::max({tanHalf, std::abs(d.dot(down)) / z / kFill,
                        std::abs(d.dot(right)) / z / (kFill * aspect)});
  }
  return std::ceil(2.0 * std::atan(tanHalf) * 180.0 / kPi * 10.0) / 10.0;
}

double rounded(double v, double step) {
  return std::round(v / step) * step;
}

int writeCameras(const aspect::raycast::Tessellation& tess, const fs::path& dir) {
  const Vec3 centre = tess.bounds().center();
  const std::vector<ViewSpec> views = importedViews();
  std::vector<std::pair<fs::path, ViewSpec>> out;
  for (const ViewSpec& v : views) out.push_back({dir / (v.name + ".camera.json"), v});
  for (const auto& pair : kBetween) {
    // Named, not structured bindings: clang 14 cannot capture those in a lambda.
    const char *a = pair[0], *b = pair[1];
    const auto& va =
        *std::find_if(views.begin(), views.end(), [&](auto& v) { return v.name == a; });
    const auto& vb =
        *std::find_if(views.begin(), views.end(), [&](auto& v) { return v.name == b; });
    // The top view's roll is its own; a view halfway to it keeps the side view's y-up.
    const Vec3 up = va.name == "top" ? vb.up : va.up;
    const ViewSpec mid{va.name + "_" + vb.name, (va.direction + vb.direction).normalized(), up};
    out.push_back({dir / "between" / (mid.name + ".camera.json"), mid});
  }
  fs::create_directories(dir / "between");
  for (const auto& [path, v] : out) {
    Vec3 eye = centre + kDistance * v.direction;
    for (int k = 0; k < 3; ++k) eye[k] = rounded(eye[k], 1e-4);
    Vec3 target;
    for (int k = 0; k < 3; ++k) target[k] = rounded(centre[k], 1e-4);
    const double fov = framingFovDegrees(tess, eye, target, v.up);
    // Written by hand rather than by nlohmann::json, whose shortest round-trip output turns
    // 0.1614 into 0.16140000000000002.
    auto vec = [](const Vec3& a) {
      char buf[96];
      std::snprintf(buf, sizeof buf, "[%.4f, %.4f, %.4f]", a.x() + 0.0, a.y() + 0.0, a.z() + 0.0);
      return std::string(buf);
    };
    std::ofstream(path) << "{\"width\": " << kWidth << ", \"height\": " << kHeight
                        << ", \"eye\": " << vec(eye) << ", \"target\": " << vec(target)
                        << ", \"up\": " << vec(v.up) << ", \"fov_y_deg\": " << fov << "}\n";
    auto check = aspect::camera::Camera::load(path);
    if (!check) {
      std::fprintf(stderr, "%s\n", check.error().message.c_str());
      return 1;
    }
    std::printf("%s: fov_y %.1f deg\n", path.string().c_str(), fov);
  }
  return 0;
}

// ---------------------------------------------------------------------------------------------
// Drawing one sheet.

// What the artist does differently on each sheet.
struct Style {
  uint64_t seed;
  double hatchAngle, crossAngle, fillAngle;  // radians, in the picture
  Palette palette;
  Vec2 vignetteCentre;
  double vignette, paperTint;
  Vec2 grain;  // the direction of the paper's fibres
};

Style styleFor(const std::string& view) {
  Style st;
  st.seed = seedOf(view);
  auto r = [&](int k) { return unit(hashOf(st.seed, 1000 + k)); };
  // A right-handed artist hatches from lower left to upper right, give or take.
  st.hatchAngle = (48.0 + 24.0 * (r(0) - 0.5)) * kPi / 180.0;
  st.crossAngle = st.hatchAngle + (78.0 + 16.0 * (r(1) - 0.5)) * kPi / 180.0;
  st.fillAngle = st.hatchAngle + (14.0 * (r(2) - 0.5)) * kPi / 180.0;
  st.palette = Palette{}.varied(0.035 * (r(3) - 0.5), 0.92 + 0.14 * r(4), 0.96 + 0.06 * r(5));
  st.vignetteCentre = Vec2(0.5 + 0.16 * (r(6) - 0.5), 0.5 + 0.16 * (r(7) - 0.5));
  st.vignette = 0.07 + 0.04 * r(8);
  st.paperTint = r(9) - 0.5;
  const double grain = (r(10) - 0.5) * 40.0 * kPi / 180.0;
  st.grain = Vec2(std::cos(grain), std::sin(grain));
  return st;
}

struct GPixel {
  bool hit = false;
  Vec3 position = Vec3::Zero(), normal = Vec3::Zero();
  double depth = 0.0;  // along the optical axis
};

struct GBuffer {
  int width = 0, height = 0;
  std::vector<GPixel> pixels;
  const GPixel& at(int x, int y) const { return pixels[size_t(y) * width + x]; }
  bool hit(int x, int y) const {
    return x >= 0 && y >= 0 && x < width && y < height && at(x, y).hit;
  }
};

GBuffer castGBuffer(const aspect::raycast::RayScene& scene,
                    const aspect::subd::LimitSurface& surface, const aspect::camera::Camera& cam) {
  GBuffer g{cam.width(), cam.height(), std::vector<GPixel>(size_t(cam.width()) * cam.height())};
  const Vec3 forward = cam.forward();
  (void)scene.castImage(cam, [&](const aspect::raycast::TileHits& tile) {
    for (int y = tile.rect.y0; y < tile.rect.y1; ++y)
      for (int x = tile.rect.x0; x < tile.rect.x1; ++x) {
        const auto& hit =
            tile.hits[size_t(y - tile.rect.y0) * tile.rect.width() + (x - tile.rect.x0)];
        if (!hit) continue;
        GPixel& px = g.pixels[size_t(y) * g.width + x];
        px.hit = true;
        px.position = hit->position;
        px.normal = surface.evaluate(hit->ptex).normal();
        px.depth = (hit->position - cam.position()).dot(forward);
      }
    return true;
  });
  return g;
}

// Pencil strokes across the picture: parallel lines `spacing` apart, broken into strokes of
// varying length and pressure, each a little wavy. Returns coverage in [0, 1] at pixel p;
// `density` in [0, 1] is the share of strokes drawn (darker tone: more of them).
double strokes(const Vec2& p, double angle, double spacing, double length, double density,
               uint64_t seed) {
  const Vec2 along(std::cos(angle), -std::sin(angle)), across(std::sin(angle), std::cos(angle));
  const double a = p.dot(along);
  double b = p.dot(across) / spacing;
  b += 0.18 * noise2(a / 37.0, b * 0.13, seed);  // the hand drifts
  const double line = std::floor(b);
  const double offset = unit(hashOf(seed, int64_t(line), 1)) * length;
  const double sa = (a + offset) / length, stroke = std::floor(sa), fa = sa - stroke;
  const uint64_t h = hashOf(seed, int64_t(line), int64_t(stroke), 2);
  if (unit(h) >= density) return 0.0;
  const double centre = 0.5 + 0.4 * (unit(splitmix(h)) - 0.5);
  const double pressure = 0.55 + 0.45 * unit(splitmix(h + 1));
  // Strokes start firm and lift off, with a gap before the next.
  const double taper = smoothstep(0.0, 0.06, fa) * smoothstep(0.92, 0.7, fa);
  // A pencil line is about 1.5 drawing pixels wide whatever the spacing.
  const double halfWidth = 0.75 * kSuper;
  const double profile =
      smoothstep(halfWidth, 0.35 * halfWidth, std::abs(b - line - centre) * spacing);
  return pressure * taper * profile;
}

// A hand does not keep one angle: two sets of strokes a few degrees apart, each with half of
// the lines, break up the ruled look of a single set.
double hatching(const Vec2& p, double angle, double spacing, double length, double density,
                uint64_t seed) {
  constexpr double kSpread = 4.0 * kPi / 180.0;
  return std::min(
      1.0, strokes(p, angle - kSpread, 2.0 * spacing, length, density, seed) +
               strokes(p, angle + kSpread, 2.0 * spacing, length * 0.8, density, splitmix(seed)));
}

struct Sheet {
  int width, height;
  std::vector<Rgb> colour;
};

Rgb paperAt(const Vec2& p, int width, int height, const Style& st) {
  const Palette& pal = st.palette;
  Rgb c = pal.paper + Rgb(0.006, 0.002, -0.008) * st.paperTint;
  // Mottled tone and a few fibres, stretched along the sheet's grain direction.
  double tone = 0.012 * noise2(p.x() / 140.0, p.y() / 140.0, st.seed + 1) +
                0.006 * noise2(p.x() / 18.0, p.y() / 18.0, st.seed + 2);
  const Vec2 g(p.dot(st.grain), p.dot(Vec2(-st.grain.y(), st.grain.x())));
  tone -= 0.02 * smoothstep(0.55, 0.85, noise2(g.x() / 24.0, g.y() / 2.4, st.seed + 3));
  tone += 0.012 * smoothstep(0.6, 0.9, noise2(g.x() / 9.0, g.y() / 3.0, st.seed + 4));
  // The scanner: darker toward the corners, around a centre that is a little off.
  const Vec2 q(p.x() / width - st.vignetteCentre.x(),
               (p.y() / height - st.vignetteCentre.y()) * 0.8);
  const double scan = 1.0 - st.vignette * std::min(1.0, 2.2 * q.squaredNorm());
  return (c * (1.0 + tone) * scan).cwiseMax(0.0).cwiseMin(1.0);
}

// Surface quantities per hit pixel, ready for the pencils.
struct Pigment {
  Rgb colour, shadow;
  double tone = 0.0, pressure = 1.0, ink = 0.0;
  Region region = Region::Body;
};

struct InkPoint {
  Vec2 at;
  double weight;  // 1 for silhouettes, less for inner lines
};

std::vector<InkPoint> findInkLines(const GBuffer& g, const std::vector<Pigment>& pig) {
  std::vector<InkPoint> points;
  auto depthJump = [&](int x, int y, int dx, int dy) {
    // The second difference of depth: a step in depth, not a steep slope.
    if (!g.hit(x - dx, y - dy) || !g.hit(x + dx, y + dy)) return 0.0;
    return std::abs(g.at(x - dx, y - dy).depth - 2.0 * g.at(x, y).depth +
                    g.at(x + dx, y + dy).depth);
  };
  for (int y = 0; y < g.height; ++y)
    for (int x = 0; x < g.width; ++x) {
      const bool h = g.hit(x, y);
      for (auto [dx, dy] : {std::pair{1, 0}, std::pair{0, 1}}) {
        const int nx = x + dx, ny = y + dy;
        if (nx >= g.width || ny >= g.height) continue;
        const bool hn = g.hit(nx, ny);
        const Vec2 mid(x + 0.5 + 0.5 * dx, y + 0.5 + 0.5 * dy);
        if (h != hn) {
          points.push_back({mid, 1.0});
          continue;
        }
        if (!h) continue;
        const GPixel &a = g.at(x, y), &b = g.at(nx, ny);
        const double step = std::abs(a.depth - b.depth);
        if (step > 0.05 && depthJump(x, y, dx, dy) > 0.04) {
          points.push_back({mid, 0.9});
        } else if (a.normal.dot(b.normal) < std::cos(45.0 * kPi / 180.0)) {
          points.push_back({mid, 0.75});
        } else {
          const Pigment &pa = pig[size_t(y) * g.width + x], &pb = pig[size_t(ny) * g.width + nx];
          if (pa.region != pb.region) {
            points.push_back({mid, 0.6});  // inner design lines are finer
          }
        }
      }
    }
  return points;
}

// Ink lines of slightly varying weight that wander a little off the edges they trace.
std::vector<float> drawInk(const std::vector<InkPoint>& points, int width, int height,
                           const Style& st) {
  std::vector<float> ink(size_t(width) * height, 0.0f);
  const double base = 1.9 * kSuper / 2.0;  // half width in drawing pixels
  for (const InkPoint& ip : points) {
    const Vec2& q = ip.at;
    const Vec2 wander(noise2(q.x() / 70.0, q.y() / 70.0, st.seed + 21),
                      noise2(q.x() / 70.0, q.y() / 70.0, st.seed + 22));
    const Vec2 c = q + 1.3 * kSuper / 2.0 * wander;
    const double radius = base * (0.2 + 0.8 * ip.weight) *
                          (0.8 + 0.35 * noise2(q.x() / 45.0, q.y() / 45.0, st.seed + 23));
    const double pressure =
        std::clamp(0.86 + 0.2 * noise2(q.x() / 28.0, q.y() / 28.0, st.seed + 24), 0.0, 1.0) *
        (0.75 + 0.25 * ip.weight);
    const int x0 = std::max(0, int(std::floor(c.x() - radius - 1))),
              x1 = std::min(width - 1, int(std::ceil(c.x() + radius + 1)));
    const int y0 = std::max(0, int(std::floor(c.y() - radius - 1))),
              y1 = std::min(height - 1, int(std::ceil(c.y() + radius + 1)));
    for (int y = y0; y <= y1; ++y)
      for (int x = x0; x <= x1; ++x) {
        const double d = Vec2(x + 0.5 - c.x(), y + 0.5 - c.y()).norm();
        const auto cover = float(pressure * std::clamp(radius - d + 0.5, 0.0, 1.0));
        float& o = ink[size_t(y) * width + x];
        o = std::max(o, cover);
      }
  }
  return ink;
}

aspect::io::ImageRGBA drawSheet(const aspect::raycast::RayScene& scene,
                                const aspect::subd::LimitSurface& surface,
                                const std::vector<Eye>& eyes, const aspect::camera::Camera& camera,
                                const std::string& view) {
  const Style st = styleFor(view);
  const Palette& pal = st.palette;
  const aspect::camera::Camera cam =
      camera.resized(camera.width() * kSuper, camera.height() * kSuper);
  const GBuffer g = castGBuffer(scene, surface, cam);
  const int W = g.width, H = g.height;

  // The artist's light: from above, a little toward the viewer and from the sheet's left.
  const Eigen::Matrix3d worldFromCam = cam.worldFromCamera().linear();
  const Vec3 screenLeft = -worldFromCam.col(0), toViewer = -cam.forward();
  const Vec3 light = (1.0 * Vec3::UnitY() + 0.7 * toViewer + 0.35 * screenLeft).normalized();

  std::vector<Pigment> pig(size_t(W) * H);
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < W; ++x) {
      const GPixel& px = g.at(x, y);
      if (!px.hit) continue;
      const Marking m = markingAt(px.position, eyes, pal);
      const Vec3 toEye = -cam.ray(x + 0.5, y + 0.5).direction;
      const double ndv = std::clamp(px.normal.dot(toEye), 0.0, 1.0);
      const double ndl = px.normal.dot(light);
      // Darker where the surface turns away from the light and from the viewer, and below.
      double tone = 0.5 * std::pow(std::clamp(1.0 - ndl, 0.0, 1.0), 1.4) +
                    0.4 * std::pow(1.0 - ndv, 2.2) + 0.12 * smoothstep(-0.1, -0.8, px.normal.y());
      tone = std::clamp(tone * m.shade, 0.0, 1.0);
      Pigment& pg = pig[size_t(y) * W + x];
      pg.colour = m.colour;
      const double pale = smoothstep(0.55, 0.9, m.colour.mean());
      const Rgb tint = pal.shadow * (1 - pale) + pal.warmShadow * pale;
      const double strength = 0.8 - 0.25 * pale;
      pg.shadow = m.colour.cwiseProduct(Rgb::Ones() * (1 - strength) + tint * strength);
      pg.tone = tone;
      pg.pressure = m.pressure;
      pg.region = m.region;
      pg.ink = m.ink;
    }

  const std::vector<float> ink = drawInk(findInkLines(g, pig), W, H, st);

  Sheet sheet{W, H, std::vector<Rgb>(size_t(W) * H)};
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < W; ++x) {
      const Vec2 p(x + 0.5, y + 0.5);
      Rgb c = paperAt(p, W, H, st);
      // Paper tooth: the pencil skips the valleys of the grain.
      const double tooth = 0.5 + 0.35 * noise2(p.x() / 2.4, p.y() / 2.4, st.seed + 5) +
                           0.15 * noise2(p.x() / 7.0, p.y() / 7.0, st.seed + 6);
      if (g.at(x, y).hit) {
        // Colour strays a pixel or two: it is taken from a little way off, and where that is
        // off the fish, this bit of the fish stays bare paper.
        const double reach =
            (3.0 + 8.0 * smoothstep(0.25, 0.75, noise2(p.x() / 90.0, p.y() / 90.0, st.seed + 7))) *
            kSuper / 2.0;
        const int sx =
            int(std::floor(p.x() + reach * noise2(p.x() / 40.0, p.y() / 40.0, st.seed + 8)));
        const int sy =
            int(std::floor(p.y() + reach * noise2(p.x() / 40.0, p.y() / 40.0, st.seed + 9)));
        if (g.hit(sx, sy)) {
          const Pigment& pg = pig[size_t(sy) * W + sx];
          const double fill = 0.55 + 0.42 * strokes(p, st.fillAngle, 2.6 * kSuper, 60.0 * kSuper,
                                                    0.9, st.seed + 10);
          const double cover = std::clamp(
              fill * pg.pressure * smoothstep(-0.1, 0.35, tooth + 0.25 * (pg.pressure - 1.0)), 0.0,
              1.0);
          c = c.cwiseProduct(Rgb::Ones() * (1 - cover) + pg.colour * cover);
          // Shading: hatching, then cross-hatching where it gets darker.
          const double hatch = hatching(p, st.hatchAngle, 2.2 * kSuper, 34.0 * kSuper,
                                        smoothstep(0.18, 0.55, pg.tone), st.seed + 11) +
                               hatching(p, st.crossAngle, 2.4 * kSuper, 26.0 * kSuper,
                                        smoothstep(0.5, 0.85, pg.tone), st.seed + 12);
          const double dark =
              std::clamp(0.65 * hatch * smoothstep(-0.1, 0.4, tooth), 0.0, 1.0) + 0.2 * pg.tone;
          c = c.cwiseProduct(Rgb::Ones() * (1 - dark) + pg.shadow * dark);
        }
      }
      const double pen = std::max(double(ink[size_t(y) * W + x]), 0.8 * pig[size_t(y) * W + x].ink);
      const double k = pen * (0.85 + 0.15 * smoothstep(0.0, 0.6, tooth));
      c = c * (1 - k) + pal.ink * k;
      sheet.colour[size_t(y) * W + x] = c;
    }

  // Scan at the final size.
  aspect::io::ImageRGBA image(camera.width(), camera.height());
  for (int y = 0; y < image.height; ++y)
    for (int x = 0; x < image.width; ++x) {
      Rgb sum = Rgb::Zero();
      for (int j = 0; j < kSuper; ++j)
        for (int i = 0; i < kSuper; ++i)
          sum += sheet.colour[size_t(y * kSuper + j) * W + (x * kSuper + i)];
      sum /= double(kSuper * kSuper);
      float* out = image.at(x, y);
      for (int k = 0; k < 3; ++k)
        out[k] = aspect::io::srgbToLinear(float(std::clamp(sum[k], 0.0, 1.0)));
      out[3] = 1.0f;  // a scan has no alpha
    }
  return image;
}

int usage() {
  std::fprintf(stderr,
               "usage: make_fish_drawings MESH DIR            draws DIR/<view>.png\n"
               "       make_fish_drawings --cameras MESH DIR  writes DIR's cameras\n");
  return 2;
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<std::string> args(argv + 1, argv + argc);
  const bool cameras = !args.empty() && args[0] == "--cameras";
  if (cameras) args.erase(args.begin());
  if (args.size() != 2) return usage();
  const fs::path meshPath = args[0], dir = args[1];

  auto mesh = aspect::mesh::readObj(meshPath);
  if (!mesh) {
    std::fprintf(stderr, "%s\n", mesh.error().message.c_str());
    return 1;
  }
  auto surface = aspect::subd::LimitSurface::create(*mesh);
  if (!surface) {
    std::fprintf(stderr, "%s\n", surface.error().message.c_str());
    return 1;
  }
  aspect::raycast::Tessellation tess = aspect::raycast::Tessellation::build(*surface);
  if (cameras) return writeCameras(tess, dir);

  auto scene = aspect::raycast::RayScene::create(std::move(tess));
  if (!scene) {
    std::fprintf(stderr, "%s\n", scene.error().message.c_str());
    return 1;
  }
  const std::vector<Eye> eyes = findEyes(*mesh, *surface);
  if (eyes.size() != 2) {
    std::fprintf(stderr, "%s: expected the fish's two eyes (fans of six triangles), found %zu\n",
                 meshPath.string().c_str(), eyes.size());
    return 1;
  }
  for (const ViewSpec& v : importedViews()) {
    auto camera = aspect::camera::Camera::load(dir / (v.name + ".camera.json"));
    if (!camera) {
      std::fprintf(stderr, "%s\n", camera.error().message.c_str());
      return 1;
    }
    const aspect::io::ImageRGBA image = drawSheet(*scene, *surface, eyes, *camera, v.name);
    const fs::path out = dir / (v.name + ".png");
    if (auto status = aspect::io::writeImage(image, out); !status) {
      std::fprintf(stderr, "%s\n", status.error().message.c_str());
      return 1;
    }
    std::printf("%s\n", out.string().c_str());
  }
  return 0;
}
