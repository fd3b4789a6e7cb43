#pragma once
// Lines a viewport draws over the surface to show how it is built: where each chart takes over
// from its neighbours, and the control mesh the limit surface comes from. World positions, two
// per segment, for gpu::SurfaceRenderer::setOverlay.

#include <vector>

#include "aspect/drawable/chart_mesh.h"
#include "aspect/mesh/control_mesh.h"

namespace aspect::drawable {

// The boundaries between the regions where each of the mesh's charts weighs most. Inside a
// triangle the charts' weights are linear (as the renderer interpolates them), so each piece is
// the straight segment where the two largest weights are equal, and pieces meet across
// triangles. A triangle edge shared by two triangles is examined once per triangle, so a
// boundary running exactly along it may come twice.
std::vector<Vec3> chartBoundarySegments(const ChartMesh& mesh);

// The control mesh's edges: the cage whose limit is the surface.
std::vector<Vec3> controlMeshSegments(const mesh::ControlMesh& mesh);

}  // namespace aspect::drawable
