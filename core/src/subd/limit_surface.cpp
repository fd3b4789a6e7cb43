#include "aspect/subd/limit_surface.h"

#include <opensubdiv/bfr/refinerSurfaceFactory.h>
#include <opensubdiv/bfr/surface.h>
#include <opensubdiv/bfr/surfaceFactoryCache.h>
#include <opensubdiv/far/error.h>
#include <opensubdiv/far/topologyDescriptor.h>
#include <opensubdiv/far/topologyRefinerFactory.h>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <mutex>
#include <shared_mutex>
#include <string>
#include <vector>

#include "aspect/util/check.h"
#include "aspect/util/log.h"

namespace aspect::subd {

namespace osd = OpenSubdiv;
using osd::Bfr::Surface;

namespace {

using ThreadedCache =
    osd::Bfr::SurfaceFactoryCacheThreaded<std::shared_mutex, std::shared_lock<std::shared_mutex>,
                                          std::unique_lock<std::shared_mutex>>;
using SurfaceFactory = osd::Bfr::RefinerSurfaceFactory<ThreadedCache>;
using PointDesc = Surface<double>::PointDescriptor;

// OpenSubdiv reports through process-wide callbacks. They feed Aspect's logger and, while this
// thread builds a refiner, also the message returned to the caller.
thread_local std::string* tCapturedMessages = nullptr;

void onFarError(osd::Far::ErrorType, const char* message) {
  if (tCapturedMessages) {
    if (!tCapturedMessages->empty()) *tCapturedMessages += "; ";
    *tCapturedMessages += message;
  }
  log(LogLevel::Error, std::string("OpenSubdiv: ") + message);
}

void onFarWarning(const char* message) {
  log(LogLevel::Warning, std::string("OpenSubdiv: ") + message);
}

void installFarCallbacks() {
  static std::once_flag once;
  std::call_once(once, [] {
    osd::Far::SetErrorCallback(onFarError);
    osd::Far::SetWarningCallback(onFarWarning);
  });
}

std::unique_ptr<osd::Far::TopologyRefiner> buildRefiner(const mesh::ControlMesh& mesh,
                                                        std::string* messages) {
  std::vector<int> creaseVerts;
  std::vector<float> creaseWeights;
  for (const auto& c : mesh.creases()) {
    creaseVerts.insert(creaseVerts.end(), {c.v0, c.v1});
    creaseWeights.push_back(c.sharpness);
  }
  std::vector<int> cornerVerts;
  std::vector<float> cornerWeights;
  for (const auto& c : mesh.corners()) {
    cornerVerts.push_back(c.vertex);
    cornerWeights.push_back(c.sharpness);
  }

  osd::Far::TopologyDescriptor desc;
  desc.numVertices = mesh.vertexCount();
  desc.numFaces = mesh.faceCount();
  desc.numVertsPerFace = mesh.faceSizes().data();
  desc.vertIndicesPerFace = mesh.allFaceVertices().data();
  desc.numCreases = static_cast<int>(creaseWeights.size());
  desc.creaseVertexIndexPairs = creaseVerts.data();
  desc.creaseWeights = creaseWeights.data();
  desc.numCorners = static_cast<int>(cornerWeights.size());
  desc.cornerVertexIndices = cornerVerts.data();
  desc.cornerWeights = cornerWeights.data();
  desc.numHoles = static_cast<int>(mesh.holes().size());
  desc.holeIndices = mesh.holes().data();

  osd::Sdc::Options sdc;
  // The default (VTX_BOUNDARY_NONE) leaves boundary faces without a limit surface.
  sdc.SetVtxBoundaryInterpolation(osd::Sdc::Options::VTX_BOUNDARY_EDGE_AND_CORNER);
  using Factory = osd::Far::TopologyRefinerFactory<osd::Far::TopologyDescriptor>;

  installFarCallbacks();
  tCapturedMessages = messages;
  std::unique_ptr<osd::Far::TopologyRefiner> refiner(
      Factory::Create(desc, Factory::Options(osd::Sdc::SCHEME_CATMARK, sdc)));
  tCapturedMessages = nullptr;
  return refiner;
}

// How a ptex face reaches its base face's Bfr parameterization: tile = origin + u axisU + v axisV.
struct PtexMap {
  int face = -1;
  bool hasSurface = false;
  bool subFace = false;  // false: a quad, whose ptex (u, v) is Bfr's own
  double origin[2] = {0, 0};
  double axisU[2] = {1, 0};
  double axisV[2] = {0, 1};
};

double clamp01(double x) {
  return std::clamp(x, 0.0, 1.0);
}

}  // namespace

struct LimitSurface::Impl {
  mesh::ControlMesh mesh;
  std::vector<Surface<double>> surfaces;  // per base face; invalid for holes
  std::vector<size_t> firstPoint;         // per base face, index into points (3 doubles each)
  std::vector<double> points;             // every face's patch points
  std::vector<PtexMap> ptex;

