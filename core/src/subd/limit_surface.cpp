#include "aspect/subd/limit_surface.h"

#include <opensubdiv/bfr/refinerSurfaceFactory.h>
#include <opensubdiv/bfr/surface.h>
#include <opensubdiv/bfr/surfaceFactoryCache.h>
#include <opensubdiv/far/error.h>
#include <opensubdiv/far/patchMap.h>
#include <opensubdiv/far/patchTable.h>
#include <opensubdiv/far/patchTableFactory.h>
#include <opensubdiv/far/primvarRefiner.h>
#include <opensubdiv/far/topologyDescriptor.h>
#include <opensubdiv/far/topologyRefinerFactory.h>
#include <opensubdiv/sdc/crease.h>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <mutex>
#include <optional>
#include <shared_mutex>
#include <string>
#include <vector>

#include "aspect/util/check.h"
#include "aspect/util/log.h"
#include "aspect/util/memory.h"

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

std::unique_ptr<osd::Far::TopologyRefiner> createRefiner(const osd::Far::TopologyDescriptor& desc,
                                                         const osd::Sdc::Options& sdc,
                                                         std::string* messages) {
  using Factory = osd::Far::TopologyRefinerFactory<osd::Far::TopologyDescriptor>;
  installFarCallbacks();
  tCapturedMessages = messages;
  std::unique_ptr<osd::Far::TopologyRefiner> refiner(
      Factory::Create(desc, Factory::Options(osd::Sdc::SCHEME_CATMARK, sdc)));
  tCapturedMessages = nullptr;
  return refiner;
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
  return createRefiner(desc, sdc, messages);
}

// OpenSubdiv 3.5.0's Bfr builds a wrong irregular patch for a face that has, among its corners, an
// interior vertex with two faces, a boundary vertex, and a vertex with a sharp interior edge: it
// writes the boundary edges over the sharp edges it gathered and leaves as many entries of a stack
// array uninitialised, so the patch loses its creases and reads garbage vertex indices
// (Vtr::Level::findEdge then crashes or not, depending on what the stack held). Fixed upstream in
// 3.5.1 (OpenSubdiv pull request 1301). The test mirrors IrregularPatchBuilder's conditions.
bool isValence2Interior(const osd::Far::TopologyLevel& level, int v) {
  return !level.IsVertexBoundary(v) && level.GetVertexFaces(v).size() == 2;
}

bool hasValence2InteriorCorner(const osd::Far::TopologyLevel& level, int f) {
  for (int v : level.GetFaceVertices(f))
    if (isValence2Interior(level, v)) return true;
  return false;
}

bool hitsBoundarySharpnessBug(const osd::Far::TopologyLevel& level, int f) {
  if (level.IsFaceHole(f) || !hasValence2InteriorCorner(level, f)) return false;
  bool boundary = false, sharpInteriorEdge = false;
  for (int v : level.GetFaceVertices(f)) {
    boundary = boundary || level.IsVertexBoundary(v);
    for (int e : level.GetVertexEdges(v))
      sharpInteriorEdge =
          sharpInteriorEdge || (!level.IsEdgeBoundary(e) && level.GetEdgeSharpness(e) > 0.0f);
  }
  return boundary && sharpInteriorEdge;
}

// A valence-2 dart (an interior vertex with two faces and exactly one infinitely sharp edge):
// OpenSubdiv 3.5.0's Far::PatchBuilder, which Bfr builds its irregular patches with, gathers the
// patch points around it wrongly and writes past its arrays (fixed upstream in 3.6.1, pull
// request 1336). Refining does not help (the dart stays), so such meshes are refused.
int firstValence2Dart(const osd::Far::TopologyLevel& level) {
  for (int v = 0; v < level.GetNumVertices(); ++v) {
    if (!isValence2Interior(level, v)) continue;
    int sharp = 0;
    for (int e : level.GetVertexEdges(v))
      sharp += osd::Sdc::Crease::IsInfinite(level.GetEdgeSharpness(e)) ? 1 : 0;
    if (sharp == 1) return v;
  }
  return -1;
}

