#include "aspect/manifold/atlas.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <string>

#include "aspect/util/check.h"

namespace aspect::manifold {
namespace {

// The frame's transport of its reference tangent is undefined where the normal is the centre
// normal's antipode; this close to it (1 + cos) the reference is projected instead.
constexpr double kAntipodal = 1e-9;

// Local coordinates of a corner point in the edge chart of one of its two half-edges: s' along
// the half-edge (-1 at its start vertex, 1 at its end), t' >= 0 into its face.
Vec2 halfedgeLocalFromOutgoing(const CornerPoint& c) {
  return {c.x - 1.0, c.y};
}
Vec2 halfedgeLocalFromIncoming(const CornerPoint& c) {
  return {1.0 - c.y, c.x};
}

}  // namespace

const char* toString(ChartKind kind) {
  switch (kind) {
    case ChartKind::Vertex:
      return "vertex";
    case ChartKind::Edge:
      return "edge";
    case ChartKind::Face:
      return "face";
  }
  return "?";
}

Atlas Atlas::create(const subd::LimitSurface& surface, const BlendOptions& options) {
  const mesh::ControlMesh& m = surface.mesh();
  Atlas a;
  a.surface_ = &surface;
  a.options_ = options;
  a.vertexChart_.assign(m.vertexCount(), -1);
  a.edgeChart_.assign(m.edgeCount(), -1);
  a.faceChart_.assign(m.faceCount(), -1);
  a.ringIndex_.assign(m.halfedgeCount(), -1);
  auto add = [&](ChartKind kind, int element) {
    a.charts_.push_back({kind, element});
    ++a.kindCounts_[static_cast<int>(kind)];
    return a.chartCount() - 1;
  };
  for (int v = 0; v < m.vertexCount(); ++v) {
    auto ring = m.vertexRing(v);
    bool hasSurface = false;
    for (size_t i = 0; i < ring.size(); ++i) {
      a.ringIndex_[ring[i]] = static_cast<int>(i);
      hasSurface |= !m.isHole(m.halfedgeFace(ring[i]));
    }
    if (hasSurface) a.vertexChart_[v] = add(ChartKind::Vertex, v);
  }
  for (int e = 0; e < m.edgeCount(); ++e) {
    const int h1 = m.edgeHalfedge(e, 1);
    if (!m.isHole(m.halfedgeFace(m.edgeHalfedge(e, 0))) ||
        (h1 >= 0 && !m.isHole(m.halfedgeFace(h1))))
      a.edgeChart_[e] = add(ChartKind::Edge, e);
  }
  for (int f = 0; f < m.faceCount(); ++f)
    if (!m.isHole(f)) a.faceChart_[f] = add(ChartKind::Face, f);

  a.vertexMaps_ = subd::vertexPolarMaps(m);
  a.faceMaps_.resize(m.faceCount());
  for (int f = 0; f < m.faceCount(); ++f) a.faceMaps_[f] = subd::facePolarMap(m, f);

  a.referenceTangent_.assign(a.charts_.size(), Vec3::UnitX());
  a.referenceNormal_.assign(a.charts_.size(), Vec3::Zero());
  tbb::parallel_for(0, a.chartCount(), [&](int c) {
    if (auto centre = a.embed(c, Vec2::Zero())) {
      a.referenceTangent_[c] = centre->dXds;
      a.referenceNormal_[c] = centre->normal;
    }
  });
  return a;
}

void Atlas::domainBounds(int chart, Vec2* lo, Vec2* hi) const {
  *lo = Vec2(-1, -1);
  *hi = Vec2(1, 1);
  const ChartInfo& info = charts_[chart];
  const mesh::ControlMesh& m = mesh();
  if (info.kind == ChartKind::Vertex && m.isBoundaryVertex(info.element)) lo->y() = 0.0;
  if (info.kind == ChartKind::Edge && m.isBoundaryEdge(info.element)) lo->y() = 0.0;
}

ChartPoints Atlas::chartsAt(const subd::PtexCoord& p) const {
  const mesh::ControlMesh& m = mesh();
  ASPECT_CHECK_MSG(p.face >= 0 && p.face < m.ptexFaceCount(),
                   "ptex face " + std::to_string(p.face) + " out of range [0, " +
                       std::to_string(m.ptexFaceCount()) + ")");
  ASPECT_CHECK_MSG(std::isfinite(p.u) && std::isfinite(p.v), "ptex (u, v) must be finite");
  return chartsAt(
      cornerFromPtex(m, {p.face, std::clamp(p.u, 0.0, 1.0), std::clamp(p.v, 0.0, 1.0)}));
}

ChartPoints Atlas::chartsAt(const CornerPoint& c) const {
  const mesh::ControlMesh& m = mesh();
  const BlendWindows& w = options_.windows;
  ChartPoints out;
  if (m.isHole(c.face)) return out;
  double raw[3];
  const int h = m.faceOffset(c.face) + c.corner;  // the corner's outgoing half-edge

  if (c.x < 1.0 && c.y < 1.0) {
    const int v = m.halfedgeFrom(h);
    out.items[out.count] = {vertexChart_[v], vertexMap(v).forward(ringIndex_[h], c.x, c.y), 0.0};
    raw[out.count++] = vertexBump(w, c.x, c.y);
  }
  if (c.x != c.y) {
    const int he = c.x > c.y ? h : m.prevHalfedge(h);
    const Vec2 local = c.x > c.y ? halfedgeLocalFromOutgoing(c) : halfedgeLocalFromIncoming(c);
    const int e = m.halfedgeEdge(he);
    const Vec2 st = he == m.edgeHalfedge(e, 0) ? local : Vec2(-local);
    out.items[out.count] = {edgeChart_[e], st, 0.0};
    raw[out.count++] = edgeBump(w, st.x(), st.y());
  }
  if (c.x > 0.0 && c.y > 0.0) {
    Vec2 st;
    if (m.faceSize(c.face) == 4) {
      const subd::PtexCoord p = ptexFromCorner(m, c);
      st = Vec2(2.0 * p.u - 1.0, 2.0 * p.v - 1.0);
    } else {
      st = faceMap(c.face).forward(c.corner, 1.0 - c.x, 1.0 - c.y);
    }
    out.items[out.count] = {faceChart_[c.face], st, 0.0};
    raw[out.count++] = faceBump(w, c.x, c.y);
  }

  double sum = 0.0;
  for (int i = 0; i < out.count; ++i) {
    if (options_.sharpness != 1.0 && raw[i] > 0.0) raw[i] = std::pow(raw[i], options_.sharpness);
    sum += raw[i];
  }
  // The default windows keep the raw sum above 0.11 everywhere; a zero sum means the windows
  // were configured with a gap, and the nearest chart (the face's) takes the point.
  out.rawSum = sum;
  if (sum > 0.0) {
    for (int i = 0; i < out.count; ++i) out.items[i].weight = raw[i] / sum;
  } else if (out.count > 0) {
    out.items[out.count - 1].weight = 1.0;
  }
  return out;
}

std::optional<CornerPoint> Atlas::cornerFromChart(int chart, const Vec2& st) const {
  const mesh::ControlMesh& m = mesh();
  const ChartInfo& info = charts_[chart];
  if (!std::isfinite(st.x()) || !std::isfinite(st.y())) return std::nullopt;
  CornerPoint c;
  switch (info.kind) {
    case ChartKind::Vertex: {
      const int v = info.element;
      const PolarMap& map = vertexMap(v);
      auto local = map.inverse(st);
      if (!local || !(local->x < 1.0 && local->y < 1.0)) return std::nullopt;
      const int h = m.vertexRing(v)[local->sector];
      c = {m.halfedgeFace(h), m.halfedgeCorner(h), local->x, local->y};
      break;
    }
    case ChartKind::Edge: {
      if (!(std::abs(st.x()) + std::abs(st.y()) < 1.0)) return std::nullopt;
      const int e = info.element;
      const bool first = st.y() >= 0.0;
      const int he = m.edgeHalfedge(e, first ? 0 : 1);
      if (he < 0) return std::nullopt;
      const Vec2 local = first ? st : Vec2(-st);
      if (local.x() < 0.0) {
        c = {m.halfedgeFace(he), m.halfedgeCorner(he), local.x() + 1.0, local.y()};
      } else {
        const int next = m.nextHalfedge(he);
        c = {m.halfedgeFace(next), m.halfedgeCorner(next), local.y(), 1.0 - local.x()};
      }
      break;
    }
    case ChartKind::Face: {
      const int f = info.element;
      if (m.faceSize(f) == 4) {
        if (!(std::abs(st.x()) < 1.0 && std::abs(st.y()) < 1.0)) return std::nullopt;
        c = cornerFromPtex(m, {m.firstPtexFace(f), 0.5 * (st.x() + 1.0), 0.5 * (st.y() + 1.0)});
        if (!(c.x > 0.0 && c.y > 0.0)) return std::nullopt;  // on the face's boundary
      } else {
        auto local = faceMap(f).inverse(st);
        if (!local || !(local->x < 1.0 && local->y < 1.0)) return std::nullopt;
        c = {f, local->sector, 1.0 - local->x, 1.0 - local->y};
      }
      break;
    }
  }
  if (m.isHole(c.face)) return std::nullopt;
  return c;
}

std::optional<subd::PtexCoord> Atlas::ptexFromChart(int chart, const Vec2& st) const {
  auto c = cornerFromChart(chart, st);
  if (!c) return std::nullopt;
  return ptexFromCorner(mesh(), *c);
}

std::optional<Vec2> Atlas::chartFromCorner(int chart, const CornerPoint& c) const {
  for (const ChartPoint& cp : chartsAt(c))
    if (cp.chart == chart) return cp.st;
  return std::nullopt;
}

double Atlas::rawBump(int chart, const CornerPoint& c, const Vec2& st) const {
  const BlendWindows& w = options_.windows;
  switch (charts_[chart].kind) {
    case ChartKind::Vertex:
      return vertexBump(w, c.x, c.y);
    case ChartKind::Edge:
      return edgeBump(w, st.x(), st.y());
    case ChartKind::Face:
      return faceBump(w, c.x, c.y);
  }
  return 0.0;
}

double Atlas::rawBlend(int chart, const Vec2& st) const {
  auto c = cornerFromChart(chart, st);
  return c ? rawBump(chart, *c, st) : 0.0;
}

double Atlas::weight(int chart, const Vec2& st) const {
  auto c = cornerFromChart(chart, st);
  if (!c) return 0.0;
  for (const ChartPoint& cp : chartsAt(*c))
    if (cp.chart == chart) return cp.weight;
  return 0.0;
}

Jacobian2 Atlas::cornerFromChartJacobian(int chart, const Vec2& st, const CornerPoint& c) const {
  const mesh::ControlMesh& m = mesh();
  const ChartInfo& info = charts_[chart];
  switch (info.kind) {
    case ChartKind::Vertex:
      return vertexMap(info.element).inverseJacobian(st);
    case ChartKind::Edge: {
      const double sign = st.y() >= 0.0 ? 1.0 : -1.0;
      const Vec2 local = sign * st;
      Jacobian2 j;
      if (local.x() < 0.0)
        j.setIdentity();  // x = s' + 1, y = t'
      else
        j << 0.0, 1.0, -1.0, 0.0;  // x = t', y = 1 - s'
      return sign * j;
    }
    case ChartKind::Face:
      if (m.faceSize(info.element) == 4)
        return ptexFromCornerJacobian(m, c.face, c.corner).inverse() * 0.5;
      return -faceMap(info.element).inverseJacobian(st);
  }
  return Jacobian2::Identity();
}

std::optional<ChartEmbedding> Atlas::embed(int chart, const Vec2& st) const {
  auto c = cornerFromChart(chart, st);
  if (!c) return std::nullopt;
  const mesh::ControlMesh& m = mesh();
  ChartEmbedding out;
  out.ptex = ptexFromCorner(m, *c);
  const subd::LimitPoint lp = surface_->evaluate(out.ptex);
  out.position = lp.P;
  out.normal = lp.normal();

  // Polar charts are singular at their centre, and within ~2^-10 (ptex) of an extraordinary
  // vertex Bfr's innermost approximating patch gets derivatives wrong: closer to the centre than
  // kPolarTangentRadius (corner coordinates) the tangent is taken at that radius, same direction.
  Vec2 tangentAt = st;
  subd::LimitPoint tangentPoint = lp;
  CornerPoint tangentCorner = *c;
  const ChartKind k = charts_[chart].kind;
  const PolarMap* polar = k == ChartKind::Vertex ? &vertexMap(charts_[chart].element)
                          : (k == ChartKind::Face && m.faceSize(c->face) != 4) ? &faceMap(c->face)
                                                                               : nullptr;
  if (polar) {
    const double minRadius = polar->radiusOf(kPolarTangentRadius);
    const double radius = st.norm();
    if (radius < minRadius) {
      tangentAt = radius > 0.0 ? Vec2(st * (minRadius / radius)) : Vec2(minRadius, 0.0);
      if (auto shifted = cornerFromChart(chart, tangentAt)) {
        tangentCorner = *shifted;
        tangentPoint = surface_->evaluate(ptexFromCorner(m, tangentCorner));
      } else {
        tangentAt = st;
      }
    }
  }
  const Jacobian2 duv_dst = ptexFromCornerJacobian(m, tangentCorner.face, tangentCorner.corner) *
                            cornerFromChartJacobian(chart, tangentAt, tangentCorner);
  out.dXds = tangentPoint.Du * duv_dst(0, 0) + tangentPoint.Dv * duv_dst(1, 0);
  out.dXdt = tangentPoint.Du * duv_dst(0, 1) + tangentPoint.Dv * duv_dst(1, 1);
  if (out.normal.isZero()) {
    const Vec3 n = out.dXds.cross(out.dXdt);
    if (n.norm() > 0.0) out.normal = n.normalized();
  }
  return out;
}

std::optional<Frame> Atlas::frame(int chart, const Vec2& st) const {
  auto e = embed(chart, st);
  if (!e) return std::nullopt;
  if (auto f = frameWithNormal(chart, e->normal)) return f;
  Frame f;
  if (!Frame::fromNormalAndTangent(e->normal, e->dXds, &f)) return std::nullopt;
  return f;
}

std::optional<Frame> Atlas::frameWithNormal(int chart, const Vec3& N) const {
  // The paper's first axis is dX/ds. The exact embedding's s-curves kink where they cross ptex
  // edges near extraordinary vertices (the ptex parameterisation is only C0 there), so dX/ds
  // jumps across those seams. The chart's own tangent at its centre, projected into the local
  // tangent plane, is continuous everywhere in the chart and equals dX/ds at the centre.
  // The reference, made tangent at the centre, is carried to this point's tangent plane by the
  // smallest rotation taking the centre's normal to this normal (transport along the great
  // circle between them). That is smooth in the normal everywhere but at the centre normal's
  // antipode, to first order the reference's projection (as before), and never degenerates
  // where the surface turns toward the reference. (Projecting the reference fails there, and
  // blending into a second projected reference cancels once normals turn past 90 degrees from
  // the centre's, as on the fish's fin.)
  const Vec3& n0 = referenceNormal_[chart];
  const Vec3& reference = referenceTangent_[chart];
  const Vec3 a = reference - reference.dot(n0) * n0;
  const double c = n0.dot(N);
  Vec3 tangent;
  if (a.squaredNorm() > 0.0 && n0.squaredNorm() > 0.0 && c > -1.0 + kAntipodal) {
    const Vec3 k = n0.cross(N);
    tangent = c * a + k.cross(a) + k * (k.dot(a) / (1.0 + c));
  } else if (reference.squaredNorm() > 0.0) {
    const Vec3 projected = reference - reference.dot(N) * N;
    if (!(projected.squaredNorm() > 1e-12 * reference.squaredNorm())) return std::nullopt;
    tangent = projected;
  } else {
    return std::nullopt;
  }
  Frame f;
  if (!Frame::fromNormalAndTangent(N, tangent, &f)) return std::nullopt;
  return f;
}

size_t Atlas::memoryBytes() const {
  return sizeof(*this) + charts_.capacity() * sizeof(ChartInfo) +
         (vertexChart_.capacity() + edgeChart_.capacity() + faceChart_.capacity() +
          ringIndex_.capacity()) *
             sizeof(int) +
         (vertexMaps_.capacity() + faceMaps_.capacity()) * sizeof(PolarMap) +
         (referenceTangent_.capacity() + referenceNormal_.capacity()) * sizeof(Vec3);
}

}  // namespace aspect::manifold