  explicit Impl(const mesh::ControlMesh& m) : mesh(m) {}

  const PtexMap& checkedPtex(int face) const {
    ASPECT_CHECK_MSG(static_cast<unsigned>(face) < ptex.size(),
                     "ptex face " + std::to_string(face) + " out of range [0, " +
                         std::to_string(ptex.size()) + ")");
    const PtexMap& m = ptex[static_cast<size_t>(face)];
    ASPECT_CHECK_MSG(m.hasSurface, "ptex face " + std::to_string(face) + " (base face " +
                                       std::to_string(m.face) + ") is a hole: no limit surface");
    return m;
  }

  // One out-of-line evaluator per derivative order, shared by the single and the batch entry
  // points, so serial and parallel evaluation run the same instructions (bit-identical results).
  // Order 0 writes P only; order 1 also Du, Dv; order 2 also Duu, Duv, Dvv.
  template <int Order>
  [[gnu::noinline]] void eval(const PtexCoord& at, LimitPoint& out) const {
    const PtexMap& m = checkedPtex(at.face);
    ASPECT_CHECK_MSG(std::isfinite(at.u) && std::isfinite(at.v), "non-finite (u, v)");
    const double u = clamp01(at.u), v = clamp01(at.v);
    double uv[2] = {u, v};
    if (m.subFace) {
      uv[0] = m.origin[0] + u * m.axisU[0] + v * m.axisV[0];
      uv[1] = m.origin[1] + u * m.axisU[1] + v * m.axisV[1];
    }
    const Surface<double>& s = surfaces[static_cast<size_t>(m.face)];
    const double* pts = points.data() + 3 * firstPoint[static_cast<size_t>(m.face)];
    const PointDesc desc(3);
    if constexpr (Order == 0) {
      s.Evaluate(uv, pts, desc, out.P.data());
    } else if constexpr (Order == 1) {
      s.Evaluate(uv, pts, desc, out.P.data(), out.Du.data(), out.Dv.data());
    } else {
      s.Evaluate(uv, pts, desc, out.P.data(), out.Du.data(), out.Dv.data(), out.Duu.data(),
                 out.Duv.data(), out.Dvv.data());
    }
    if constexpr (Order > 0) {
      if (!m.subFace) return;
      // Chain rule from Bfr's tile coordinates to the sub-face's own (u, v). The tile is half
      // the size of the sub-face, so Bfr's derivatives are 2x (second ones 4x) the sub-face's.
      const double a0 = m.axisU[0], a1 = m.axisU[1], b0 = m.axisV[0], b1 = m.axisV[1];
      const Vec3 tu = out.Du, tv = out.Dv;
      out.Du = a0 * tu + a1 * tv;
      out.Dv = b0 * tu + b1 * tv;
      if constexpr (Order == 2) {
        const Vec3 tuu = out.Duu, tuv = out.Duv, tvv = out.Dvv;
        out.Duu = a0 * a0 * tuu + 2.0 * a0 * a1 * tuv + a1 * a1 * tvv;
        out.Duv = a0 * b0 * tuu + (a0 * b1 + a1 * b0) * tuv + a1 * b1 * tvv;
        out.Dvv = b0 * b0 * tuu + 2.0 * b0 * b1 * tuv + b1 * b1 * tvv;
      }
    }
  }
};

Vec3 LimitPoint::normal() const {
  const Vec3 n = Du.cross(Dv);
  const double len = n.norm();
  // Degenerate: a vanishing tangent, or tangents parallel to within rounding.
  if (!(len > 1e-14 * Du.norm() * Dv.norm()) || !(len > 0.0) || !std::isfinite(len))
    return Vec3::Zero();
  return n / len;
}

Expected<LimitSurface> LimitSurface::create(const mesh::ControlMesh& mesh,
                                            const LimitSurfaceOptions& options) {
  const std::string& name = mesh.sourceName();
  for (int level : {options.approxLevelSmooth, options.approxLevelSharp}) {
    if (level < 1 || level > 10)
      return Error{name + ": limit surface approximation level " + std::to_string(level) +
                   " is outside 1..10"};
  }

  std::string messages;
  auto refiner = buildRefiner(mesh, &messages);
  if (!refiner)
    return Error{name + ": OpenSubdiv cannot build the subdivision topology" +
                 (messages.empty() ? std::string() : ": " + messages)};

  osd::Bfr::SurfaceFactory::Options factoryOptions;
  factoryOptions.SetApproxLevelSmooth(options.approxLevelSmooth);
  factoryOptions.SetApproxLevelSharp(options.approxLevelSharp);
  const SurfaceFactory factory(*refiner, factoryOptions);

  auto impl = std::make_unique<Impl>(mesh);
  const int nf = mesh.faceCount();
  impl->surfaces.resize(static_cast<size_t>(nf));
  std::vector<int> pointCount(static_cast<size_t>(nf), 0);
  std::atomic<int> failedFace{nf};  // the smallest face that should have a surface but has none

  tbb::parallel_for(tbb::blocked_range<int>(0, nf, 16), [&](const tbb::blocked_range<int>& r) {
    for (int f = r.begin(); f < r.end(); ++f) {
      auto& s = impl->surfaces[static_cast<size_t>(f)];
      const bool ok = factory.InitVertexSurface<double>(f, &s);
      if (ok) {
        pointCount[static_cast<size_t>(f)] = s.GetNumPatchPoints();
      } else if (!mesh.isHole(f)) {
        int seen = failedFace.load();
        while (f < seen && !failedFace.compare_exchange_weak(seen, f)) {
        }
      }
    }
  });
  if (failedFace.load() < nf)
    return Error{name + ": OpenSubdiv cannot build the limit surface of face " +
                 std::to_string(failedFace.load()) + " (" +
                 std::to_string(mesh.faceSize(failedFace.load())) + " vertices)"};

  impl->firstPoint.resize(static_cast<size_t>(nf) + 1);
  size_t total = 0;
  for (int f = 0; f < nf; ++f) {
    impl->firstPoint[static_cast<size_t>(f)] = total;
    total += static_cast<size_t>(pointCount[static_cast<size_t>(f)]);
  }
  impl->firstPoint[static_cast<size_t>(nf)] = total;
  impl->points.resize(3 * total);

  const auto& positions = impl->mesh.positions();
  const double* meshPoints = positions.empty() ? nullptr : positions[0].data();
  static_assert(sizeof(Vec3) == 3 * sizeof(double), "positions must be packed xyz");
  tbb::parallel_for(tbb::blocked_range<int>(0, nf, 16), [&](const tbb::blocked_range<int>& r) {
    for (int f = r.begin(); f < r.end(); ++f) {
      const auto& s = impl->surfaces[static_cast<size_t>(f)];
      if (!s.IsValid()) continue;
      s.PreparePatchPoints(meshPoints, PointDesc(3),
                           impl->points.data() + 3 * impl->firstPoint[static_cast<size_t>(f)],
                           PointDesc(3));
    }
  });

  // Ptex faces: a quad maps directly; sub-face j of an n-gon maps affinely into Bfr's tiles.
  impl->ptex.resize(static_cast<size_t>(mesh.ptexFaceCount()));
  for (int f = 0; f < nf; ++f) {
    const auto& s = impl->surfaces[static_cast<size_t>(f)];
    const int n = mesh.faceSize(f);
    const int first = mesh.firstPtexFace(f);
    const int count = n == 4 ? 1 : n;
    ASPECT_CHECK_LE(first + count, mesh.ptexFaceCount());
    const osd::Bfr::Parameterization param(osd::Sdc::SCHEME_CATMARK, n);
    ASPECT_CHECK(param.IsValid());
    ASPECT_CHECK_EQ(param.HasSubFaces(), n != 4);
    for (int j = 0; j < count; ++j) {
      PtexMap& m = impl->ptex[static_cast<size_t>(first + j)];
      m.face = f;
      m.hasSurface = s.IsValid();
      if (n == 4) continue;
      m.subFace = true;
      const double c00[2] = {0, 0}, c10[2] = {1, 0}, c01[2] = {0, 1}, c11[2] = {1, 1};
      double t00[2], t10[2], t01[2], t11[2];
      param.ConvertNormalizedSubFaceToCoord(j, c00, t00);
      param.ConvertNormalizedSubFaceToCoord(j, c10, t10);
      param.ConvertNormalizedSubFaceToCoord(j, c01, t01);
      param.ConvertNormalizedSubFaceToCoord(j, c11, t11);
      for (int k = 0; k < 2; ++k) {
        m.origin[k] = t00[k];
        m.axisU[k] = t10[k] - t00[k];
        m.axisV[k] = t01[k] - t00[k];
        // The conversion is affine (a translated, scaled tile); the chain rule relies on it.
        ASPECT_CHECK_LE(std::abs(t11[k] - (t00[k] + m.axisU[k] + m.axisV[k])), 1e-12);
      }
    }
  }
  for (const PtexMap& m : impl->ptex) ASPECT_CHECK_GE(m.face, 0);

  return LimitSurface(std::move(impl));
}

LimitSurface::LimitSurface(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
LimitSurface::LimitSurface(LimitSurface&&) noexcept = default;
LimitSurface& LimitSurface::operator=(LimitSurface&&) noexcept = default;
LimitSurface::~LimitSurface() = default;

int LimitSurface::ptexFaceCount() const {
  return static_cast<int>(impl_->ptex.size());
}

bool LimitSurface::hasSurface(int ptexFace) const {
  ASPECT_CHECK_MSG(static_cast<unsigned>(ptexFace) < impl_->ptex.size(),
                   "ptex face " + std::to_string(ptexFace) + " out of range");
  return impl_->ptex[static_cast<size_t>(ptexFace)].hasSurface;
}

Vec3 LimitSurface::position(const PtexCoord& at) const {
  LimitPoint p;
  impl_->eval<0>(at, p);
  return p.P;
}

LimitPoint LimitSurface::evaluate(const PtexCoord& at) const {
  LimitPoint p;
  impl_->eval<1>(at, p);
  return p;
}

LimitPoint LimitSurface::evaluateSecondOrder(const PtexCoord& at) const {
  LimitPoint p;
  impl_->eval<2>(at, p);
  return p;
}

void LimitSurface::evaluate(std::span<const PtexCoord> at, std::span<LimitPoint> out) const {
  ASPECT_CHECK_EQ(at.size(), out.size());
  const Impl& impl = *impl_;
  tbb::parallel_for(tbb::blocked_range<size_t>(0, at.size(), 1024),
                    [&](const tbb::blocked_range<size_t>& r) {
                      for (size_t i = r.begin(); i < r.end(); ++i) {
                        out[i] = LimitPoint();
                        impl.eval<1>(at[i], out[i]);
                      }
                    });
}

const mesh::ControlMesh& LimitSurface::mesh() const {
  return impl_->mesh;
}

}  // namespace aspect::subd