// What the surfaces will store, estimated from the topology alone, before anything is built.
// For Bfr: a regular face has 16 patch points; an irregular one (an n-gon, or a corner whose
// valence is not 4) about 64 plus (2L + 1)(k + 8) per irregular corner of valence k, L the
// approximation level: measured within 0.75x-1.3x on the fish, the cube, the genus-2 example and
// double cones of valence 100 to 1,000 (through Bfr). A patch point is 3 doubles. Bfr also keeps,
// per distinct irregular neighbourhood, a dense stencil matrix from the face's control points to
// its patch points, negligible at the valences Bfr is given (FarPatches takes the higher ones), and
// creases and faces built without Bfr's cache are not counted: the estimate can be low there, which
// the exact count of patch points after Bfr's build (in create) catches before those are allocated.
// For Far (faces at a vertex of high valence): its refinement, patches and points, about 16 KB
// per face and level (measured 145-156 KB a face at level 10 on double cones of valence 300 to
// 3,000, whose triangles' centres Far isolates too).
double estimateSurfaceBytes(const osd::Far::TopologyLevel& level, int approxLevel,
                            const std::vector<uint8_t>& farFace) {
  const double ring = 2.0 * approxLevel + 1.0;
  constexpr double kPointBytes = 3 * sizeof(double), kPerFaceBytes = 256;
  const double farPerFace = 16e3 * approxLevel;
  double bytes = 0.0;
  for (int f = 0; f < level.GetNumFaces(); ++f) {
    if (level.IsFaceHole(f)) continue;
    if (farFace[static_cast<size_t>(f)]) {
      bytes += farPerFace;
      continue;
    }
    const auto corners = level.GetFaceVertices(f);
    double points = 64.0;
    bool regular = corners.size() == 4;
    for (int v : corners) {
      const int k = level.GetVertexFaces(v).size();
      const bool irregular = corners.size() != 4 || k != (level.IsVertexBoundary(v) ? 2 : 4);
      regular = regular && !irregular;
      if (irregular) points += ring * (k + 8);
    }
    bytes += (regular ? 16.0 : points) * kPointBytes + kPerFaceBytes;
  }
  return bytes;
}

std::string tooLarge(const mesh::ControlMesh& mesh, double needed, size_t limit, const char* when) {
  return mesh.sourceName() + ": " + std::to_string(mesh.faceCount()) +
         " faces: the limit surface would need about " + formatBytes(needed) + ", more than the " +
         formatBytes(double(limit)) + " this process can allocate; refused " + when;
}

struct RefinedPoint {
  double p[3];
  void Clear(void* = nullptr) { p[0] = p[1] = p[2] = 0.0; }
  void AddWithWeight(const RefinedPoint& src, double w) {
    for (int k = 0; k < 3; ++k) p[k] += w * src.p[k];
  }
};

// The mesh after one Catmull-Clark step, as a base mesh of its own: same limit surface, and none
// of its faces hits the bug above. Its faces at an old vertex v are (v, edge point, face point,
// edge point), whose edge and face points are interior wherever v is, so no face has both an
// interior valence-2 corner and a boundary corner.
struct RefinedMesh {
  std::unique_ptr<osd::Far::TopologyRefiner> once;  // the mesh refined to level 1
  std::unique_ptr<osd::Far::TopologyRefiner> base;  // level 1 as a base mesh
  std::vector<RefinedPoint> positions;              // of level 1's vertices
};

