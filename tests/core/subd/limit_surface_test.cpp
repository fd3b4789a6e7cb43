// Tests for the Bfr limit surface. Every test is a property checked against an independent
// reference: Far's patch tables, Embree's own subdivision surfaces, finite differences, closed-form
// B-spline boundaries and creases, and the surface's own continuity across ptex edges.

#include "aspect/subd/limit_surface.h"

#include <embree3/rtcore.h>
#include <gtest/gtest.h>
#include <opensubdiv/far/patchMap.h>
#include <opensubdiv/far/patchTable.h>
#include <opensubdiv/far/patchTableFactory.h>
#include <opensubdiv/far/primvarRefiner.h>
#include <opensubdiv/far/ptexIndices.h>
#include <opensubdiv/far/stencilTable.h>
#include <opensubdiv/far/topologyDescriptor.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <iostream>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "aspect/mesh/primitives.h"
#include "test_meshes.h"

namespace aspect::subd {
namespace {

namespace Far = OpenSubdiv::Far;
namespace Sdc = OpenSubdiv::Sdc;
using mesh::ControlMesh;
using mesh::MeshData;

// ---------------------------------------------------------------------------------------------
// Fixtures

LimitSurface makeSurface(const ControlMesh& m, const LimitSurfaceOptions& options = {}) {
  auto s = LimitSurface::create(m, options);
  if (!s.ok()) {
    ADD_FAILURE() << "limit surface refused: " << s.error().message;
    return std::move(LimitSurface::create(test::build(test::cubeData())).value());
  }
  return std::move(s).value();
}

// Moves every vertex by up to `amount` in each coordinate, so that no symmetry of the fixture
// can hide a swapped or mirrored parameterization.
MeshData jittered(MeshData d, double amount, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> jitter(-amount, amount);
  for (auto& p : d.positions) p += Vec3(jitter(rng), jitter(rng), jitter(rng));
  return d;
}

struct NamedMesh {
  std::string name;
  ControlMesh mesh;
};

// The built-in meshes the core tests run on: closed quads, triangles, pentagons, an open grid.
std::vector<NamedMesh> coreMeshes() {
  std::vector<NamedMesh> out;
  out.push_back({"cube", test::build(jittered(test::cubeData(), 0.15, 1))});
  out.push_back({"torus", test::build(jittered(test::torusData(8, 6), 0.1, 2))});
  out.push_back({"pyramid", test::build(jittered(test::pyramidData(), 0.1, 3))});
  out.push_back({"prism", test::build(jittered(test::pentagonalPrismData(), 0.1, 4))});
  out.push_back({"grid", test::build(jittered(test::gridData(4), 0.05, 5))});
  return out;
}

// The bundled examples (committed: a missing or unreadable one fails the test).
std::vector<NamedMesh> presentExamples() {
  std::vector<NamedMesh> out;
  for (const char* name : {"torus.obj", "genus2.obj", "fish.obj"}) {
    EXPECT_TRUE(std::filesystem::exists(test::examplePath(name))) << name << " is missing";
    out.push_back({name, test::loadExample(name)});
  }
  return out;
}

double scaleOf(const ControlMesh& m) {
  return m.bounds().diagonal();
}

// Random parameters on faces with a surface; (u, v) in [lo, hi]^2.
std::vector<PtexCoord> randomCoords(const LimitSurface& s, int count, unsigned seed,
                                    double lo = 0.0, double hi = 1.0) {
  std::mt19937 rng(seed);
  std::uniform_int_distribution<int> face(0, s.ptexFaceCount() - 1);
  std::uniform_real_distribution<double> uv(lo, hi);
  std::vector<PtexCoord> out;
  out.reserve(static_cast<size_t>(count));
  while (static_cast<int>(out.size()) < count) {
    PtexCoord c{face(rng), uv(rng), uv(rng)};
    if (s.hasSurface(c.face)) out.push_back(c);
  }
  return out;
}

// The ptex coordinate of the point at s in [0, 1] along half-edge h (from its first vertex).
PtexCoord onHalfedge(const ControlMesh& m, int h, double s) {
  const int f = m.halfedgeFace(h), i = m.halfedgeCorner(h), n = m.faceSize(f);
  const int first = m.firstPtexFace(f);
  if (n == 4) {
    switch (i) {
      case 0:
        return {first, s, 0.0};
      case 1:
        return {first, 1.0, s};
      case 2:
        return {first, 1.0 - s, 1.0};
      default:
        return {first, 0.0, 1.0 - s};
    }
  }
  // Sub-face i owns the first half (its u axis), sub-face i+1 the second (its v axis).
  if (s <= 0.5) return {first + i, 2.0 * s, 0.0};
  return {first + (i + 1) % n, 0.0, 2.0 * (1.0 - s)};
}

// The ptex coordinate of corner i of face f.
PtexCoord atCorner(const ControlMesh& m, int f, int i) {
  const int first = m.firstPtexFace(f);
  if (m.faceSize(f) != 4) return {first + i, 0.0, 0.0};
  static const double kU[4] = {0, 1, 1, 0}, kV[4] = {0, 0, 1, 1};
  return {first, kU[i], kV[i]};
}

// ---------------------------------------------------------------------------------------------
// An independent evaluator: Far adaptive refinement, a patch table with Gregory end caps and a
// patch map, fed with vertices refined by Far::PrimvarRefiner.

std::unique_ptr<Far::TopologyRefiner> farRefiner(const ControlMesh& m) {
  std::vector<int> creaseVerts, cornerVerts;
  std::vector<float> creaseWeights, cornerWeights;
  for (const auto& c : m.creases()) {
    creaseVerts.insert(creaseVerts.end(), {c.v0, c.v1});
    creaseWeights.push_back(c.sharpness);
  }
  for (const auto& c : m.corners()) {
    cornerVerts.push_back(c.vertex);
    cornerWeights.push_back(c.sharpness);
  }
  Far::TopologyDescriptor d;
  d.numVertices = m.vertexCount();
  d.numFaces = m.faceCount();
  d.numVertsPerFace = m.faceSizes().data();
  d.vertIndicesPerFace = m.allFaceVertices().data();
  d.numCreases = static_cast<int>(creaseWeights.size());
  d.creaseVertexIndexPairs = creaseVerts.data();
  d.creaseWeights = creaseWeights.data();
  d.numCorners = static_cast<int>(cornerWeights.size());
  d.cornerVertexIndices = cornerVerts.data();
  d.cornerWeights = cornerWeights.data();
  d.numHoles = static_cast<int>(m.holes().size());
  d.holeIndices = m.holes().data();
  Sdc::Options sdc;
  sdc.SetVtxBoundaryInterpolation(Sdc::Options::VTX_BOUNDARY_EDGE_AND_CORNER);
  using Factory = Far::TopologyRefinerFactory<Far::TopologyDescriptor>;
  return std::unique_ptr<Far::TopologyRefiner>(
      Factory::Create(d, Factory::Options(Sdc::SCHEME_CATMARK, sdc)));
}

struct FarPoint {
  double p[3] = {0, 0, 0};
  void Clear(void* = nullptr) { p[0] = p[1] = p[2] = 0; }
  void AddWithWeight(const FarPoint& s, double w) {
    for (int k = 0; k < 3; ++k) p[k] += w * s.p[k];
  }
};

class FarEvaluator {
 public:
  FarEvaluator(const ControlMesh& m, int isolationLevel) {
    refiner_ = farRefiner(m);
    EXPECT_TRUE(refiner_);
    if (!refiner_) return;
    Far::PatchTableFactory::Options po(static_cast<unsigned>(isolationLevel));
    po.SetEndCapType(Far::PatchTableFactory::Options::ENDCAP_GREGORY_BASIS);
    po.SetPatchPrecision<double>();
    // Infinitely sharp creases and corners as exact sharp patches (as Bfr does), not isolated
    // to the last level and approximated there.
    po.useInfSharpPatch = true;
    refiner_->RefineAdaptive(po.GetRefineAdaptiveOptions());
    table_.reset(Far::PatchTableFactory::Create(*refiner_, po));

    const int refined = refiner_->GetNumVerticesTotal();
    points_.resize(static_cast<size_t>(refined + table_->GetNumLocalPoints()));
    for (int v = 0; v < m.vertexCount(); ++v)
      for (int k = 0; k < 3; ++k) points_[static_cast<size_t>(v)].p[k] = m.position(v)[k];
    Far::PrimvarRefinerReal<double> primvar(*refiner_);
    FarPoint* src = points_.data();
    for (int level = 1; level <= refiner_->GetMaxLevel(); ++level) {
      FarPoint* dst = src + refiner_->GetLevel(level - 1).GetNumVertices();
      primvar.Interpolate(level, src, dst);
      src = dst;
    }
    if (table_->GetNumLocalPoints() > 0)
      table_->GetLocalPointStencilTable<double>()->UpdateValues(points_.data(),
                                                                points_.data() + refined);
    map_ = std::make_unique<Far::PatchMap>(*table_);
  }

