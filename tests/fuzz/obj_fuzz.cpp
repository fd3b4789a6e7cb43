// The OBJ loader with its tags, and what Aspect does next with a mesh it accepts: the limit
// surface (OpenSubdiv) and, as `aspect repair` does, the repair of a mesh it refuses.

#include <cmath>

#include "aspect/mesh/control_mesh.h"
#include "aspect/mesh/repair.h"
#include "aspect/subd/limit_surface.h"
#include "aspect/util/check.h"
#include "fuzz_support.h"

namespace aspect::fuzz {
namespace {

constexpr const char* kName = "fuzz.obj";
// Larger meshes are only validated: building their limit surface would slow every run down
// without reaching new code.
constexpr int kMaxSurfacePtexFaces = 64;

// The topology's own invariants, which every query of the atlas relies on.
void checkTopology(const mesh::ControlMesh& m) {
  for (int h = 0; h < m.halfedgeCount(); ++h) {
    ASPECT_CHECK_EQ(m.nextHalfedge(m.prevHalfedge(h)), h);
    const int t = m.twin(h);
    if (t < 0) continue;
    ASPECT_CHECK_EQ(m.twin(t), h);
    ASPECT_CHECK_EQ(m.halfedgeFrom(t), m.halfedgeTo(h));
    ASPECT_CHECK_EQ(m.halfedgeEdge(t), m.halfedgeEdge(h));
  }
  for (int e = 0; e < m.edgeCount(); ++e) {
    ASPECT_CHECK_LT(m.edgeVertex(e, 0), m.edgeVertex(e, 1));
    ASPECT_CHECK_EQ(m.findEdge(m.edgeVertex(e, 0), m.edgeVertex(e, 1)), e);
  }
  for (int v = 0; v < m.vertexCount(); ++v)
    for (int h : m.vertexRing(v)) ASPECT_CHECK_EQ(m.halfedgeFrom(h), v);
}

// True when OpenSubdiv builds a limit surface (checked to be finite), or the mesh is too large to
// try; false when it is refused.
bool checkSurface(const mesh::ControlMesh& m) {
  if (m.ptexFaceCount() > kMaxSurfacePtexFaces) return true;
  auto surface = subd::LimitSurface::create(m);
  if (!surface) return refused(surface.error(), kName);
  for (int f = 0; f < surface->ptexFaceCount(); ++f) {
    if (!surface->hasSurface(f)) continue;
    const subd::LimitPoint p = surface->evaluate({f, 0.5, 0.5});
    ASPECT_CHECK_MSG(p.P.allFinite() && p.Du.allFinite() && p.Dv.allFinite(),
                     "a non-finite limit point on ptex face " + std::to_string(f));
  }
  return true;
}

// `aspect repair`: what it writes must read back as the mesh it built. False when it refuses.
bool checkRepair(const mesh::MeshData& data) {
  auto repaired = mesh::repairMesh(data, kName);
  if (!repaired) return refused(repaired.error(), kName);
  auto built = mesh::ControlMesh::create(std::move(repaired->data), kName);
  if (!built) return refused(built.error(), kName);
  checkTopology(*built);
  if (!checkSurface(*built)) return false;
  const auto written = scratchFolder() / "repaired.obj";
  ASPECT_CHECK(mesh::writeObj(*built, written).ok());
  auto back = mesh::readObj(written);
  ASPECT_CHECK_MSG(back.ok(), back.error().message);
  ASPECT_CHECK_EQ(back->vertexCount(), built->vertexCount());
  ASPECT_CHECK(back->allFaceVertices() == built->allFaceVertices());
  // tinyobjloader's number parser may round the last bit differently.
  for (int v = 0; v < built->vertexCount(); ++v) {
    const Vec3 &a = back->position(v), &b = built->position(v);
    ASPECT_CHECK_MSG((a - b).cwiseAbs().maxCoeff() <= 1e-14 * b.cwiseAbs().maxCoeff(),
                     "vertex " + std::to_string(v + 1) + " moved in the written file");
  }
  ASPECT_CHECK_EQ(back->creases().size(), built->creases().size());
  ASPECT_CHECK_EQ(back->corners().size(), built->corners().size());
  ASPECT_CHECK(back->holes() == built->holes());
  return true;
}

}  // namespace

bool objTarget(Bytes input) {
  silenceLog();
  auto file = mesh::parseObjData(std::string(asText(input)), kName);
  if (!file) return refused(file.error(), kName);
  const bool repaired = checkRepair(file->data);
  auto m = mesh::ControlMesh::create(std::move(file->data), kName);
  if (!m) return refused(m.error(), kName) || repaired;
  checkTopology(*m);
  return checkSurface(*m);
}

}  // namespace aspect::fuzz