Expected<RefinedMesh> refineOnce(const mesh::ControlMesh& mesh) {
  RefinedMesh r;
  std::string messages;
  r.once = buildRefiner(mesh, &messages);
  if (!r.once) return Error{messages};
  osd::Far::TopologyRefiner::UniformOptions uniform(1);
  uniform.fullTopologyInLastLevel = true;  // edges and their sharpness, not only faces
  r.once->RefineUniform(uniform);
  const osd::Far::TopologyLevel& level = r.once->GetLevel(1);

  std::vector<int> sizes(static_cast<size_t>(level.GetNumFaces()), 4), verts, holes;
  for (int f = 0; f < level.GetNumFaces(); ++f) {
    for (int v : level.GetFaceVertices(f)) verts.push_back(v);
    if (level.IsFaceHole(f)) holes.push_back(f);
  }
  std::vector<int> creaseVerts, cornerVerts;
  std::vector<float> creaseWeights, cornerWeights;
  for (int e = 0; e < level.GetNumEdges(); ++e) {
    if (level.GetEdgeSharpness(e) <= 0.0f) continue;
    creaseVerts.insert(creaseVerts.end(),
                       {level.GetEdgeVertices(e)[0], level.GetEdgeVertices(e)[1]});
    creaseWeights.push_back(level.GetEdgeSharpness(e));
  }
  for (int v = 0; v < level.GetNumVertices(); ++v) {
    if (level.GetVertexSharpness(v) <= 0.0f) continue;
    cornerVerts.push_back(v);
    cornerWeights.push_back(level.GetVertexSharpness(v));
  }
  osd::Far::TopologyDescriptor desc;
  desc.numVertices = level.GetNumVertices();
  desc.numFaces = level.GetNumFaces();
  desc.numVertsPerFace = sizes.data();
  desc.vertIndicesPerFace = verts.data();
  desc.numCreases = static_cast<int>(creaseWeights.size());
  desc.creaseVertexIndexPairs = creaseVerts.data();
  desc.creaseWeights = creaseWeights.data();
  desc.numCorners = static_cast<int>(cornerWeights.size());
  desc.cornerVertexIndices = cornerVerts.data();
  desc.cornerWeights = cornerWeights.data();
  desc.numHoles = static_cast<int>(holes.size());
  desc.holeIndices = holes.data();
  r.base = createRefiner(desc, r.once->GetSchemeOptions(), &messages);
  if (!r.base) return Error{messages};

  r.positions.resize(static_cast<size_t>(r.once->GetNumVerticesTotal()));
  for (int v = 0; v < mesh.vertexCount(); ++v)
    for (int k = 0; k < 3; ++k) r.positions[static_cast<size_t>(v)].p[k] = mesh.position(v)[k];
  RefinedPoint* src = r.positions.data();
  RefinedPoint* dst = src + mesh.vertexCount();
  osd::Far::PrimvarRefinerReal<double>(*r.once).Interpolate(1, src, dst);
  r.positions.erase(r.positions.begin(), r.positions.begin() + mesh.vertexCount());
  return r;
}

// How a ptex face reaches a Bfr surface's parameterization: tile = origin + u axisU + v axisV.
// A quad evaluated on the refined mesh has four surfaces, its child faces, one per quadrant of
// (u, v): child j holds corner j and keeps the quad's orientation (Vtr's quad split), so
// quadrant (i, j) maps to its child by origin (-i, -j) and axes (2, 0), (0, 2).
struct PtexMap {
  int face = -1;     // the base face
  int surface = -1;  // into Impl::surfaces; with quadrants, the first of four
  bool hasSurface = false;
  bool affine = false;     // false: the ptex (u, v) is Bfr's own
  bool quadrants = false;  // implies affine
  bool far = false;        // evaluated by Impl::far (the face is at a vertex of high valence)
  double origin[2] = {0, 0};
  double axisU[2] = {1, 0};
  double axisV[2] = {0, 1};
};

// The child face (the corner of the quad) holding quadrant [j][i] of the quad's (u, v).
constexpr int kQuadrantChild[2][2] = {{0, 1}, {3, 2}};

double clamp01(double x) {
  return std::clamp(x, 0.0, 1.0);
}

}  // namespace

// Bfr builds each face's irregular patch on its own, and a face at a vertex of valence k carries
// that vertex's whole ring at every level: (2L + 1) k patch points per face, from a dense
// stencil of k columns, so O(k^2) memory and time for the k faces (valence 1,000: 1.3 GB and
// 25 s; 10,000: over 100 GB). Far refines the mesh around such a vertex once, shared by all its
// faces (O(k L)), and its patch table evaluates them. Its end patches at the last level are
// bilinear (Far's Gregory and B-spline end caps would take the whole ring per patch again), as
// Bfr's are linear: within 2^-L of the vertex (ptex units) both approximate the limit, and at a
// high valence not closely, as the control net closes in on the limit only by the subdominant
// eigenvalue (about 0.65) per level. Measured on a fan of valence 100 at level 10: both put the
// vertex itself 1.9e-3 (of a mesh 3.2 across) off its exact limit, and differ from each other by
// up to 1.7e-3 within 2^-6 of it. Elsewhere both are the exact limit, the same B-spline patches
// (equal to 1e-14).
struct FarPatches {
  std::unique_ptr<osd::Far::TopologyRefiner> refiner;
  std::unique_ptr<osd::Far::PatchTable> table;
  std::unique_ptr<osd::Far::PatchMap> map;
  std::vector<RefinedPoint> points;  // every level's vertices, then the table's local points

