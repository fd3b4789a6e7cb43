#pragma once
// Shared mesh fixtures for the tests: the bundled examples and small meshes built in code.

#include <filesystem>
#include <string>
#include <vector>

#include "aspect/mesh/control_mesh.h"

namespace aspect::test {

std::filesystem::path examplePath(const std::string& name);  // examples/<name>
std::filesystem::path assetPath(const std::string& name);    // tests/assets/<name>

// Loads a bundled example (e.g. "cube.obj") and fails the test if it does not load.
mesh::ControlMesh loadExample(const std::string& name);

// Builds a mesh from data and fails the test if it is refused.
mesh::ControlMesh build(mesh::MeshData data);

mesh::MeshData cubeData();
// A torus of m x n quads (R major, r minor radius), closed, genus 1.
mesh::MeshData torusData(int m, int n, double R = 2.0, double r = 0.7);
// An open k x k grid of quads in the z=0 plane over [0,1]^2 (a disk with one boundary loop).
mesh::MeshData gridData(int k);
// A square pyramid with a triangle fan sides and a quad base (triangles, valence 3 and 4).
mesh::MeshData pyramidData();
// A pentagonal prism: two pentagons and five quads (n-gons of size 5).
mesh::MeshData pentagonalPrismData();

// An open disk of k quads around one interior vertex of valence k (vertex 0), gently curved.
mesh::MeshData fanDiskData(int k);

// A fan of n quads over a half disk around vertex 0: a boundary vertex with n faces (n >= 3 is
// extraordinary), gently curved like fanDiskData.
mesh::MeshData halfFanData(int n);
// An L of three quads: the inner corner (vertex 4) is a boundary vertex with 3 faces. Curved.
mesh::MeshData lShapeData();

// A model moved and scaled (each position p becomes scale p + offset), and the placements
// where single-precision geometry used to break: far from the origin, tiny and huge.
struct Placement {
  double scale = 1.0;
  Vec3 offset = Vec3::Zero();
};
mesh::MeshData placed(mesh::MeshData data, const Placement& placement);
const std::vector<Placement>& distantPlacements();

// All closed example meshes by file name.
inline const char* kClosedExamples[] = {"cube.obj", "torus.obj", "genus2.obj", "fish.obj"};
// The same, failing the calling test for any that is missing (they are committed).
std::vector<std::string> closedExamples();

}  // namespace aspect::test