  int ptexFaceCount() const { return Far::PtexIndices(*refiner_).GetNumFaces(); }

  // False where Far has no patch (holes).
  bool evaluate(const PtexCoord& at, LimitPoint& out) const {
    const auto* handle = map_->FindPatch(at.face, at.u, at.v);
    if (!handle) return false;
    double w[20], wu[20], wv[20];
    table_->EvaluateBasis(*handle, at.u, at.v, w, wu, wv);
    const auto cvs = table_->GetPatchVertices(*handle);
    out = LimitPoint();
    for (int i = 0; i < cvs.size(); ++i) {
      const double* p = points_[static_cast<size_t>(cvs[i])].p;
      const Vec3 x(p[0], p[1], p[2]);
      out.P += w[i] * x;
      out.Du += wu[i] * x;
      out.Dv += wv[i] * x;
    }
    // Far's derivatives on the sub-faces of an n-gon are with respect to a sub-face of size 1/2
    // (twice those with respect to the ptex sub-face's own (u, v), which finite differences
    // confirm in DerivativesMatchFiniteDifferences).
    if (table_->GetPatchParam(*handle).NonQuadRoot()) {
      out.Du *= 0.5;
      out.Dv *= 0.5;
    }
    return true;
  }

 private:
  std::unique_ptr<Far::TopologyRefiner> refiner_;
  std::unique_ptr<Far::PatchTable> table_;
  std::unique_ptr<Far::PatchMap> map_;
  std::vector<FarPoint> points_;
};

// Compares Bfr (default options) to Far on random points and on a 3 x 3 lattice of every ptex
// face (its corners hold the extraordinary vertices); the largest differences relative to the
// mesh size, everywhere and away from ptex corners. Within about 2^-level of an extraordinary
// vertex both evaluators use approximating end patches, whose derivatives depend on the level
// (the exact ones vanish at valence 3 and diverge at valence 5 and up in ptex coordinates).
struct Difference {
  double position = 0, derivative = 0;          // everywhere
  double positionAway = 0, derivativeAway = 0;  // at least kAway from every ptex corner
  PtexCoord worst, worstDerivative;  // where the position and the derivatives differ most
  static constexpr double kAway = 1.0 / 16;
};

Difference compareWithFar(const ControlMesh& m, int farLevel, int count, unsigned seed,
                          const LimitSurfaceOptions& options = {}) {
  const LimitSurface s = makeSurface(m, options);
  const FarEvaluator far(m, farLevel);
  EXPECT_EQ(far.ptexFaceCount(), s.ptexFaceCount());
  std::vector<PtexCoord> at = randomCoords(s, count, seed);
  for (int p = 0; p < s.ptexFaceCount(); ++p) {
    if (!s.hasSurface(p)) continue;
    for (double u : {0.0, 0.5, 1.0})
      for (double v : {0.0, 0.5, 1.0}) at.push_back({p, u, v});
  }
  Difference d;
  const double scale = scaleOf(m);
  for (const PtexCoord& c : at) {
    const LimitPoint b = s.evaluate(c);
    LimitPoint f;
    EXPECT_TRUE(far.evaluate(c, f)) << "no Far patch at ptex " << c.face;
    const double dp = (b.P - f.P).norm() / scale;
    const double dd = std::max((b.Du - f.Du).norm(), (b.Dv - f.Dv).norm()) / scale;
    if (dp > d.position) d.worst = c;
    if (dd > d.derivative) d.worstDerivative = c;
    d.position = std::max(d.position, dp);
    d.derivative = std::max(d.derivative, dd);
    const double nearU = std::min(c.u, 1 - c.u), nearV = std::min(c.v, 1 - c.v);
    if (std::max(nearU, nearV) >= Difference::kAway) {
      d.positionAway = std::max(d.positionAway, dp);
      d.derivativeAway = std::max(d.derivativeAway, dd);
    }
  }
  return d;
}

std::ostream& operator<<(std::ostream& os, const Difference& d) {
  return os << "position " << d.position << " (away from corners " << d.positionAway
            << ", worst at ptex " << d.worst.face << " (" << d.worst.u << ", " << d.worst.v
            << ")), derivatives " << d.derivative << " (away " << d.derivativeAway
            << ", worst at ptex " << d.worstDerivative.face << " (" << d.worstDerivative.u << ", "
            << d.worstDerivative.v << "))";
}

// ---------------------------------------------------------------------------------------------
// Numbering

TEST(LimitSurface, PtexNumberingMatchesFarPtexIndices) {
  for (const auto& [name, m] : coreMeshes()) {
    SCOPED_TRACE(name);
    const auto refiner = farRefiner(m);
    ASSERT_TRUE(refiner);
    const Far::PtexIndices ptex(*refiner);
    const LimitSurface s = makeSurface(m);
    EXPECT_EQ(ptex.GetNumFaces(), m.ptexFaceCount());
    EXPECT_EQ(s.ptexFaceCount(), m.ptexFaceCount());
    for (int f = 0; f < m.faceCount(); ++f) {
      EXPECT_EQ(ptex.GetFaceId(f), m.firstPtexFace(f)) << "face " << f;
      const int count = m.faceSize(f) == 4 ? 1 : m.faceSize(f);
      for (int j = 0; j < count; ++j) EXPECT_EQ(m.ptexFaceOf(m.firstPtexFace(f) + j), f);
    }
  }
}

TEST(LimitSurface, KeepsItsOwnCopyOfTheMesh) {
  auto m = std::make_unique<ControlMesh>(test::build(test::cubeData()));
  const LimitSurface s = makeSurface(*m);
  const Vec3 before = s.position({0, 0.3, 0.6});
  m.reset();
  EXPECT_EQ(s.mesh().faceCount(), 6);
  EXPECT_EQ(s.position({0, 0.3, 0.6}), before);
}

// ---------------------------------------------------------------------------------------------
// 1. Bfr against Far

constexpr int kDefaultLevel = LimitSurfaceOptions{}.approxLevelSmooth;

TEST(LimitSurface, AgreesWithFarPatchTables) {
  for (const auto& [name, m] : coreMeshes()) {
    SCOPED_TRACE(name);
    // The same approximation level in both: the same patches, so agreement to rounding
    // everywhere, derivatives included. This pins down ptex numbering, sub-face orientation and
    // the derivative scale on n-gon sub-faces.
    for (int level : {6, kDefaultLevel}) {
      const Difference d = compareWithFar(m, level, 2000, 11, {level, level});
      EXPECT_LT(d.position, 1e-12) << "level " << level << ": " << d;
      EXPECT_LT(d.derivative, 1e-11) << "level " << level << ": " << d;
    }
    // Far isolating deeper (10) than Bfr (6): away from ptex corners both are the exact limit;
    // within 2^-6 of an extraordinary vertex Bfr's end patches are off by a few 1e-5 (measured
    // on the prism: 5.1e-5 in the clang-14 sanitizer build), and derivatives there depend on the
    // level.
    const Difference d = compareWithFar(m, 10, 2000, 12, {6, 6});
    EXPECT_LT(d.positionAway, 1e-12) << d;
    EXPECT_LT(d.derivativeAway, 1e-11) << d;
    EXPECT_LT(d.position, 1e-4) << d;
  }
}

TEST(LimitSurface, AgreesWithFarOnSharpFeaturesAndHoles) {
  const int k = 6;
  auto vid = [&](int i, int j) { return j * (k + 1) + i; };
  std::vector<NamedMesh> meshes;
  {
    MeshData d = jittered(test::gridData(k), 0.05, 7);
    for (int i = 0; i < k; ++i) d.creases.push_back({vid(i, 3), vid(i + 1, 3), 10.0f});
    meshes.push_back({"grid, infinitely sharp crease", test::build(d)});
  }
  {
    MeshData d = jittered(test::gridData(k), 0.05, 7);
    for (int i = 1; i < 4; ++i) d.creases.push_back({vid(i, 2), vid(i + 1, 2), 1.5f});
    meshes.push_back({"grid, semi-sharp crease", test::build(d)});
  }
  {
    MeshData d = jittered(test::gridData(k), 0.05, 7);
    d.corners.push_back({vid(4, 4), 10.0f});
    meshes.push_back({"grid, sharp corner", test::build(d)});
  }
  {
    MeshData d = jittered(test::gridData(k), 0.05, 7);
    d.holes.push_back(5 * 6 + 2);
    meshes.push_back({"grid, hole", test::build(d)});
  }
  {
    MeshData d = jittered(test::cubeData(), 0.1, 8);
    d.holes.push_back(0);
    d.creases.push_back({4, 5, 2.0f});
    meshes.push_back({"cube, hole and crease", test::build(d)});
  }
  for (const auto& [name, m] : meshes) {
    SCOPED_TRACE(name);
    for (int level : {6, 10}) {
      const Difference d = compareWithFar(m, level, 2000, 13, {level, level});
      EXPECT_LT(d.position, 1e-12) << "level " << level << ": " << d;
      EXPECT_LT(d.derivative, 1e-11) << "level " << level << ": " << d;
    }
  }
}

TEST(LimitSurface, AgreesWithFarOnExamples) {
  const auto examples = presentExamples();
  ASSERT_EQ(examples.size(), 3u);
  for (const auto& [name, m] : examples) {
    SCOPED_TRACE(name);
    const Difference same = compareWithFar(m, kDefaultLevel, 1000, 14);
    EXPECT_LT(same.position, 1e-12) << same;
    EXPECT_LT(same.derivative, 1e-11) << same;
    const Difference deep = compareWithFar(m, 10, 1000, 15, {6, 6});
    EXPECT_LT(deep.positionAway, 1e-12) << deep;
    EXPECT_LT(deep.position, 5e-5) << deep;
  }
}

// ---------------------------------------------------------------------------------------------
// 2. Bfr against Embree's subdivision geometry (quads of closed all-quad meshes)

struct EmbreeSubdivision {
  RTCDevice device = nullptr;
  RTCScene scene = nullptr;
  RTCGeometry geometry = nullptr;
  std::vector<unsigned> faces, indices;
  // xyz per vertex and 16 zero bytes at the end: Embree reads vertices with 16-byte loads, and
  // Debian's build asserts that what it reads is finite (hasValidPositions), so the padding must
  // be initialised, not merely allocated.
  std::vector<float> vertices;