  template <int Order>
  void eval(int ptexFace, double u, double v, LimitPoint& out) const {
    const osd::Far::PatchTable::PatchHandle* handle = map->FindPatch(ptexFace, u, v);
    ASPECT_CHECK_MSG(handle, "ptex face " + std::to_string(ptexFace) + " has no Far patch");
    constexpr int kMax = 20;
    const auto cvs = table->GetPatchVertices(*handle);
    ASPECT_CHECK_LE(cvs.size(), kMax);
    double w[kMax], wu[kMax], wv[kMax], wuu[kMax], wuv[kMax], wvv[kMax];
    if constexpr (Order == 0) {
      table->EvaluateBasis(*handle, u, v, w);
    } else if constexpr (Order == 1) {
      table->EvaluateBasis(*handle, u, v, w, wu, wv);
    } else {
      table->EvaluateBasis(*handle, u, v, w, wu, wv, wuu, wuv, wvv);
    }
    for (int i = 0; i < cvs.size(); ++i) {
      const double* q = points[static_cast<size_t>(cvs[i])].p;
      const Vec3 x(q[0], q[1], q[2]);
      out.P += w[i] * x;
      if constexpr (Order > 0) {
        out.Du += wu[i] * x;
        out.Dv += wv[i] * x;
      }
      if constexpr (Order == 2) {
        out.Duu += wuu[i] * x;
        out.Duv += wuv[i] * x;
        out.Dvv += wvv[i] * x;
      }
    }
    // On an n-gon's sub-faces Far differentiates with respect to a sub-face of size 1/2.
    if (table->GetPatchParam(*handle).NonQuadRoot()) {
      out.Du *= 0.5;
      out.Dv *= 0.5;
      out.Duu *= 0.25;
      out.Duv *= 0.25;
      out.Dvv *= 0.25;
    }
  }
};

// The faces at vertices of valence above `valence`, ascending.
std::vector<int> facesAtHighValence(const osd::Far::TopologyLevel& level, int valence) {
  std::vector<int> faces;
  for (int f = 0; f < level.GetNumFaces(); ++f) {
    if (level.IsFaceHole(f)) continue;
    for (int v : level.GetFaceVertices(f))
      if (level.GetVertexFaces(v).size() > valence) {
        faces.push_back(f);
        break;
      }
  }
  return faces;
}

Expected<std::unique_ptr<FarPatches>> buildFarPatches(const mesh::ControlMesh& mesh,
                                                      const std::vector<int>& faces, int level) {
  auto far = std::make_unique<FarPatches>();
  std::string messages;
  far->refiner = buildRefiner(mesh, &messages);
  if (!far->refiner) return Error{messages};
  osd::Far::PatchTableFactory::Options po(static_cast<unsigned>(level));
  po.SetEndCapType(osd::Far::PatchTableFactory::Options::ENDCAP_BILINEAR_BASIS);
  po.SetPatchPrecision<double>();
  po.useInfSharpPatch = true;  // sharp features as exact sharp patches, as Bfr does
  po.generateLegacySharpCornerPatches = false;  // as Bfr
  po.generateVaryingTables = false;             // only vertex data is evaluated
  const osd::Far::ConstIndexArray selected(faces.data(), static_cast<int>(faces.size()));
  far->refiner->RefineAdaptive(po.GetRefineAdaptiveOptions(), selected);
  far->table.reset(osd::Far::PatchTableFactory::Create(*far->refiner, po, selected));
  if (!far->table) return Error{"Far cannot build the patch table"};
  const int refined = far->refiner->GetNumVerticesTotal();
  far->points.resize(static_cast<size_t>(refined + far->table->GetNumLocalPoints()));
  for (int v = 0; v < mesh.vertexCount(); ++v)
    for (int k = 0; k < 3; ++k) far->points[static_cast<size_t>(v)].p[k] = mesh.position(v)[k];
  osd::Far::PrimvarRefinerReal<double> primvar(*far->refiner);
  RefinedPoint* src = far->points.data();
  for (int l = 1; l <= far->refiner->GetMaxLevel(); ++l) {
    RefinedPoint* dst = src + far->refiner->GetLevel(l - 1).GetNumVertices();
    primvar.Interpolate(l, src, dst);
    src = dst;
  }
  if (far->table->GetNumLocalPoints() > 0)
    far->table->GetLocalPointStencilTable<double>()->UpdateValues(far->points.data(),
                                                                  far->points.data() + refined);

  far->map = std::make_unique<osd::Far::PatchMap>(*far->table);
  return far;
}

