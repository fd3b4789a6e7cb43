#include "aspect/raycast/tessellation.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_reduce.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <complex>
#include <limits>
#include <optional>
#include <string>
#include <utility>

#include "aspect/subd/corner_coordinates.h"
#include "aspect/util/check.h"
#include "aspect/util/log.h"
#include "aspect/util/memory.h"

namespace aspect::raycast {
namespace {

// Second-derivative samples per ptex face side for choosing the grid density.
constexpr int kCurvatureSamples = 4;
// Sampled second derivatives miss peaks between samples (and grow toward extraordinary
// vertices); the estimate is inflated by this factor.
constexpr double kCurvatureSafety = 1.5;
// The curvature bound's estimate of a face's segment count is divided by this before the
// measured error refines it (faceSegments).
constexpr double kGuessShrink = 2.0;
// Points evaluated per batch (bounds the memory of the LimitPoint buffer).
constexpr size_t kEvaluationBatch = 1 << 16;

// The largest |second derivative of S along a triangle edge direction| (per unit parameter
// squared) over the samples of one ptex face. The grid triangles' edges run along u, v and the
// two diagonals, and a linear interpolant over a triangle with edge vectors e_k deviates from a
// quadratic by at most max_k |e_k^T H e_k| / 6.
double curvatureBound(const subd::LimitSurface& surface, int ptex) {
  double bound = 0.0;
  for (int i = 0; i < kCurvatureSamples; ++i)
    for (int j = 0; j < kCurvatureSamples; ++j) {
      const subd::PtexCoord at{ptex, (i + 0.5) / kCurvatureSamples, (j + 0.5) / kCurvatureSamples};
      const subd::LimitPoint p = surface.evaluateSecondOrder(at);
      bound = std::max({bound, p.Duu.norm(), p.Dvv.norm(), (p.Duu + 2 * p.Duv + p.Dvv).norm(),
                        (p.Duu - 2 * p.Duv + p.Dvv).norm()});
    }
  return bound;
}

int evenUp(int n) {
  return n + (n & 1);
}
int evenDown(int n) {
  return n - (n & 1);
}

// Characteristic-map exponents (DESIGN.md section 3, subd/corner_coordinates.h) of the corners
// of every ptex face; p = q = 1 where the surface is regular, at boundary vertices with one or two
// faces (the surface is linear in the corner's (x, y) there) and at tagged vertices (the map's
// single angular scale does not linearise sectors of one or two faces between sharp edges).
struct Warp {
  float p = 1.0f, q = 1.0f;
  bool active() const { return p != 1.0f || q != 1.0f; }
  // Grid grading toward the corner (see gridPoint): 1 for none. `edgeUnits` is the length of
  // a ptex unit along the corner's mesh edges (1 on a quad, 1/2 on an n-gon sub-face).
  float grade = 1.0f;
  float edgeUnits = 1.0f;
};
using CornerWarps = std::vector<std::array<Warp, 4>>;

Warp warpOf(const subd::PolarMap& map) {
  return {static_cast<float>(map.p), static_cast<float>(map.q)};
}

// Vertices whose characteristic exponent is below this get a graded grid (gridPoint).
constexpr double kGradeBelowExponent = 0.6;
// The graded region: max-norm distance to the vertex along its mesh edges, in edge units (under
// half the edge, so the regions of a face's corners never meet). Grading exponent 2 / p: the
// cells next to the vertex shrink like the surface grows there (measured on the creased cube's
// cusp, p = 0.415: 1 / p leaves the ptex error at 3x the tolerance at 64 segments, 2 / p meets
// it).
constexpr double kGradeRadius = 0.45;

CornerWarps cornerWarps(const subd::LimitSurface& surface) {
  const mesh::ControlMesh& mesh = surface.mesh();
  const std::vector<subd::PolarMap> maps = subd::vertexPolarMaps(mesh);
  std::vector<unsigned char> tagged(mesh.vertexCount(), 0);
  for (const auto& c : mesh.creases()) tagged[c.v0] = tagged[c.v1] = 1;
  for (const auto& c : mesh.corners()) tagged[c.vertex] = 1;
  auto vertexWarp = [&](int v) -> Warp {
    Warp w;
    if (!tagged[v] && !(mesh.isBoundaryVertex(v) && mesh.valence(v) <= 2)) w = warpOf(maps[v]);
    // Where the surface grows much faster than linearly (a cusp at a sharp corner tag, r^0.415)
    // no uniform grid reaches the tolerance (measured error 0.018 at 64 segments on the creased
    // cube, 25x the tolerance): the grid is graded toward that vertex.
    if (maps[v].p < kGradeBelowExponent) w.grade = static_cast<float>(2.0 / maps[v].p);
    return w;
  };
  CornerWarps warps(mesh.ptexFaceCount());
  for (int f = 0; f < mesh.faceCount(); ++f) {
    if (mesh.isHole(f)) continue;
    const auto verts = mesh.faceVertices(f);
    const int first = mesh.firstPtexFace(f);
    if (verts.size() == 4) {
      for (int c = 0; c < 4; ++c) warps[first][c] = vertexWarp(verts[c]);
    } else {
      const Warp centre = warpOf(subd::facePolarMap(mesh, f));
      for (size_t j = 0; j < verts.size(); ++j) {
        const int ptex = first + static_cast<int>(j);
        warps[ptex][0] = vertexWarp(verts[j]);
        warps[ptex][2] = centre;
        for (Warp& w : warps[ptex]) w.edgeUnits = 0.5f;
      }
    }
  }
  return warps;
}

// Sets the triangle's warp if its centroid is within a quarter of the face (max norm) of a
// warped corner: that is where plain interpolation is worse than the tolerance predicts, and
// the warp costs a few transcendental functions per hit.
constexpr float kWarpRadius = 0.25f;

void assignWarp(const CornerWarps& warps, TriangleParam* t) {
  const float uc = (t->u[0] + t->u[1] + t->u[2]) / 3, vc = (t->v[0] + t->v[1] + t->v[2]) / 3;
  const int corner = uc < 0.5f ? (vc < 0.5f ? 0 : 3) : (vc < 0.5f ? 1 : 2);
  const float du = corner == 0 || corner == 3 ? uc : 1.0f - uc;
  const float dv = corner < 2 ? vc : 1.0f - vc;
  const Warp w = std::max(du, dv) < kWarpRadius ? warps[t->ptexFace][corner] : Warp{};
  t->warpCorner = w.active() ? static_cast<int8_t>(corner) : int8_t{-1};
  t->warpP = w.p;
  t->warpQ = w.q;
}

subd::PtexCoord interpolate(const TriangleParam& t, double b1, double b2) {
  const double w[3] = {1.0 - b1 - b2, b1, b2};
  double u = 0.0, v = 0.0;
  if (t.warpCorner < 0) {
    for (int k = 0; k < 3; ++k) {
      u += w[k] * t.u[k];
      v += w[k] * t.v[k];
    }
  } else {
    const double p = t.warpP, q = t.warpQ;
    std::complex<double> sum = 0.0;
    for (int k = 0; k < 3; ++k) {
      const Vec2 z = subd::ptexCornerLocal(t.warpCorner, t.u[k], t.v[k]);
      const double r = z.norm();
      if (r > 0.0) sum += w[k] * std::polar(std::pow(r, p), q * std::atan2(z.y(), z.x()));
    }
    const double r = std::pow(std::abs(sum), 1.0 / p);
    const double theta = std::clamp(r > 0.0 ? std::arg(sum) / q : 0.0, 0.0, kPi / 2);
    const Vec2 uv =
        subd::ptexFromCornerLocal(t.warpCorner, r * std::cos(theta), r * std::sin(theta));
    u = uv.x();
    v = uv.y();
  }
  return {t.ptexFace, std::clamp(u, 0.0, 1.0), std::clamp(v, 0.0, 1.0)};
}

// The ptex coordinate of grid point (a, b) of a G x G grid on a ptex face: uniform, except near
// a graded corner, where the max-norm distance m to the corner (in edge units, below
// kGradeRadius) is mapped to kGradeRadius (m / kGradeRadius)^grade along its ray from the
// corner. Along a mesh edge out of a graded vertex every face sharing the edge grades the edge
// parameter by the same function, so shared grid points stay shared (watertight).
Vec2 gridPoint(const CornerWarps& warps, int ptex, double u, double v) {
  for (int c = 0; c < 4; ++c) {
    const Warp& w = warps[ptex][c];
    if (w.grade == 1.0f) continue;
    const Vec2 z = subd::ptexCornerLocal(c, u, v) * double(w.edgeUnits);
    const double m = std::max(z.x(), z.y());
    if (!(m > 0.0 && m < kGradeRadius)) continue;
    // phi(t) = t^g (g - (g - 1) t): ~t^g at the corner, phi(1) = 1 and phi'(1) = 1, so the
    // grid spacing joins the uniform grid smoothly; increasing for t in [0, 1].
    const double t = m / kGradeRadius, g = w.grade;
    const double graded = kGradeRadius * std::pow(t, g) * (g - (g - 1.0) * t);
    const Vec2 local = z * (graded / m / double(w.edgeUnits));
    const Vec2 uv = subd::ptexFromCornerLocal(c, local.x(), local.y());
    u = uv.x();
    v = uv.y();
  }
  return {u, v};
}
Vec2 gridPoint(const CornerWarps& warps, int ptex, int a, int b, int G) {
  return gridPoint(warps, ptex, double(a) / G, double(b) / G);
}

// The two triangles of grid cell (a, b) of a G x G grid on a ptex face, split along the shorter
// diagonal (of p00-p11 and p10-p01), counter-clockwise in (u, v) so that their normals follow
// Du x Dv (outward). Corner order of `out[t].u/v` matches `corners[t]` (indices 0..3 for
// 00, 10, 11, 01).
void splitCell(int ptex, int a, int b, int G, bool alongMainDiagonal, const CornerWarps& warps,
               TriangleParam out[2], int corners[2][3]) {
  const Vec2 g[4] = {gridPoint(warps, ptex, a, b, G), gridPoint(warps, ptex, a + 1, b, G),
                     gridPoint(warps, ptex, a + 1, b + 1, G), gridPoint(warps, ptex, a, b + 1, G)};
  float cu[4], cv[4];
  for (int k = 0; k < 4; ++k) {
    cu[k] = static_cast<float>(g[k].x());
    cv[k] = static_cast<float>(g[k].y());
  }
  static constexpr int kMain[2][3] = {{0, 1, 2}, {0, 2, 3}};
  static constexpr int kOther[2][3] = {{0, 1, 3}, {1, 2, 3}};
  const auto& pick = alongMainDiagonal ? kMain : kOther;
  for (int t = 0; t < 2; ++t) {
    out[t].ptexFace = ptex;
    for (int k = 0; k < 3; ++k) {
      corners[t][k] = pick[t][k];
      out[t].u[k] = cu[pick[t][k]];
      out[t].v[k] = cv[pick[t][k]];
    }
    assignWarp(warps, &out[t]);
  }
}

// The largest distance, at a few points of the two triangles of grid cell (a, b), between the
// triangle and the limit surface at the interpolated ptex coordinate. The points are each
// triangle's edge midpoints and centroid: where the surface is locally quadratic the error (a
// quadratic vanishing at the corners) is exact along the edges at their midpoints and peaks near
// those or near the centroid (they reach about 94% of its maximum; the 0.8 target absorbs the
// rest). A denser spread (i/4 barycentrics, 12 points a triangle) measured the same counts at
// 2.3 times the cost.
double cellError(const subd::LimitSurface& surface, const CornerWarps& warps, int ptex, int a,
                 int b, int G) {
  Vec3 p[4];
  const int da[4] = {0, 1, 1, 0}, db[4] = {0, 0, 1, 1};
  for (int k = 0; k < 4; ++k) {
    const Vec2 uv = gridPoint(warps, ptex, a + da[k], b + db[k], G);
    p[k] = surface.position({ptex, uv.x(), uv.y()});
  }
  TriangleParam tris[2];
  int corners[2][3];
  splitCell(ptex, a, b, G, (p[0] - p[2]).squaredNorm() <= (p[1] - p[3]).squaredNorm(), warps, tris,
            corners);
  double worst = 0.0;
  constexpr double kThird = 1.0 / 3.0;
  constexpr double kAt[4][2] = {{0.5, 0.0}, {0.5, 0.5}, {0.0, 0.5}, {kThird, kThird}};  // b1, b2
  for (int t = 0; t < 2; ++t)
    for (const auto& [b1, b2] : kAt) {
      const double b0 = 1.0 - b1 - b2;
      const Vec3 flat = b0 * p[corners[t][0]] + b1 * p[corners[t][1]] + b2 * p[corners[t][2]];
      worst = std::max(worst, (flat - surface.position(interpolate(tris[t], b1, b2))).norm());
    }
  return worst;
}

// The measured error of a G x G grid on ptex face p, on a 5 x 5 spread of its cells that
// includes the corners (next to extraordinary vertices the surface is not C2 and a corner cell
// is the worst) and the rows along the sides (a boundary's row is often the worst elsewhere).
double faceError(const subd::LimitSurface& surface, const CornerWarps& warps, int p, int G) {
  constexpr int kSpread = 5;
  double worst = 0.0;
  int previous[2] = {-1, -1};
  for (int i = 0; i < kSpread; ++i) {
    const int a = (i * (G - 1) + (kSpread - 1) / 2) / (kSpread - 1);
    if (a == previous[0]) continue;
    previous[0] = a;
    previous[1] = -1;
    for (int j = 0; j < kSpread; ++j) {
      const int b = (j * (G - 1) + (kSpread - 1) / 2) / (kSpread - 1);
      if (b == previous[1]) continue;
      previous[1] = b;
      worst = std::max(worst, cellError(surface, warps, p, a, b, G));
    }
  }
  return worst;
}

// Segments per side of ptex face p so that its grid is within `tolerance`: a first guess from
// its second derivatives, then raised until its measured error is within the tolerance.
// `lo` and `hi` are per full mesh edge (even); an n-gon sub-face spans half of each of its two
// edges. Quads get an even count, so that the edge's midpoint is a grid point as on n-gons.
struct FaceNeed {
  int segments = 0;
  double error = 0.0;
};

FaceNeed faceSegments(const subd::LimitSurface& surface, const CornerWarps& warps, int p,
                      double tolerance, int lo, int hi) {
  const bool quad = surface.mesh().faceSize(surface.mesh().ptexFaceOf(p)) == 4;
  const int loSide = quad ? lo : lo / 2, hiSide = quad ? hi : hi / 2;
  auto legal = [&](double n) {
    const int G = n >= hiSide ? hiSide : std::max(loSide, static_cast<int>(std::ceil(n)));
    return quad ? std::min(hiSide, evenUp(G)) : G;
  };
  // Grid spacing h on the ptex face: error h^2 / 6 * c <= tolerance. The bound takes the
  // largest second derivative in every direction, parametric acceleration included, and
  // overestimates the count two to three times (measured on a triangulated torus, where every
  // vertex is extraordinary): start from half of it and let the measured error raise it.
  const double c = kCurvatureSafety * curvatureBound(surface, p);
  int G = legal(std::sqrt(c / (6.0 * tolerance)) / kGuessShrink);
  // The measured error is sampled, so aim a little below the tolerance.
  constexpr double kTarget = 0.8;
  double error = 0.0;
  for (int round = 0; round < 8; ++round) {
    error = faceError(surface, warps, p, G);
    if (error <= kTarget * tolerance || G == hiSide) break;
    // The error falls like h^2 where the surface is smooth and like h^(4/3) or slower next to
    // extraordinary vertices: the first step assumes the faster rate (it lands near the count
    // needed on most faces), later ones the slower.
    const double rate = round == 0 ? 0.5 : 0.75;
    const double grow = std::max(1.15, std::pow(error / (kTarget * tolerance), rate));
    G = legal(G * grow);
  }
  return {G, error};
}

// The segment counts of every ptex face's sides and interior. A mesh edge has one count (per
// full edge, even), the finest that either of its faces needs, and so has an n-gon's spoke;
// a face whose sides are finer than its own interior is stitched to them by a ring of
// triangles (Tessellation::build), so neighbouring faces share every edge vertex.
struct Rates {
  std::vector<int> face;   // per ptex face: segments per side of its interior grid
  std::vector<int> edge;   // per mesh edge: segments along the whole edge (even)
  std::vector<int> spoke;  // per n-gon half-edge h (faceOffset(f) + j): spoke j of face f
  int finest = 0;          // the largest edge count
};

Rates chooseRates(const subd::LimitSurface& surface, const CornerWarps& warps, double tolerance,
                  const TessellationOptions& options) {
  const mesh::ControlMesh& mesh = surface.mesh();
  const int lo = std::max(2, evenUp(options.minSegmentsPerEdge));
  const int hi = std::max(lo, evenDown(options.maxSegmentsPerEdge));
  Rates rates;
  rates.face.assign(mesh.ptexFaceCount(), 0);
  std::vector<double> errors(mesh.ptexFaceCount(), 0.0);
  tbb::parallel_for(tbb::blocked_range<int>(0, mesh.ptexFaceCount()),
                    [&](const tbb::blocked_range<int>& range) {
                      for (int p = range.begin(); p < range.end(); ++p) {
                        if (!surface.hasSurface(p)) continue;
                        const FaceNeed need = faceSegments(surface, warps, p, tolerance, lo, hi);
                        rates.face[p] = need.segments;
                        errors[p] = need.error;
                      }
                    });
  const double worst = *std::max_element(errors.begin(), errors.end());
  if (worst > tolerance)
    log(LogLevel::Warning, "tessellation: " + std::to_string(hi) +
                               " segments per edge leave an error of " + std::to_string(worst) +
                               " above the tolerance " + std::to_string(tolerance));
  rates.edge.assign(mesh.edgeCount(), 0);
  rates.spoke.assign(mesh.faceOffset(mesh.faceCount() - 1) + mesh.faceSize(mesh.faceCount() - 1),
                     0);
  for (int f = 0; f < mesh.faceCount(); ++f) {
    if (mesh.isHole(f)) continue;
    const int n = mesh.faceSize(f), first = mesh.firstPtexFace(f), offset = mesh.faceOffset(f);
    for (int j = 0; j < n; ++j) {
      // A quad's own count spans the edge; each of an n-gon's sub-faces spans half of edges j
      // and j - 1, and spokes j (with sub-face j + 1) and j - 1.
      const int need = n == 4 ? rates.face[first] : 2 * rates.face[first + j];
      const int next = n == 4 ? need : 2 * rates.face[first + (j + 1) % n];
      int& e = rates.edge[mesh.halfedgeEdge(offset + j)];
      e = std::max({e, need, next});
      if (n != 4) rates.spoke[offset + j] = std::max(need, next) / 2;
    }
  }
  rates.finest = *std::max_element(rates.edge.begin(), rates.edge.end());
  log(LogLevel::Info, "tessellation: up to " + std::to_string(rates.finest) +
                          " segments per edge; worst measured error " + std::to_string(worst) +
                          ", tolerance " + std::to_string(tolerance));
  return rates;
}

// The sides of a ptex face, counter-clockwise: 0 is v = 0 (u rising), 1 is u = 1 (v rising), 2
// is v = 1 (u falling), 3 is u = 0 (v falling). The (u, v) of point i of r along side s:
Vec2 sidePoint(int side, int i, int r) {
  const double t = double(i) / r;
  switch (side) {
    case 0:
      return {t, 0.0};
    case 1:
      return {1.0, t};
    case 2:
      return {1.0 - t, 1.0};
    default:
      return {0.0, 1.0 - t};
  }
}

}  // namespace

Tessellation Tessellation::build(const subd::LimitSurface& surface,
                                 const TessellationOptions& options) {
  auto made = create(surface, options);
  ASPECT_CHECK_MSG(made.ok(), made.error().message);
  return std::move(made).value();
}

Expected<Tessellation> Tessellation::create(const subd::LimitSurface& surface,
                                            const TessellationOptions& options) {
  const mesh::ControlMesh& mesh = surface.mesh();
  Tessellation out;
  double scale = mesh.bounds().diagonal();
  if (!(scale > 0.0) || !std::isfinite(scale)) scale = 1.0;
  out.tolerance_ = options.relativeTolerance * scale;
  out.frame_ = LocalFrame::around(mesh.bounds());
  ASPECT_CHECK_MSG(out.tolerance_ > 0.0, "relativeTolerance must be positive");
  const CornerWarps warps = cornerWarps(surface);
  const Rates rates = chooseRates(surface, warps, out.tolerance_, options);
  out.segmentsPerEdge_ = rates.finest;
  out.edgeSegments_ = rates.edge;

  // Vertices shared between ptex faces are created once, under a key of the element they lie
  // on: mesh vertex, (edge, index along the edge from edgeVertex(e, 0)), (n-gon spoke, index
  // from the edge midpoint), n-gon centre. Each remembers one ptex coordinate to evaluate.
  std::vector<int> vertexSlot(mesh.vertexCount(), -1);
  std::vector<size_t> edgeBase(mesh.edgeCount() + 1, 0);
  for (int e = 0; e < mesh.edgeCount(); ++e)
    edgeBase[e + 1] = edgeBase[e] + std::max(0, rates.edge[e] - 1);
  std::vector<int> edgeSlot(edgeBase.back(), -1);
  std::vector<int> centreSlot(mesh.faceCount(), -1);
  std::vector<size_t> spokeBase(rates.spoke.size() + 1, 0);
  for (size_t h = 0; h < rates.spoke.size(); ++h)
    spokeBase[h + 1] = spokeBase[h] + std::max(0, rates.spoke[h] - 1);
  std::vector<int> spokeSlot(spokeBase.back(), -1);
  std::vector<subd::PtexCoord> coords;

  // Pass 1 (serial) creates the slots; pass 2 (parallel) only reads them.
  bool slotsDone = false;
  auto slotIndex = [&](int& slot, const subd::PtexCoord& at) -> uint32_t {
    if (slot < 0) {
      ASPECT_CHECK_MSG(!slotsDone, "a tessellation point was missed by the first pass");
      slot = static_cast<int>(coords.size());
      coords.push_back(at);
    }
    return static_cast<uint32_t>(slot);
  };
  // Point k (0..N) along half-edge h, counted from its first vertex.
  auto edgePoint = [&](int h, int k, const subd::PtexCoord& at) -> uint32_t {
    const int from = mesh.halfedgeFrom(h), e = mesh.halfedgeEdge(h), N = rates.edge[e];
    if (k == 0) return slotIndex(vertexSlot[from], at);
    if (k == N) return slotIndex(vertexSlot[mesh.halfedgeTo(h)], at);
    const int canonical = from == mesh.edgeVertex(e, 0) ? k : N - k;
    return slotIndex(edgeSlot[edgeBase[e] + (canonical - 1)], at);
  };
  // Point i along spoke j of n-gon f, from the midpoint of edge j to the centre.
  auto spokePoint = [&](int f, int j, int i, const subd::PtexCoord& at) -> uint32_t {
    const int h = mesh.faceOffset(f) + j, S = rates.spoke[h];
    if (i == 0) return edgePoint(h, rates.edge[mesh.halfedgeEdge(h)] / 2, at);
    if (i == S) return slotIndex(centreSlot[f], at);
    return slotIndex(spokeSlot[spokeBase[h] + (i - 1)], at);
  };

  // One ptex face's points: its four sides (counter-clockwise, each from its first corner) and,
  // row by row, its interior grid points (a, b) for a, b in 1..G-1.
  struct FacePoints {
    int ptex = 0, G = 0;
    int side[4] = {0, 0, 0, 0};     // segments per side
    std::vector<uint32_t> ring[4];  // side + 1 points each
    uint32_t interior = 0;          // index of the first interior point
    bool uniform() const { return side[0] == G && side[1] == G && side[2] == G && side[3] == G; }
    uint32_t inner(int a, int b) const { return interior + uint32_t((b - 1) * (G - 1) + (a - 1)); }
    // Grid point (a, b) of a uniform face.
    uint32_t grid(int a, int b) const {
      if (b == 0) return ring[0][a];
      if (a == G) return ring[1][b];
      if (b == G) return ring[2][G - a];
      if (a == 0) return ring[3][G - b];
      return inner(a, b);
    }
  };
  // A ptex face's grid count and its sides' segments.
  auto gridOf = [&](int f, int j, FacePoints& fp) {
    const int n = mesh.faceSize(f), offset = mesh.faceOffset(f), prev = (j + n - 1) % n;
    fp.ptex = mesh.firstPtexFace(f) + j;
    fp.G = rates.face[fp.ptex];
    if (n == 4) {
      for (int s = 0; s < 4; ++s) fp.side[s] = rates.edge[mesh.halfedgeEdge(offset + s)];
    } else {
      fp.side[0] = rates.edge[mesh.halfedgeEdge(offset + j)] / 2;
      fp.side[1] = rates.spoke[offset + j];
      fp.side[2] = rates.spoke[offset + prev];
      fp.side[3] = rates.edge[mesh.halfedgeEdge(offset + prev)] / 2;
    }
    // A face with a side finer than its own need (a finer neighbour's) takes that count inside
    // too, and stitches its coarser sides to it: the ring's triangles then span no more than
    // the face's own grid would, whichever diagonal the stitching runs along. (With the
    // interior at the face's own count, the fan at a corner next to a sharp bump measured 2.5
    // times the tolerance.)
    if (!fp.uniform()) fp.G = std::max({fp.G, 2, fp.side[0], fp.side[1], fp.side[2], fp.side[3]});
  };
  auto trianglesOf = [](const FacePoints& fp) {
    const size_t G = fp.G;
    return fp.uniform() ? 2 * G * G
                        : 2 * (G - 2) * (G - 2) + fp.side[0] + fp.side[1] + fp.side[2] +
                              fp.side[3] + 4 * (G - 2);
  };
  // What the tessellation will hold, from the counts alone, before any of it is allocated.
  size_t plannedPoints = 0;
  {
    size_t triangles = 0, points = 0;
    FacePoints grid;
    for (int f = 0; f < mesh.faceCount(); ++f) {
      if (mesh.isHole(f)) continue;
      for (int j = 0; j < (mesh.faceSize(f) == 4 ? 1 : mesh.faceSize(f)); ++j) {
        gridOf(f, j, grid);
        triangles += trianglesOf(grid);
        points += size_t(grid.G + 1) * size_t(grid.G + 1);
      }
    }
    // Per triangle its indices and parameters; per point its position and, while building,
    // its ptex coordinate. Points shared by faces are counted once per face: an upper bound.
    const double bytes = double(triangles) * (3 * sizeof(uint32_t) + sizeof(TriangleParam)) +
                         double(points) * (3 * sizeof(float) + sizeof(subd::PtexCoord));
    const size_t limit =
        options.memoryLimitBytes > 0 ? options.memoryLimitBytes : allocatableBytes();
    // Vertices are ints and triangles are counted in ints.
    constexpr size_t kMaxCount = size_t(std::numeric_limits<int>::max());
    if (triangles > kMaxCount || points > kMaxCount)
      return Error{mesh.sourceName() + ": the tessellation would need " +
                   std::to_string(triangles) + " triangles, more than the " +
                   std::to_string(kMaxCount) + " it can index; refused before allocating"};
    plannedPoints = points;
    if (bytes > double(limit))
      return Error{mesh.sourceName() + ": the tessellation would need " +
                   std::to_string(triangles) + " triangles (about " + formatBytes(bytes) +
                   ", up to " + std::to_string(rates.finest) +
                   " segments per edge), more than the " + formatBytes(double(limit)) +
                   " this process can allocate; refused before allocating"};
  }
  auto pointsOf = [&](int f, int j, FacePoints& fp) {
    gridOf(f, j, fp);
    const int n = mesh.faceSize(f), offset = mesh.faceOffset(f), prev = (j + n - 1) % n;
    for (int s = 0; s < 4; ++s) {
      const int r = fp.side[s];
      fp.ring[s].resize(r + 1);
      for (int i = 0; i <= r; ++i) {
        const Vec2 uv = sidePoint(s, i, r);
        const Vec2 w = gridPoint(warps, fp.ptex, uv.x(), uv.y());
        const subd::PtexCoord at{fp.ptex, w.x(), w.y()};
        uint32_t index;
        if (n == 4) {
          index = edgePoint(offset + s, i, at);
        } else if (s == 0) {  // along edge j, from corner j to its midpoint
          index = edgePoint(offset + j, i, at);
        } else if (s == 1) {  // spoke j, from the midpoint of edge j to the centre
          index = spokePoint(f, j, i, at);
        } else if (s == 2) {  // spoke j-1, from the centre to the midpoint of edge j-1
          index = spokePoint(f, prev, r - i, at);
        } else {  // along edge j-1, from its midpoint to corner j
          index =
              edgePoint(offset + prev, rates.edge[mesh.halfedgeEdge(offset + prev)] / 2 + i, at);
        }
        fp.ring[s][i] = index;
      }
    }
  };

  // Pass 1: every point, where each face's interior points begin, and where its triangles do.
  coords.reserve(plannedPoints);  // an upper bound: no doubling growth past what was counted
  std::vector<uint32_t> interiorOf(mesh.ptexFaceCount(), 0);
  std::vector<size_t> firstTriangle(mesh.faceCount() + 1, 0);
  FacePoints face;
  for (int f = 0; f < mesh.faceCount(); ++f) {
    firstTriangle[f + 1] = firstTriangle[f];
    if (mesh.isHole(f)) continue;
    const int n = mesh.faceSize(f);
    for (int j = 0; j < (n == 4 ? 1 : n); ++j) {
      pointsOf(f, j, face);
      firstTriangle[f + 1] += trianglesOf(face);
      interiorOf[face.ptex] = static_cast<uint32_t>(coords.size());
      for (int b = 1; b < face.G; ++b)
        for (int a = 1; a < face.G; ++a) {
          const Vec2 w = gridPoint(warps, face.ptex, double(a) / face.G, double(b) / face.G);
          coords.push_back({face.ptex, w.x(), w.y()});
        }
    }
  }

  // Positions, in parallel batches.
  out.vertexCount_ = static_cast<int>(coords.size());
  out.vertices_.assign(coords.size() * 3 + 4, 0.0f);  // + 16 bytes of padding for Embree
  std::vector<subd::LimitPoint> points(std::min(coords.size(), kEvaluationBatch));
  for (size_t begin = 0; begin < coords.size(); begin += kEvaluationBatch) {
    const size_t count = std::min(kEvaluationBatch, coords.size() - begin);
    surface.evaluate(std::span(coords).subspan(begin, count), std::span(points).first(count));
    for (size_t i = 0; i < count; ++i)
      for (int k = 0; k < 3; ++k)
        out.vertices_[3 * (begin + i) + k] =
            static_cast<float>((points[i].P[k] - out.frame_.origin[k]) / out.frame_.unit);
    for (size_t i = 0; i < count; ++i) out.bounds_.add(points[i].P);
  }
  std::vector<subd::PtexCoord>().swap(coords);
  slotsDone = true;

  // Pass 2: the triangles. Grid cells split along their shorter diagonal; the ring between a
  // face's sides and its interior grid zipped side by side.
  auto position = [&](uint32_t v) {
    return Vec3f(out.vertices_[3 * v], out.vertices_[3 * v + 1], out.vertices_[3 * v + 2]);
  };
  const size_t triangleCount = firstTriangle.back();
  out.triangles_.resize(3 * triangleCount);
  out.params_.resize(triangleCount);
  // Each face writes its own triangles from firstTriangle[f] on (`next`).
  auto addCell = [&](const FacePoints& p, int a, int b, const uint32_t v[4], size_t& next) {
    const bool main = (position(v[0]) - position(v[2])).squaredNorm() <=
                      (position(v[1]) - position(v[3])).squaredNorm();
    TriangleParam tris[2];
    int corners[2][3];
    splitCell(p.ptex, a, b, p.G, main, warps, tris, corners);
    for (int t = 0; t < 2; ++t, ++next) {
      for (int k = 0; k < 3; ++k) out.triangles_[3 * next + k] = v[corners[t][k]];
      out.params_[next] = tris[t];
    }
  };
  auto addTriangle = [&](int ptex, const uint32_t v[3], const Vec2 uv[3], size_t& next) {
    TriangleParam& t = out.params_[next];
    t.ptexFace = ptex;
    for (int k = 0; k < 3; ++k) {
      out.triangles_[3 * next + k] = v[k];
      t.u[k] = static_cast<float>(uv[k].x());
      t.v[k] = static_cast<float>(uv[k].y());
    }
    assignWarp(warps, &t);
    ++next;
  };
  tbb::parallel_for(
      tbb::blocked_range<int>(0, mesh.faceCount()), [&](const tbb::blocked_range<int>& range) {
        FacePoints fp;
        for (int f = range.begin(); f < range.end(); ++f) {
          if (mesh.isHole(f)) continue;
          const int n = mesh.faceSize(f);
          size_t next = firstTriangle[f];
          for (int j = 0; j < (n == 4 ? 1 : n); ++j) {
            pointsOf(f, j, fp);
            fp.interior = interiorOf[fp.ptex];
            const int G = fp.G;
            if (fp.uniform()) {
              for (int b = 0; b < G; ++b)
                for (int a = 0; a < G; ++a) {
                  const uint32_t v[4] = {fp.grid(a, b), fp.grid(a + 1, b), fp.grid(a + 1, b + 1),
                                         fp.grid(a, b + 1)};
                  addCell(fp, a, b, v, next);
                }
              continue;
            }
            // The interior grid's own cells, then one strip per side between the side's points and
            // the interior grid's outermost row, which runs from (1, 1) to (G-1, 1) in side 0's
            // orientation. Each strip is zipped: the next triangle advances along whichever row's
            // next point comes first along the side. Strips meet on the diagonal from a face corner
            // to the interior corner next to it.
            for (int b = 1; b < G - 1; ++b)
              for (int a = 1; a < G - 1; ++a) {
                const uint32_t v[4] = {fp.inner(a, b), fp.inner(a + 1, b), fp.inner(a + 1, b + 1),
                                       fp.inner(a, b + 1)};
                addCell(fp, a, b, v, next);
              }
            const int m = G - 2;  // segments along the interior row
            for (int s = 0; s < 4; ++s) {
              // Interior row point i (0..m) of side s, counter-clockwise like the side.
              auto innerAB = [&](int i) -> std::pair<int, int> {
                switch (s) {
                  case 0:
                    return {1 + i, 1};
                  case 1:
                    return {G - 1, 1 + i};
                  case 2:
                    return {G - 1 - i, G - 1};
                  default:
                    return {1, G - 1 - i};
                }
              };
              auto innerPoint = [&](int i, uint32_t* index, Vec2* uv) {
                const auto [a, b] = innerAB(i);
                *index = fp.inner(a, b);
                *uv = gridPoint(warps, fp.ptex, double(a) / G, double(b) / G);
              };
              auto outerPoint = [&](int i, uint32_t* index, Vec2* uv) {
                *index = fp.ring[s][i];
                const Vec2 p = sidePoint(s, i, fp.side[s]);
                *uv = gridPoint(warps, fp.ptex, p.x(), p.y());
              };
              const int r = fp.side[s];
              int i = 0, k = 0;  // outer, inner
              while (i < r || k < m) {
                // Positions along the side, in [0, 1]: outer i / r, inner (1 + k) / G.
                const bool outer = k == m || (i < r && double(i + 1) / r <= double(2 + k) / G);
                uint32_t v[3];
                Vec2 uv[3];
                outerPoint(i, &v[0], &uv[0]);
                if (outer) {
                  outerPoint(i + 1, &v[1], &uv[1]);
                  innerPoint(k, &v[2], &uv[2]);
                  ++i;
                } else {
                  innerPoint(k + 1, &v[1], &uv[1]);
                  innerPoint(k, &v[2], &uv[2]);
                  ++k;
                }
                addTriangle(fp.ptex, v, uv, next);
              }
            }
          }
          ASPECT_CHECK_EQ(next, firstTriangle[f + 1]);
        }
      });
  return out;
}

Vec3 Tessellation::vertex(int v) const {
  const float* p = vertices_.data() + size_t(v) * 3;
  return frame_.toWorld(Vec3(p[0], p[1], p[2]));
}

subd::PtexCoord Tessellation::ptexAt(int triangle, float b1, float b2) const {
  return interpolate(params_[triangle], b1, b2);
}

}  // namespace aspect::raycast