  explicit EmbreeSubdivision(const ControlMesh& m) {
    device = rtcNewDevice(nullptr);
    rtcSetDeviceErrorFunction(
        device,
        [](void*, RTCError, const char* message) { ADD_FAILURE() << "Embree: " << message; },
        nullptr);
    scene = rtcNewScene(device);
    geometry = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_SUBDIVISION);
    for (int f = 0; f < m.faceCount(); ++f) faces.push_back(static_cast<unsigned>(m.faceSize(f)));
    for (int v : m.allFaceVertices()) indices.push_back(static_cast<unsigned>(v));
    vertices.assign(3 * static_cast<size_t>(m.vertexCount()) + 4, 0.0f);
    for (int v = 0; v < m.vertexCount(); ++v)
      for (int k = 0; k < 3; ++k)
        vertices[3 * static_cast<size_t>(v) + static_cast<size_t>(k)] =
            static_cast<float>(m.position(v)[k]);
    rtcSetSharedGeometryBuffer(geometry, RTC_BUFFER_TYPE_FACE, 0, RTC_FORMAT_UINT, faces.data(), 0,
                               sizeof(unsigned), faces.size());
    rtcSetSharedGeometryBuffer(geometry, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT, indices.data(),
                               0, sizeof(unsigned), indices.size());
    rtcSetSharedGeometryBuffer(geometry, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3,
                               vertices.data(), 0, 3 * sizeof(float),
                               static_cast<size_t>(m.vertexCount()));
    rtcCommitGeometry(geometry);
    rtcAttachGeometry(scene, geometry);
    rtcCommitScene(scene);
  }
  ~EmbreeSubdivision() {
    rtcReleaseGeometry(geometry);
    rtcReleaseScene(scene);
    rtcReleaseDevice(device);
  }
  EmbreeSubdivision(const EmbreeSubdivision&) = delete;
  EmbreeSubdivision& operator=(const EmbreeSubdivision&) = delete;