struct LimitSurface::Impl {
  mesh::ControlMesh mesh;
  LimitSurfaceOptions options;
  // Per base face (invalid for holes and for faces evaluated on the refined mesh), then the
  // refined mesh's faces that are evaluated.
  std::vector<Surface<double>> surfaces;
  std::vector<size_t> firstPoint;  // per surface, index into points (3 doubles each)
  std::vector<double> points;      // every surface's patch points
  std::vector<PtexMap> ptex;
  std::unique_ptr<FarPatches> far;  // for the faces at vertices of high valence, if any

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
    if (m.far) return far->eval<Order>(at.face, u, v, out);
    double uv[2] = {u, v};
    size_t surface = static_cast<size_t>(m.surface);
    if (m.affine) {
      double origin[2] = {m.origin[0], m.origin[1]};
      if (m.quadrants) {
        const int i = u >= 0.5 ? 1 : 0, j = v >= 0.5 ? 1 : 0;
        surface += static_cast<size_t>(kQuadrantChild[j][i]);
        origin[0] = -i;
        origin[1] = -j;
      }
      uv[0] = origin[0] + u * m.axisU[0] + v * m.axisV[0];
      uv[1] = origin[1] + u * m.axisU[1] + v * m.axisV[1];
    }
    const Surface<double>& s = surfaces[surface];
    const double* pts = points.data() + 3 * firstPoint[surface];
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
      if (!m.affine) return;
      // Chain rule from Bfr's tile coordinates to the ptex face's own (u, v). A sub-face's tile
      // is half its size (as a child face is half its quad), so Bfr's derivatives are 2x
      // (second ones 4x) the sub-face's.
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
  if (options.farAboveValence < 4)
    return Error{name + ": farAboveValence " + std::to_string(options.farAboveValence) +
                 " is below 4 (regular vertices are Bfr's)"};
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
  // OpenSubdiv 3.5.0 may share a cached irregular patch between faces at valence-2 interior
  // vertices whose control hulls differ (fixed upstream in 3.6.1, pull request 1353, by not
  // caching those faces): build them without the cache.
  osd::Bfr::SurfaceFactory::Options uncachedOptions = factoryOptions;
  uncachedOptions.EnableCaching(false);
  const SurfaceFactory uncachedFactory(*refiner, uncachedOptions);

  const int nf = mesh.faceCount();
  const osd::Far::TopologyLevel& baseLevel = refiner->GetLevel(0);
  if (const int dart = firstValence2Dart(baseLevel); dart >= 0) {
    const int line = mesh.vertexLine(dart);
    return Error{name + ": vertex " + std::to_string(dart + 1) +
                 (line > 0 ? " (line " + std::to_string(line) + ")" : std::string()) +
                 ": valence-2 interior vertex with a single infinitely sharp edge (a dart); "
                 "OpenSubdiv 3.5.0 cannot evaluate this configuration"};
  }
  const std::vector<int> farFaces = facesAtHighValence(baseLevel, options.farAboveValence);
  std::vector<uint8_t> isFar(static_cast<size_t>(nf), 0);
  for (int f : farFaces) isFar[static_cast<size_t>(f)] = 1;
  const size_t memoryLimit =
      options.memoryLimitBytes > 0 ? options.memoryLimitBytes : allocatableBytes();
  const double estimate = estimateSurfaceBytes(
      baseLevel, std::max(options.approxLevelSmooth, options.approxLevelSharp), isFar);
  if (estimate > double(memoryLimit))
    return Error{tooLarge(mesh, estimate, memoryLimit, "before allocating")};

