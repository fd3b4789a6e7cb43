#pragma once
// Control meshes made in code, for benchmarks and tests that need a mesh of a chosen size.

#include "aspect/mesh/control_mesh.h"

namespace aspect::mesh {

enum class TorusFaces { Quads, Triangles };

// A closed torus of m x n quads around the z axis (R major, r minor radius), genus 1; with
// Triangles each quad is split in two (2 m n faces).
MeshData torusMeshData(int m, int n, double R, double r, TorusFaces faces = TorusFaces::Quads);

// A closed double cone of 2 * valence triangles: a ring of `valence` vertices around the z axis
// and two apexes of that valence. The mesh of one high-valence vertex (twice).
MeshData bipyramidMeshData(int valence);

}  // namespace aspect::mesh
