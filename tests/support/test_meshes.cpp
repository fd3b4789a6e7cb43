#include "test_meshes.h"

#include <gtest/gtest.h>

#include <cmath>

#include "aspect/mesh/primitives.h"

namespace aspect::test {

std::filesystem::path examplePath(const std::string& name) {
  return std::filesystem::path(ASPECT_EXAMPLES_DIR) / name;
}

std::filesystem::path assetPath(const std::string& name) {
  return std::filesystem::path(ASPECT_TEST_ASSETS_DIR) / name;
}

mesh::ControlMesh loadExample(const std::string& name) {
  auto mesh = mesh::readObj(examplePath(name));
  if (!mesh.ok()) {
    ADD_FAILURE() << "cannot load example " << name << ": " << mesh.error().message;
    return build(cubeData());
  }
  return std::move(mesh).value();
}

mesh::ControlMesh build(mesh::MeshData data) {
  auto mesh = mesh::ControlMesh::create(std::move(data), "test mesh");
  if (!mesh.ok()) {
    ADD_FAILURE() << "test mesh refused: " << mesh.error().message;
    // A valid mesh keeps the calling test running to report its own failures.
    return std::move(mesh::ControlMesh::create(cubeData(), "cube")).value();
  }
  return std::move(mesh).value();
}

mesh::MeshData cubeData() {
  mesh::MeshData d;
  d.positions = {{-1, -1, -1}, {1, -1, -1}, {1, 1, -1}, {-1, 1, -1},
                 {-1, -1, 1},  {1, -1, 1},  {1, 1, 1},  {-1, 1, 1}};
  d.faceVertices = {0, 3, 2, 1, 4, 5, 6, 7, 0, 1, 5, 4, 1, 2, 6, 5, 2, 3, 7, 6, 3, 0, 4, 7};
  d.faceSizes.assign(6, 4);
  return d;
}

mesh::MeshData torusData(int m, int n, double R, double r) {
  return mesh::torusMeshData(m, n, R, r);
}

mesh::MeshData gridData(int k) {
  mesh::MeshData d;
  for (int j = 0; j <= k; ++j)
    for (int i = 0; i <= k; ++i) d.positions.push_back({double(i) / k, double(j) / k, 0.0});
  auto id = [&](int i, int j) { return j * (k + 1) + i; };
  for (int j = 0; j < k; ++j)
    for (int i = 0; i < k; ++i) {
      d.faceVertices.insert(d.faceVertices.end(),
                            {id(i, j), id(i + 1, j), id(i + 1, j + 1), id(i, j + 1)});
      d.faceSizes.push_back(4);
    }
  return d;
}

mesh::MeshData pyramidData() {
  mesh::MeshData d;
  d.positions = {{-1, -1, 0}, {1, -1, 0}, {1, 1, 0}, {-1, 1, 0}, {0, 0, 1.5}};
  d.faceVertices = {0, 3, 2, 1, 0, 1, 4, 1, 2, 4, 2, 3, 4, 3, 0, 4};
  d.faceSizes = {4, 3, 3, 3, 3};
  return d;
}

mesh::MeshData pentagonalPrismData() {
  mesh::MeshData d;
  for (int z = 0; z < 2; ++z)
    for (int i = 0; i < 5; ++i) {
      double a = 2 * kPi * i / 5;
      d.positions.push_back({std::cos(a), std::sin(a), z ? 1.0 : -1.0});
    }
  d.faceVertices = {4, 3, 2, 1, 0, 5, 6, 7, 8, 9};
  d.faceSizes = {5, 5};
  for (int i = 0; i < 5; ++i) {
    int j = (i + 1) % 5;
    d.faceVertices.insert(d.faceVertices.end(), {i, j, j + 5, i + 5});
    d.faceSizes.push_back(4);
  }
  return d;
}

mesh::MeshData fanDiskData(int k) {
  mesh::MeshData d;
  d.positions.push_back({0, 0, 0.2});
  for (int i = 0; i < k; ++i) {
    for (int half = 0; half < 2; ++half) {
      double a = 2 * kPi * (i + 0.5 * half) / k;
      double r = half ? 1.3 : 1.0;
      d.positions.push_back({r * std::cos(a), r * std::sin(a), 0.2 - 0.15 * r * r});
    }
  }
  auto edgeMid = [&](int i) { return 1 + 2 * (i % k); };
  for (int i = 0; i < k; ++i) {
    d.faceVertices.insert(d.faceVertices.end(), {0, edgeMid(i), edgeMid(i) + 1, edgeMid(i + 1)});
    d.faceSizes.push_back(4);
  }
  return d;
}

mesh::MeshData halfFanData(int n) {
  mesh::MeshData d;
  d.positions.push_back({0, 0, 0.2});
  for (int i = 0; i <= n; ++i) {
    const double a = kPi * i / n;
    d.positions.push_back({std::cos(a), std::sin(a), 0.05});
    if (i == n) break;
    const double b = kPi * (i + 0.5) / n;
    d.positions.push_back({1.3 * std::cos(b), 1.3 * std::sin(b), 0.2 - 0.15 * 1.69});
  }
  for (int i = 0; i < n; ++i) {
    d.faceVertices.insert(d.faceVertices.end(), {0, 1 + 2 * i, 2 + 2 * i, 3 + 2 * i});
    d.faceSizes.push_back(4);
  }
  return d;
}

mesh::MeshData lShapeData() {
  mesh::MeshData d = gridData(2);
  d.faceVertices.resize(12);  // drop the fourth face
  d.faceSizes.resize(3);
  for (Vec3& p : d.positions) p.z() = 0.3 * (p.x() - 0.4) * (p.x() - 0.4) + 0.2 * p.y() * p.y();
  return d;
}

std::vector<std::string> closedExamples() {
  std::vector<std::string> out;
  for (const char* name : kClosedExamples) {
    EXPECT_TRUE(std::filesystem::exists(examplePath(name))) << name << " is missing";
    out.push_back(name);
  }
  return out;
}

mesh::MeshData placed(mesh::MeshData data, const Placement& placement) {
  for (Vec3& p : data.positions) p = placement.scale * p + placement.offset;
  return data;
}

const std::vector<Placement>& distantPlacements() {
  static const std::vector<Placement> placements = {
      {1.0, Vec3(1e6, 0, 0)}, {1.0, Vec3(-1e9, 1e9, 0)}, {1.0, Vec3(1e12, 2e12, -1e12)},
      {1e-9, Vec3::Zero()},   {1e9, Vec3::Zero()},       {1e-9, Vec3(0, 0, 1e-3)}};
  return placements;
}

}  // namespace aspect::test