  std::vector<int> refinedFaces;  // faces evaluated on the refined mesh, ascending
  for (int f = 0; f < nf; ++f)
    if (!isFar[static_cast<size_t>(f)] && hitsBoundarySharpnessBug(baseLevel, f))
      refinedFaces.push_back(f);

  // What each surface is built from: a base face, or a face of the refined mesh (and its parent).
  struct Source {
    int face;
    bool refined;
    int parent;
  };
  std::vector<Source> sources;
  sources.reserve(static_cast<size_t>(nf));
  for (int f = 0; f < nf; ++f) sources.push_back({f, false, f});
  std::vector<int> firstChild(static_cast<size_t>(nf), -1);  // into sources, for refinedFaces
  std::optional<RefinedMesh> refined;
  std::optional<SurfaceFactory> refinedFactory;
  if (!refinedFaces.empty()) {
    auto r = refineOnce(mesh);
    if (!r.ok())
      return Error{name +
                   ": OpenSubdiv cannot refine the subdivision topology: " + r.error().message};
    refined.emplace(std::move(r).value());
    const osd::Far::TopologyLevel& once = refined->once->GetLevel(0);
    const osd::Far::TopologyLevel& level1 = refined->base->GetLevel(0);
    for (int f : refinedFaces) {
      firstChild[static_cast<size_t>(f)] = static_cast<int>(sources.size());
      const auto children = once.GetFaceChildFaces(f);
      const auto corners = once.GetFaceVertices(f);
      ASPECT_CHECK_EQ(children.size(), corners.size());
      for (int j = 0; j < children.size(); ++j) {
        // Child j holds corner j: at its vertex j for a quad (Vtr keeps the quad's orientation),
        // at its vertex 0 for an n-gon (its ptex sub-face j).
        const int at = corners.size() == 4 ? j : 0;
        ASPECT_CHECK_EQ(level1.GetFaceVertices(children[j])[at],
                        once.GetVertexChildVertex(corners[j]));
        ASPECT_CHECK(!hitsBoundarySharpnessBug(level1, children[j]));
        sources.push_back({children[j], true, f});
      }
    }
    refinedFactory.emplace(*refined->base, uncachedOptions);
  }

  auto impl = std::make_unique<Impl>(mesh);
  impl->options = options;
  const size_t ns = sources.size();
  impl->surfaces.resize(ns);
  std::vector<int> pointCount(ns, 0);
  std::atomic<int> failedFace{nf};  // the smallest face that should have a surface but has none

