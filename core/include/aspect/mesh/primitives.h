#pragma once
// Control meshes made in code, for benchmarks and tests that need a mesh of a chosen size.

#include "aspect/mesh/control_mesh.h"

namespace aspect::mesh {

// A closed all-quad torus of m x n faces around the z axis (R major, r minor radius), genus 1.
MeshData torusMeshData(int m, int n, double R, double r);

}  // namespace aspect::mesh