  LimitPoint evaluate(int face, double u, double v) const {
    float P[3], du[3], dv[3];
    rtcInterpolate1(geometry, static_cast<unsigned>(face), static_cast<float>(u),
                    static_cast<float>(v), RTC_BUFFER_TYPE_VERTEX, 0, P, du, dv, 3);
    LimitPoint out;
    out.P = Vec3(P[0], P[1], P[2]);
    out.Du = Vec3(du[0], du[1], du[2]);
    out.Dv = Vec3(dv[0], dv[1], dv[2]);
    return out;
  }
};

TEST(LimitSurface, AgreesWithEmbreeSubdivisionOnClosedQuadMeshes) {
  std::vector<NamedMesh> meshes;
  meshes.push_back({"cube", test::loadExample("cube.obj")});
  meshes.push_back({"jittered cube", test::build(jittered(test::cubeData(), 0.15, 21))});
  meshes.push_back({"torus", test::build(jittered(test::torusData(8, 6), 0.1, 22))});
  for (auto& e : presentExamples()) {
    const auto& sizes = e.mesh.faceSizes();
    if (e.mesh.boundaryLoopCount() == 0 &&
        std::all_of(sizes.begin(), sizes.end(), [](int n) { return n == 4; }))
      meshes.push_back(std::move(e));
  }
  for (const auto& [name, m] : meshes) {
    SCOPED_TRACE(name);
    const LimitSurface s = makeSurface(m);
    const EmbreeSubdivision embree(m);
    const double scale = scaleOf(m);
    // Near an extraordinary vertex Embree uses its own approximating end patches (measured here:
    // up to ~4e-5 of the size in position within 1/50 of the corner), so compare tightly away
    // from ptex corners and loosely near them.
    double worstP = 0, worstPAway = 0, worstDAway = 0;
    for (const PtexCoord& c : randomCoords(s, 3000, 23)) {
      // All-quad: ptex face == base face == Embree primitive.
      const LimitPoint b = s.evaluate(c);
      const LimitPoint e = embree.evaluate(c.face, c.u, c.v);
      const double dp = (b.P - e.P).norm() / scale;
      worstP = std::max(worstP, dp);
      if (std::max(std::min(c.u, 1 - c.u), std::min(c.v, 1 - c.v)) >= Difference::kAway) {
        worstPAway = std::max(worstPAway, dp);
        worstDAway =
            std::max({worstDAway, (b.Du - e.Du).norm() / scale, (b.Dv - e.Dv).norm() / scale});
      }
    }
    EXPECT_LT(worstPAway, 1e-6);  // Embree evaluates in single precision
    EXPECT_LT(worstDAway, 1e-5);
    EXPECT_LT(worstP, 1e-4);
  }
}

// ---------------------------------------------------------------------------------------------
// 3. Derivatives against finite differences

TEST(LimitSurface, DerivativesMatchFiniteDifferences) {
  auto meshes = coreMeshes();
  for (auto& e : presentExamples()) meshes.push_back(std::move(e));
  for (const auto& [name, m] : meshes) {
    SCOPED_TRACE(name);
    const LimitSurface s = makeSurface(m);
    const double h = 1e-5, h2 = 1e-4;
    double worst1 = 0, worst2 = 0;
    // Away from ptex corners: near an extraordinary vertex Bfr's innermost patches (the
    // approximation level) are only tangent-continuous, which finite differences would see.
    for (const PtexCoord& c : randomCoords(s, 500, 31, 0.05, 0.95)) {
      const LimitPoint p = s.evaluateSecondOrder(c);
      const double scale = std::max({p.Du.norm(), p.Dv.norm(), 1e-3 * scaleOf(m)});
      auto at = [&](double du, double dv) { return PtexCoord{c.face, c.u + du, c.v + dv}; };
      const Vec3 fdU = (s.position(at(h, 0)) - s.position(at(-h, 0))) / (2 * h);
      const Vec3 fdV = (s.position(at(0, h)) - s.position(at(0, -h))) / (2 * h);
      worst1 = std::max({worst1, (fdU - p.Du).norm() / scale, (fdV - p.Dv).norm() / scale});

      const Vec3 fdUU = (s.position(at(h2, 0)) - 2 * p.P + s.position(at(-h2, 0))) / (h2 * h2);
      const Vec3 fdVV = (s.position(at(0, h2)) - 2 * p.P + s.position(at(0, -h2))) / (h2 * h2);
      const Vec3 fdUV = (s.position(at(h2, h2)) - s.position(at(h2, -h2)) -
                         s.position(at(-h2, h2)) + s.position(at(-h2, -h2))) /
                        (4 * h2 * h2);
      const double scale2 = std::max({p.Duu.norm(), p.Dvv.norm(), p.Duv.norm(), scale});
      worst2 = std::max({worst2, (fdUU - p.Duu).norm() / scale2, (fdVV - p.Dvv).norm() / scale2,
                         (fdUV - p.Duv).norm() / scale2});
      // The first-order evaluation agrees with the second-order one.
      const LimitPoint q = s.evaluate(c);
      EXPECT_LT((q.P - p.P).norm(), 1e-12 * scaleOf(m));
      EXPECT_LT((q.Du - p.Du).norm() + (q.Dv - p.Dv).norm(), 1e-12 * scale);
      EXPECT_EQ(q.Duu, Vec3::Zero());
    }
    EXPECT_LT(worst1, 1e-7);
    EXPECT_LT(worst2, 1e-4);
  }
}

// ---------------------------------------------------------------------------------------------
// 4. Boundaries, creases, holes

// Uniform cubic B-spline segment between b1 and b2 at t, and its derivative.
Vec3 bspline(const Vec3& b0, const Vec3& b1, const Vec3& b2, const Vec3& b3, double t) {
  const double s = 1 - t;
  return (s * s * s * b0 + (3 * t * t * t - 6 * t * t + 4) * b1 +
          (-3 * t * t * t + 3 * t * t + 3 * t + 1) * b2 + t * t * t * b3) /
         6.0;
}
Vec3 bsplineDerivative(const Vec3& b0, const Vec3& b1, const Vec3& b2, const Vec3& b3, double t) {
  const double s = 1 - t;
  return (-3 * s * s * b0 + (9 * t * t - 12 * t) * b1 + (-9 * t * t + 6 * t + 3) * b2 +
          3 * t * t * b3) /
         6.0;
}

// The open B-spline curve Catmull-Clark gives a boundary or an infinitely sharp crease whose two
// ends are corners: phantom control points 2 b_0 - b_1 at each end. Point on segment i at t.
struct CornerEndedCurve {
  std::vector<Vec3> b;  // with the phantom points
  explicit CornerEndedCurve(const std::vector<Vec3>& points) {
    b.push_back(2 * points.front() - points[1]);
    b.insert(b.end(), points.begin(), points.end());
    b.push_back(2 * points.back() - points[points.size() - 2]);
  }
  Vec3 at(size_t i, double t) const { return bspline(b[i], b[i + 1], b[i + 2], b[i + 3], t); }
  Vec3 tangent(size_t i, double t) const {
    return bsplineDerivative(b[i], b[i + 1], b[i + 2], b[i + 3], t);
  }
};

// A grid whose vertices all move in z (interior ones randomly), so boundary curves and creases
// depend on the right vertices only.
MeshData bumpyGrid(int k, unsigned seed) {
  MeshData d = test::gridData(k);
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> z(-0.3, 0.3);
  for (auto& p : d.positions) p.z() = z(rng);
  return d;
}

TEST(LimitSurface, OpenGridInterpolatesCornersAndBoundaryIsBSpline) {
  const int k = 5;
  const ControlMesh m = test::build(bumpyGrid(k, 41));
  const LimitSurface s = makeSurface(m);
  auto vid = [&](int i, int j) { return j * (k + 1) + i; };
  auto fid = [&](int i, int j) { return j * k + i; };  // all quads: ptex face = face

  // Corner rule: the limit passes through the four corner vertices.
  EXPECT_LT((s.position({fid(0, 0), 0, 0}) - m.position(vid(0, 0))).norm(), 1e-12);
  EXPECT_LT((s.position({fid(k - 1, 0), 1, 0}) - m.position(vid(k, 0))).norm(), 1e-12);
  EXPECT_LT((s.position({fid(k - 1, k - 1), 1, 1}) - m.position(vid(k, k))).norm(), 1e-12);
  EXPECT_LT((s.position({fid(0, k - 1), 0, 1}) - m.position(vid(0, k))).norm(), 1e-12);

  // The bottom boundary (v = 0 on the faces of row 0) and the left one (u = 0 on column 0).
  std::vector<Vec3> bottom, left;
  for (int i = 0; i <= k; ++i) bottom.push_back(m.position(vid(i, 0)));
  for (int j = 0; j <= k; ++j) left.push_back(m.position(vid(0, j)));
  const CornerEndedCurve bottomCurve(bottom), leftCurve(left);
  double worst = 0;
  for (int i = 0; i < k; ++i)
    for (double t : {0.0, 0.1, 0.37, 0.5, 0.81, 1.0}) {
      const LimitPoint pb = s.evaluate({fid(i, 0), t, 0});
      const LimitPoint pl = s.evaluate({fid(0, i), 0, t});
      worst = std::max({worst, (pb.P - bottomCurve.at(size_t(i), t)).norm(),
                        (pl.P - leftCurve.at(size_t(i), t)).norm(),
                        (pb.Du - bottomCurve.tangent(size_t(i), t)).norm(),
                        (pl.Dv - leftCurve.tangent(size_t(i), t)).norm()});
    }
  EXPECT_LT(worst, 1e-10);
  // And the boundary is not the interior: moving an interior vertex does not move it, but it
  // moves the surface inside (the check above can fail).
  MeshData moved = bumpyGrid(k, 41);
  moved.positions[size_t(vid(1, 1))].z() += 1.0;
  const LimitSurface s2 = makeSurface(test::build(moved));
  EXPECT_LT((s2.position({fid(0, 0), 0.4, 0}) - s.position({fid(0, 0), 0.4, 0})).norm(), 1e-12);
  EXPECT_GT((s2.position({fid(0, 0), 0.4, 0.5}) - s.position({fid(0, 0), 0.4, 0.5})).norm(), 0.01);
}

TEST(LimitSurface, InfinitelySharpCreaseIsTheBSplineOfItsVertices) {
  const int k = 6, row = 3;
  auto vid = [&](int i, int j) { return j * (k + 1) + i; };
  auto fid = [&](int i, int j) { return j * k + i; };
  MeshData d = bumpyGrid(k, 42);
  for (int i = 0; i < k; ++i) d.creases.push_back({vid(i, row), vid(i + 1, row), 10.0f});
  const ControlMesh m = test::build(d);
  const LimitSurface s = makeSurface(m);
  std::vector<Vec3> creaseVerts;
  for (int i = 0; i <= k; ++i) creaseVerts.push_back(m.position(vid(i, row)));
  // The crease meets the boundary at vertices with three sharp edges: corners.
  const CornerEndedCurve curve(creaseVerts);
  double worst = 0;
  for (int i = 0; i < k; ++i)
    for (double t : {0.0, 0.2, 0.5, 0.77, 1.0}) {
      const Vec3 expected = curve.at(size_t(i), t);
      worst = std::max({worst, (s.position({fid(i, row - 1), t, 1}) - expected).norm(),
                        (s.position({fid(i, row), t, 0}) - expected).norm()});
    }
  EXPECT_LT(worst, 1e-9);

  // Without the crease the surface does not pass through that curve.
  const LimitSurface smooth = makeSurface(test::build(bumpyGrid(k, 42)));
  EXPECT_GT((smooth.position({fid(2, row), 0.5, 0}) - curve.at(2, 0.5)).norm(), 1e-3);
}

TEST(LimitSurface, SharpCornerInterpolatesItsVertex) {
  const int k = 6;
  auto vid = [&](int i, int j) { return j * (k + 1) + i; };
  auto fid = [&](int i, int j) { return j * k + i; };
  MeshData d = bumpyGrid(k, 44);
  d.corners.push_back({vid(3, 3), 10.0f});
  const ControlMesh m = test::build(d);
  const LimitSurface s = makeSurface(m);
  const Vec3 corner = m.position(vid(3, 3));
  // The four faces around the vertex reach it at their corners 2, 3, 0 and 1.
  for (const PtexCoord& c : {PtexCoord{fid(2, 2), 1, 1}, PtexCoord{fid(3, 2), 0, 1},
                             PtexCoord{fid(3, 3), 0, 0}, PtexCoord{fid(2, 3), 1, 0}})
    EXPECT_LT((s.position(c) - corner).norm(), 1e-12);
  const LimitSurface smooth = makeSurface(test::build(bumpyGrid(k, 44)));
  EXPECT_GT((smooth.position({fid(3, 3), 0, 0}) - corner).norm(), 1e-3);
}

TEST(LimitSurface, CreasedCubeLoopIsAPeriodicBSpline) {
  MeshData d = jittered(test::cubeData(), 0.1, 43);
  // Face 1 is the top (4 5 6 7); crease its four edges: every vertex of the loop has two sharp
  // edges, the crease rule, so the loop's limit is the closed B-spline of its four vertices.
  const int loop[4] = {4, 5, 6, 7};
  for (int i = 0; i < 4; ++i) d.creases.push_back({loop[i], loop[(i + 1) % 4], 10.0f});
  const ControlMesh m = test::build(d);
  const LimitSurface s = makeSurface(m);
  auto p = [&](int i) { return m.position(loop[(i + 4) % 4]); };
  double worst = 0;
  // Edge i of face 1 runs from loop[i] to loop[i+1].
  for (int i = 0; i < 4; ++i)
    for (double t : {0.0, 0.3, 0.5, 0.9}) {
      const Vec3 expected = bspline(p(i - 1), p(i), p(i + 1), p(i + 2), t);
      const int h = m.faceOffset(1) + i;
      worst = std::max(worst, (s.position(onHalfedge(m, h, t)) - expected).norm());
      // The face across the crease reaches the same curve.
      worst = std::max(worst, (s.position(onHalfedge(m, m.twin(h), 1 - t)) - expected).norm());
    }
  EXPECT_LT(worst, 1e-9);
}

TEST(LimitSurface, HolesHaveNoSurface) {
  MeshData d = test::pentagonalPrismData();
  d.holes = {0, 3};  // a pentagon (five ptex faces) and a quad
  const ControlMesh m = test::build(d);
  const LimitSurface s = makeSurface(m);
  int without = 0;
  for (int p = 0; p < s.ptexFaceCount(); ++p) {
    const bool hole = m.isHole(m.ptexFaceOf(p));
    EXPECT_EQ(s.hasSurface(p), !hole) << "ptex " << p;
    without += hole ? 1 : 0;
    if (!hole) {
      EXPECT_TRUE(s.evaluate({p, 0.5, 0.5}).P.allFinite());
    }
  }
  EXPECT_EQ(without, 6);
}

TEST(LimitSurfaceDeathTest, EvaluatingAHoleIsACheckedError) {
  GTEST_FLAG_SET(death_test_style, "threadsafe");  // oneTBB's workers already run
  MeshData d = test::cubeData();
  d.holes = {2};
  const LimitSurface s = makeSurface(test::build(d));
  EXPECT_DEATH((void)s.evaluate({2, 0.5, 0.5}), "hole");
  EXPECT_DEATH((void)s.position({6, 0.5, 0.5}), "out of range");
  EXPECT_DEATH((void)s.position({1, std::nan(""), 0.5}), "non-finite");
}

// ---------------------------------------------------------------------------------------------
// 4b. Valence-2 interior vertices (OpenSubdiv 3.5.0 mis-builds some of their faces)

// Splits quad `face` (a b c d) along a chain of `count` new vertices from a to c, lifted off the
// face by `lift`: faces (a b c x_n .. x_1) and (a x_1 .. x_n c d). Every new vertex is interior
// with two faces that share both its edges. Returns the new vertices.
std::vector<int> splitWithValence2Chain(MeshData& d, int face, int count, double lift) {
  const int first = 4 * face;  // all-quad input
  const int a = d.faceVertices[size_t(first)], b = d.faceVertices[size_t(first + 1)],
            c = d.faceVertices[size_t(first + 2)], dd = d.faceVertices[size_t(first + 3)];
  const Vec3 pa = d.positions[size_t(a)], pc = d.positions[size_t(c)];
  const Vec3 normal =
      (pc - pa).cross(d.positions[size_t(dd)] - d.positions[size_t(b)]).normalized();
  std::vector<int> xs;
  for (int t = 1; t <= count; ++t) {
    xs.push_back(int(d.positions.size()));
    d.positions.push_back(pa + (pc - pa) * (double(t) / (count + 1)) + lift * normal);
  }
  std::vector<int> upper = {a, b, c}, lower = {a};
  upper.insert(upper.end(), xs.rbegin(), xs.rend());
  lower.insert(lower.end(), xs.begin(), xs.end());
  lower.insert(lower.end(), {c, dd});
  // Replace the quad by the upper face (moving later faces) and append the lower one.
  d.faceVertices.erase(d.faceVertices.begin() + first, d.faceVertices.begin() + first + 4);
  d.faceVertices.insert(d.faceVertices.begin() + first, upper.begin(), upper.end());
  d.faceSizes[size_t(face)] = int(upper.size());
  d.faceVertices.insert(d.faceVertices.end(), lower.begin(), lower.end());
  d.faceSizes.push_back(int(lower.size()));
  return xs;
}

// Valence-2 interior vertices in a curved open grid (at a corner face, a boundary face and an
// interior face) and in a closed cube, alone and with sharp features around them.
std::vector<NamedMesh> valence2Meshes() {
  const int k = 4;
  std::vector<NamedMesh> out;
  const std::pair<const char*, int> places[] = {
      {"corner face", 0}, {"boundary face", 1}, {"interior face", 5}};
  const char* features[] = {"nothing",           "semi-sharp edge at c", "sharp edge at c",
                            "semi-sharp dart",   "semi-sharp crease",    "sharp crease",
                            "sharp corner at x", "sharp corner at a",    "hole beside",
                            "hole in the split"};
  for (const auto& [place, face] : places)
    for (int chain : {1, 2})
      for (const char* feature : features) {
        MeshData d = bumpyGrid(k, 71);
        const int a = d.faceVertices[size_t(4 * face)], c = d.faceVertices[size_t(4 * face + 2)];
        const std::vector<int> xs = splitWithValence2Chain(d, face, chain, 0.05);
        const std::string f = feature;
        if (f == "semi-sharp edge at c") d.creases.push_back({c, c + 1, 2.0f});
        if (f == "sharp edge at c") d.creases.push_back({c, c + 1, 10.0f});
        if (f == "semi-sharp dart") d.creases.push_back({a, xs[0], 2.0f});
        if (f == "semi-sharp crease" || f == "sharp crease") {
          const float s = f == "sharp crease" ? 10.0f : 2.0f;
          std::vector<int> path = {a};
          path.insert(path.end(), xs.begin(), xs.end());
          path.push_back(c);
          for (size_t i = 0; i + 1 < path.size(); ++i)
            d.creases.push_back({path[i], path[i + 1], s});
        }
        if (f == "sharp corner at x") d.corners.push_back({xs[0], 10.0f});
        if (f == "sharp corner at a") d.corners.push_back({a, 10.0f});
        if (f == "hole beside") d.holes.push_back(face + k);
        if (f == "hole in the split") d.holes.push_back(face);
        out.push_back({std::string(place) + ", chain of " + std::to_string(chain) + ", " + f,
                       test::build(d)});
      }
  for (const char* feature : {"nothing", "semi-sharp edge at c", "sharp crease"}) {
    MeshData d = jittered(test::cubeData(), 0.1, 72);
    const int a = d.faceVertices[0], c = d.faceVertices[2];
    const std::vector<int> xs = splitWithValence2Chain(d, 0, 1, -0.2);
    const std::string f = feature;
    if (f == "semi-sharp edge at c") d.creases.push_back({c, 6, 2.0f});
    if (f == "sharp crease")
      d.creases.insert(d.creases.end(), {{a, xs[0], 10.0f}, {xs[0], c, 10.0f}});
    out.push_back({"cube, " + f, test::build(d)});
  }
  return out;
}

TEST(LimitSurface, Valence2InteriorVerticesAgreeWithFar) {
  for (const auto& [name, m] : valence2Meshes()) {
    SCOPED_TRACE(name);
    // Far's patch tables are an independent construction (no Bfr::IrregularPatchBuilder). Away
    // from ptex corners both give the exact limit (measured: 2.4e-16 of the size, derivatives
    // 2.3e-15); near the extraordinary vertices their end patches differ (measured: 2.0e-6).
    const Difference d = compareWithFar(m, 10, 1000, 73);
    EXPECT_LT(d.positionAway, 1e-12) << d;
    EXPECT_LT(d.derivativeAway, 1e-11) << d;
    EXPECT_LT(d.position, 2e-5) << d;
  }
}

// The mesh of the crash report's kind: a valence-2 interior vertex on a face at the boundary,
// next to a semi-sharp edge. OpenSubdiv 3.5.0's Bfr dropped the edge's sharpness from that face
// and read uninitialised vertex indices (a crash in Vtr::Level::findEdge, depending on the run).
TEST(LimitSurface, Valence2NextToBoundaryAndCreaseMatchesFar) {
  const auto m = mesh::readObj(test::assetPath("meshes/valence2_boundary_crease.obj"));
  ASSERT_TRUE(m.ok()) << m.error().message;
  for (int run = 0; run < 20; ++run) {
    const Difference d = compareWithFar(*m, 10, 300, 74 + unsigned(run));
    ASSERT_LT(d.positionAway, 1e-12) << d;
    ASSERT_LT(d.position, 2e-5) << d;
  }
}

// A valence-2 dart (one infinitely sharp edge at an interior vertex with two faces) makes
// OpenSubdiv 3.5.0 write past its arrays (Far::PatchBuilder); it is refused, naming the vertex.
// Two sharp edges there (a crease) and semi-sharp darts evaluate (Valence2...AgreeWithFar).
TEST(LimitSurface, RefusesValence2DartsNamingTheVertex) {
  const std::string path = test::assetPath("meshes/valence2_dart.obj").string();
  const auto m = mesh::readObj(path);
  ASSERT_TRUE(m.ok()) << m.error().message;
  const auto s = LimitSurface::create(*m);
  ASSERT_FALSE(s.ok());
  EXPECT_EQ(s.error().message,
            path +
                ": vertex 26 (line 27): valence-2 interior vertex with a single infinitely sharp "
                "edge (a dart); OpenSubdiv 3.5.0 cannot evaluate this configuration");

  // The same on a boundary face and in a closed cube; without the sharp edge it evaluates.
  for (int face : {0, 1}) {
    MeshData d = bumpyGrid(4, 75);
    const int a = d.faceVertices[size_t(4 * face)];
    const int x = splitWithValence2Chain(d, face, 1, 0.05)[0];
    EXPECT_TRUE(LimitSurface::create(test::build(d)).ok());
    d.creases.push_back({a, x, 10.0f});
    const auto refused = LimitSurface::create(test::build(d));
    ASSERT_FALSE(refused.ok());
    EXPECT_NE(refused.error().message.find("vertex 26: valence-2"), std::string::npos)
        << refused.error().message;
  }
  MeshData cube = test::cubeData();
  const int x = splitWithValence2Chain(cube, 0, 1, -0.2)[0];
  cube.creases.push_back({cube.faceVertices[2], x, 10.0f});
  EXPECT_FALSE(LimitSurface::create(test::build(cube)).ok());
}

// ---------------------------------------------------------------------------------------------
// 5. Thread safety

TEST(LimitSurface, ParallelBatchIsBitIdenticalToSerial) {
  const ControlMesh m = test::build(jittered(test::pentagonalPrismData(), 0.1, 51));
  const LimitSurface s = makeSurface(m);
  const std::vector<PtexCoord> at = randomCoords(s, 100000, 52);
  std::vector<LimitPoint> batch(at.size());
  s.evaluate(at, batch);
  size_t mismatches = 0;
  for (size_t i = 0; i < at.size(); ++i) {
    const LimitPoint one = s.evaluate(at[i]);
    if (std::memcmp(one.P.data(), batch[i].P.data(), sizeof(Vec3)) != 0 ||
        std::memcmp(one.Du.data(), batch[i].Du.data(), sizeof(Vec3)) != 0 ||
        std::memcmp(one.Dv.data(), batch[i].Dv.data(), sizeof(Vec3)) != 0)
      ++mismatches;
  }
  EXPECT_EQ(mismatches, 0u);
}

// ---------------------------------------------------------------------------------------------
// 6. Continuity across ptex edges

TEST(LimitSurface, ContinuousAcrossEdgesSpokesAndCorners) {
  auto meshes = coreMeshes();
  for (auto& e : presentExamples()) meshes.push_back(std::move(e));
  for (const auto& [name, m] : meshes) {
    SCOPED_TRACE(name);
    const LimitSurface s = makeSurface(m);
    const double tol = 1e-9 * scaleOf(m);
    double worstEdge = 0, worstSpoke = 0, worstCorner = 0, worstNormal = 0;
    int edges = 0, spokes = 0;
    for (int h = 0; h < m.halfedgeCount(); ++h) {
      const int t = m.twin(h);
      if (t < 0 || t < h) continue;
      ++edges;
      for (double a : {0.0, 0.13, 0.5, 0.71, 1.0}) {
        const LimitPoint p = s.evaluate(onHalfedge(m, h, a));
        const LimitPoint q = s.evaluate(onHalfedge(m, t, 1 - a));
        worstEdge = std::max(worstEdge, (p.P - q.P).norm());
        // Tangent-plane continuity, away from the ends where the normal may vanish.
        if (a > 0 && a < 1) worstNormal = std::max(worstNormal, (p.normal() - q.normal()).norm());
      }
    }
    for (int f = 0; f < m.faceCount(); ++f) {
      const int n = m.faceSize(f);
      if (n == 4) continue;
      const int first = m.firstPtexFace(f);
      const Vec3 centre = s.position({first, 1, 1});
      for (int j = 0; j < n; ++j) {
        ++spokes;
        // The spoke from the midpoint of edge j to the centre: u = 1 of sub-face j, v = 1 of j+1.
        for (double a : {0.0, 0.3, 0.5, 0.9, 1.0}) {
          const LimitPoint p = s.evaluate({first + j, 1, a});
          const LimitPoint q = s.evaluate({first + (j + 1) % n, a, 1});
          worstSpoke = std::max(worstSpoke, (p.P - q.P).norm());
          if (a < 1) worstNormal = std::max(worstNormal, (p.normal() - q.normal()).norm());
        }
        worstCorner = std::max(worstCorner, (s.position({first + j, 1, 1}) - centre).norm());
      }
    }
    for (int v = 0; v < m.vertexCount(); ++v) {
      const auto ring = m.vertexRing(v);
      if (ring.empty()) continue;
      const Vec3 p0 = s.position(atCorner(m, m.halfedgeFace(ring[0]), m.halfedgeCorner(ring[0])));
      for (int h : ring)
        worstCorner =
            std::max(worstCorner,
                     (s.position(atCorner(m, m.halfedgeFace(h), m.halfedgeCorner(h))) - p0).norm());
    }
    EXPECT_GT(edges, 0);
    EXPECT_LT(worstEdge, tol);
    EXPECT_LT(worstSpoke, tol);
    EXPECT_LT(worstCorner, tol);
    EXPECT_LT(worstNormal, 1e-6);
    if (name == "prism" || name == "pyramid") {
      EXPECT_GT(spokes, 0);
    }
  }
}

// ---------------------------------------------------------------------------------------------
// Normals, options, refusal

TEST(LimitSurface, NormalsPointOutward) {
  {
    const ControlMesh m = test::build(test::cubeData());
    const LimitSurface s = makeSurface(m);
    for (const PtexCoord& c : randomCoords(s, 1000, 61)) {
      const LimitPoint p = s.evaluate(c);
      EXPECT_GT(p.normal().dot(p.P.normalized()), 0.5);
      EXPECT_NEAR(p.normal().norm(), 1.0, 1e-12);
    }
  }
  {
    const ControlMesh m = test::build(test::torusData(12, 8));
    const LimitSurface s = makeSurface(m);
    for (const PtexCoord& c : randomCoords(s, 1000, 62)) {
      const LimitPoint p = s.evaluate(c);
      const Vec3 axis = Vec3(p.P.x(), p.P.y(), 0).normalized() * 2.0;  // tube centre, R = 2
      EXPECT_GT(p.normal().dot((p.P - axis).normalized()), 0.9);
    }
  }
  {
    const ControlMesh m = test::build(test::pyramidData());
    const LimitSurface s = makeSurface(m);
    const Vec3 inside(0, 0, 0.5);
    for (const PtexCoord& c : randomCoords(s, 1000, 63)) {
      const LimitPoint p = s.evaluate(c);
      EXPECT_GT(p.normal().dot(p.P - inside), 0.0);
    }
  }
  LimitPoint degenerate;
  degenerate.Du = Vec3(1, 0, 0);
  EXPECT_EQ(degenerate.normal(), Vec3::Zero());
  degenerate.Dv = Vec3(2, 0, 0);
  EXPECT_EQ(degenerate.normal(), Vec3::Zero());
}

TEST(LimitSurface, ApproximationLevelMattersNearExtraordinaryVertices) {
  // Bfr's default smooth level (2) is visibly off next to the cube's valence-3 corners; the
  // default options here (level 10) agree with a deeper Far evaluation. Guards the options
  // plumbing.
  const ControlMesh m = test::build(test::cubeData());
  const LimitSurface coarse = makeSurface(m, {.approxLevelSmooth = 2, .approxLevelSharp = 2});
  const LimitSurface fine = makeSurface(m);
  const PtexCoord c{0, 0.03, 0.04};
  EXPECT_GT((coarse.position(c) - fine.position(c)).norm(), 1e-5);
}

TEST(LimitSurface, RefusesBadOptionsNamingTheMesh) {
  const auto m = mesh::ControlMesh::create(test::cubeData(), "box.obj");
  ASSERT_TRUE(m.ok());
  for (int level : {0, 11, 12}) {
    auto s = LimitSurface::create(*m, {.approxLevelSmooth = level, .approxLevelSharp = 6});
    ASSERT_FALSE(s.ok());
    EXPECT_NE(s.error().message.find("box.obj"), std::string::npos) << s.error().message;
  }
}

// A mesh whose surface would need more than the limit is refused before anything is built,
// naming the need and the limit; what fits is accepted. (Valence 10,000, through Far, needs
// 3.3 GB; through Bfr it would have needed over 100 GB.)
TEST(LimitSurface, RefusesAMeshThatWouldExceedTheMemoryLimit) {
  const auto cone = mesh::ControlMesh::create(mesh::bipyramidMeshData(10000), "cone.obj");
  ASSERT_TRUE(cone.ok());
  auto refused = LimitSurface::create(*cone, {.memoryLimitBytes = size_t(64e6)});
  ASSERT_FALSE(refused.ok());
  const std::string& message = refused.error().message;
  for (const char* says : {"cone.obj", "20000 faces", "64 MB", "refused before allocating"})
    EXPECT_NE(message.find(says), std::string::npos) << says << " in " << message;

  const auto small = mesh::ControlMesh::create(mesh::bipyramidMeshData(100), "small.obj");
  ASSERT_TRUE(small.ok());
  EXPECT_FALSE(LimitSurface::create(*small, {.memoryLimitBytes = size_t(5e5)}).ok());
  EXPECT_TRUE(LimitSurface::create(*small, {.memoryLimitBytes = size_t(64e6)}).ok());
  // Through Bfr (no faces left to Far) the same cone's estimate grows with the valence squared.
  EXPECT_FALSE(
      LimitSurface::create(*small, {.farAboveValence = 1000, .memoryLimitBytes = size_t(5e6)})
          .ok());
}

// Without a limit of its own the surface takes what the process can allocate: a 10,000-face
// mesh's estimate is refused under a 1 MB limit and fits the machine.
TEST(LimitSurface, RefusesByFaceCountWhenNoVertexIsToBlame) {
  const auto grid = mesh::ControlMesh::create(mesh::torusMeshData(100, 100, 3.0, 1.0), "big.obj");
  ASSERT_TRUE(grid.ok());
  auto refused = LimitSurface::create(*grid, {.memoryLimitBytes = size_t(1e6)});
  ASSERT_FALSE(refused.ok());
  EXPECT_NE(refused.error().message.find("10000 faces"), std::string::npos)
      << refused.error().message;
  EXPECT_TRUE(LimitSurface::create(*grid).ok());
}

// A cylinder closed by two fans of `valence` triangles (a vertex of that valence at each end),
// with two rings of quads between them: the fans' faces are at a high valence, the quads not.
MeshData cappedCylinderData(int valence) {
  MeshData d;
  const int K = valence;
  for (int ring = 0; ring < 3; ++ring)
    for (int i = 0; i < K; ++i) {
      const double a = 2 * M_PI * i / K;
      d.positions.push_back({std::cos(a), std::sin(a), 1.0 - ring});
    }
  const int top = 3 * K, bottom = 3 * K + 1;
  d.positions.push_back({0.0, 0.0, 1.6});
  d.positions.push_back({0.0, 0.0, -1.6});
  for (int i = 0; i < K; ++i) {
    const int next = (i + 1) % K;
    d.faceVertices.insert(d.faceVertices.end(), {i, next, top});
    d.faceSizes.push_back(3);
    for (int r = 0; r < 2; ++r) {
      d.faceVertices.insert(d.faceVertices.end(),
                            {r * K + i, (r + 1) * K + i, (r + 1) * K + next, r * K + next});
      d.faceSizes.push_back(4);
    }
    d.faceVertices.insert(d.faceVertices.end(), {2 * K + next, 2 * K + i, bottom});
    d.faceSizes.push_back(3);
  }
  return d;
}

// Far's shared refinement (faces at a vertex of valence above farAboveValence) gives Bfr's
// surface: the same B-spline patches away from the vertex (measured 7.6e-15, derivatives
// 6.5e-13), and next to it end patches that approximate the limit as Bfr's do.
TEST(LimitSurface, FarAtHighValenceAgreesWithBfr) {
  const ControlMesh m = test::build(cappedCylinderData(100));
  const LimitSurface far = makeSurface(m);
  const LimitSurface bfr = makeSurface(m, {.farAboveValence = 1000});
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  double away = 0.0, awayDerivative = 0.0, near = 0.0;
  int nearSamples = 0;
  for (int f = 0; f < m.faceCount(); ++f) {
    if (m.faceSize(f) != 3) continue;
    for (int j = 0; j < 3; ++j)
      for (int k = 0; k < 20; ++k) {
        // Sub-face 2 has the apex at (0, 0); half its samples go near it.
        const double scale = j == 2 && k % 2 ? 1e-3 : 1.0;
        const PtexCoord at{m.firstPtexFace(f) + j, scale * unit(rng), scale * unit(rng)};
        const LimitPoint a = far.evaluateSecondOrder(at), b = bfr.evaluateSecondOrder(at);
        const double dp = (a.P - b.P).norm();
        const double dd =
            std::max({(a.Du - b.Du).norm(), (a.Dv - b.Dv).norm(), (a.Duu - b.Duu).norm(),
                      (a.Duv - b.Duv).norm(), (a.Dvv - b.Dvv).norm()});
        if (j == 2 && std::max(at.u, at.v) < 1.0 / 64) {
          near = std::max(near, dp);
          ++nearSamples;
        } else {
          away = std::max(away, dp);
          awayDerivative = std::max(awayDerivative, dd);
        }
      }
  }
  EXPECT_GT(nearSamples, 100);
  EXPECT_LT(away, 1e-9);
  EXPECT_LT(awayDerivative, 1e-6);  // second derivatives included
  // Both end patches approximate the limit there (see FarPatches): measured 1.7e-3 apart on a
  // mesh 3.2 across.
  EXPECT_LT(near, 3e-3);
}

// Where a fan's triangles (Far) meet the quads (Bfr), both sides give the same points.
TEST(LimitSurface, FarAndBfrFacesMeetWithoutAGap) {
  const int K = 100;
  const ControlMesh m = test::build(cappedCylinderData(K));
  const LimitSurface s = makeSurface(m);
  double gap = 0.0;
  for (int i = 0; i < K; ++i) {
    const int fan = 4 * i, quad = 4 * i + 1;  // (i, next, top) and (i, ring 1 i, ring 1 next, next)
    ASSERT_EQ(m.faceSize(fan), 3);
    ASSERT_EQ(m.faceSize(quad), 4);
    for (double t : {0.0, 0.1, 0.37, 0.5, 0.81, 1.0}) {
      // On the triangle, edge 0 (i -> next): sub-face 0 from i to the midpoint, then sub-face 1
      // along its incoming edge. On the quad, its edge 0 -> 3 (i -> next) is u = 0.
      const PtexCoord onFan = t <= 0.5 ? PtexCoord{m.firstPtexFace(fan), 2 * t, 0.0}
                                       : PtexCoord{m.firstPtexFace(fan) + 1, 0.0, 2 * (1 - t)};
      const PtexCoord onQuad{m.firstPtexFace(quad), 0.0, t};
      gap = std::max(gap, (s.position(onFan) - s.position(onQuad)).norm());
    }
  }
  EXPECT_LT(gap, 1e-9);
}

TEST(LimitSurface, IgnoresUnusedVertices) {
  MeshData d = test::cubeData();
  d.positions.push_back({100, 100, 100});
  const LimitSurface with = makeSurface(test::build(d));
  const LimitSurface without = makeSurface(test::build(test::cubeData()));
  for (int p = 0; p < 6; ++p)
    EXPECT_LT((with.position({p, 0.2, 0.7}) - without.position({p, 0.2, 0.7})).norm(), 1e-12);
}

TEST(LimitSurface, ClampsParametersToTheUnitSquare) {
  const LimitSurface s = makeSurface(test::build(test::pentagonalPrismData()));
  EXPECT_EQ(s.position({3, -0.5, 1.5}), s.position({3, 0.0, 1.0}));
  EXPECT_EQ(s.position({7, 2.0, 0.5}), s.position({7, 1.0, 0.5}));
}

}  // namespace
}  // namespace aspect::subd