  tbb::parallel_for(
      tbb::blocked_range<size_t>(0, ns, 16), [&](const tbb::blocked_range<size_t>& r) {
        for (size_t i = r.begin(); i < r.end(); ++i) {
          const Source& src = sources[i];
          auto& s = impl->surfaces[i];
          // The base face's own surface is not built where the refined mesh stands in for it.
          if (!src.refined && firstChild[static_cast<size_t>(src.face)] >= 0) continue;
          if (!src.refined && isFar[static_cast<size_t>(src.face)]) continue;
          const bool ok = src.refined ? refinedFactory->InitVertexSurface<double>(src.face, &s)
                          : hasValence2InteriorCorner(baseLevel, src.face)
                              ? uncachedFactory.InitVertexSurface<double>(src.face, &s)
                              : factory.InitVertexSurface<double>(src.face, &s);
          const int f = src.parent;
          if (ok) {
            pointCount[i] = s.GetNumPatchPoints();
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

  impl->firstPoint.resize(ns + 1);
  size_t total = 0;
  for (size_t i = 0; i < ns; ++i) {
    impl->firstPoint[i] = total;
    total += static_cast<size_t>(pointCount[i]);
  }
  impl->firstPoint[ns] = total;
  // Bfr has built its patches by now; its patch points are the bulk of what is left.
  const size_t pointsLimit =
      options.memoryLimitBytes > 0 ? options.memoryLimitBytes : allocatableBytes();
  if (const double bytes = 3.0 * sizeof(double) * double(total); bytes > double(pointsLimit))
    return Error{tooLarge(mesh, bytes, pointsLimit, "before allocating its patch points")};
  impl->points.resize(3 * total);

  const auto& positions = impl->mesh.positions();
  const double* meshPoints = positions.empty() ? nullptr : positions[0].data();
  static_assert(sizeof(Vec3) == 3 * sizeof(double), "positions must be packed xyz");
  static_assert(sizeof(RefinedPoint) == 3 * sizeof(double), "refined points must be packed xyz");
  const double* refinedPoints = refined ? refined->positions[0].p : nullptr;
  tbb::parallel_for(
      tbb::blocked_range<size_t>(0, ns, 16), [&](const tbb::blocked_range<size_t>& r) {
        for (size_t i = r.begin(); i < r.end(); ++i) {
          const auto& s = impl->surfaces[i];
          if (!s.IsValid()) continue;
          s.PreparePatchPoints(sources[i].refined ? refinedPoints : meshPoints, PointDesc(3),
                               impl->points.data() + 3 * impl->firstPoint[i], PointDesc(3));
        }
      });

  if (!farFaces.empty()) {
    auto far = buildFarPatches(mesh, farFaces,
                               std::max(options.approxLevelSmooth, options.approxLevelSharp));
    if (!far.ok())
      return Error{name + ": OpenSubdiv cannot refine around its vertices of high valence: " +
                   far.error().message};
    impl->far = std::move(far).value();
  }

  // Ptex faces: a quad maps directly; sub-face j of an n-gon maps affinely into Bfr's tiles. On
  // the refined mesh, sub-face j is child face j itself and a quad picks a child by quadrant.
  // Faces at a vertex of high valence take Far's patches, whose ptex coordinates are ours.
  impl->ptex.resize(static_cast<size_t>(mesh.ptexFaceCount()));
  for (int f = 0; f < nf; ++f) {
    if (isFar[static_cast<size_t>(f)]) {
      for (int j = 0; j < (mesh.faceSize(f) == 4 ? 1 : mesh.faceSize(f)); ++j) {
        const int p = mesh.firstPtexFace(f) + j;
        PtexMap& m = impl->ptex[static_cast<size_t>(p)];
        m.face = f;
        m.hasSurface = m.far = true;
        for (double u : {0.0, 0.5, 1.0})
          for (double v : {0.0, 0.5, 1.0})
            if (!impl->far->map->FindPatch(p, u, v))
              return Error{name + ": OpenSubdiv has no patch for face " + std::to_string(f)};
      }
      continue;
    }
    const auto& s = impl->surfaces[static_cast<size_t>(f)];
    const int n = mesh.faceSize(f);
    const int first = mesh.firstPtexFace(f);
    const int count = n == 4 ? 1 : n;
    const int child = firstChild[static_cast<size_t>(f)];
    ASPECT_CHECK_LE(first + count, mesh.ptexFaceCount());
    const osd::Bfr::Parameterization param(osd::Sdc::SCHEME_CATMARK, n);
    ASPECT_CHECK(param.IsValid());
    ASPECT_CHECK_EQ(param.HasSubFaces(), n != 4);
    for (int j = 0; j < count; ++j) {
      PtexMap& m = impl->ptex[static_cast<size_t>(first + j)];
      m.face = f;
      if (child >= 0) {
        m.surface = child + (n == 4 ? 0 : j);
        for (int k = 0; k < (n == 4 ? 4 : 1); ++k)
          ASPECT_CHECK(impl->surfaces[static_cast<size_t>(m.surface + k)].IsValid());
        m.hasSurface = true;
        if (n != 4) continue;
        m.affine = m.quadrants = true;
        m.axisU[0] = m.axisV[1] = 2.0;
        continue;
      }
      m.surface = f;
      m.hasSurface = s.IsValid();
      if (n == 4) continue;
      m.affine = true;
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

const LimitSurfaceOptions& LimitSurface::options() const {
  return impl_->options;
}

}  // namespace aspect::subd
