// aspect info MESH [--json]: what a control mesh is and what its atlas will be.

#include <nlohmann/json.hpp>

#include <cstdio>
#include <map>

#include "cli_support.h"

namespace aspect::cli {
namespace {

nlohmann::json describe(const LoadedSurface& s, const std::string& path) {
  const mesh::ControlMesh& m = s.mesh();
  const manifold::Atlas& a = *s.atlas;
  std::map<int, int> sizes;
  for (int f = 0; f < m.faceCount(); ++f) ++sizes[m.faceSize(f)];
  nlohmann::json faceSizes = nlohmann::json::object();
  for (auto [size, count] : sizes) faceSizes[std::to_string(size)] = count;
  std::map<int, int> valences;
  for (int v : m.extraordinaryVertices()) ++valences[m.valence(v)];
  nlohmann::json evValences = nlohmann::json::object();
  for (auto [k, count] : valences) evValences[std::to_string(k)] = count;
  const Bounds3 b = m.bounds();
  // Vertices no face uses have no chart and no surface: counted apart (readObj warns about them).
  int unused = 0;
  for (int v = 0; v < m.vertexCount(); ++v) unused += m.isUsedVertex(v) ? 0 : 1;
  return {
      {"mesh", path},
      {"vertices", m.vertexCount() - unused},
      {"unused_vertices", unused},
      {"edges", m.edgeCount()},
      {"faces", m.faceCount()},
      {"face_sizes", faceSizes},
      {"ptex_faces", m.ptexFaceCount()},
      {"charts",
       {{"vertex", a.chartCount(manifold::ChartKind::Vertex)},
        {"edge", a.chartCount(manifold::ChartKind::Edge)},
        {"face", a.chartCount(manifold::ChartKind::Face)},
        {"total", a.chartCount()}}},
      {"euler_characteristic", m.eulerCharacteristic()},
      {"genus", m.genus()},
      {"components", m.componentCount()},
      {"boundaries", m.boundaryLoopCount()},
      {"extraordinary_vertices", m.extraordinaryVertices().size()},
      {"extraordinary_valences", evValences},
      {"creases", m.creases().size()},
      {"corners", m.corners().size()},
      {"holes", m.holes().size()},
      {"bounding_box",
       {{"min", {b.min.x(), b.min.y(), b.min.z()}}, {"max", {b.max.x(), b.max.y(), b.max.z()}}}},
  };
}

void printText(const nlohmann::json& j) {
  auto str = [](const nlohmann::json& v) { return v.dump(); };
  std::printf("%s\n", j["mesh"].get<std::string>().c_str());
  std::printf("  vertices %d, edges %d, faces %d (sizes %s), ptex faces %d\n",
              j["vertices"].get<int>(), j["edges"].get<int>(), j["faces"].get<int>(),
              str(j["face_sizes"]).c_str(), j["ptex_faces"].get<int>());
  if (const int unused = j["unused_vertices"].get<int>(); unused > 0)
    std::printf("  unused vertices %d (used by no face, ignored)\n", unused);
  std::printf("  charts %d: %d vertex + %d edge + %d face\n", j["charts"]["total"].get<int>(),
              j["charts"]["vertex"].get<int>(), j["charts"]["edge"].get<int>(),
              j["charts"]["face"].get<int>());
  std::printf("  genus %d, Euler characteristic %d, %d component(s), %d boundary loop(s)\n",
              j["genus"].get<int>(), j["euler_characteristic"].get<int>(),
              j["components"].get<int>(), j["boundaries"].get<int>());
  std::printf("  extraordinary vertices %d (by valence %s)\n",
              j["extraordinary_vertices"].get<int>(), str(j["extraordinary_valences"]).c_str());
  std::printf("  tags: %d crease(s), %d corner(s), %d hole(s)\n", j["creases"].get<int>(),
              j["corners"].get<int>(), j["holes"].get<int>());
  const auto& lo = j["bounding_box"]["min"];
  const auto& hi = j["bounding_box"]["max"];
  std::printf("  bounding box (%.4g, %.4g, %.4g) to (%.4g, %.4g, %.4g)\n", lo[0].get<double>(),
              lo[1].get<double>(), lo[2].get<double>(), hi[0].get<double>(), hi[1].get<double>(),
              hi[2].get<double>());
}

}  // namespace

void addInfoCommand(CLI::App& app) {
  auto* cmd = app.add_subcommand("info", "Counts of a control mesh and its atlas");
  auto mesh = std::make_shared<std::string>();
  auto json = std::make_shared<bool>(false);
  cmd->add_option("MESH", *mesh, "Control mesh (OBJ)")->required();
  cmd->add_flag("--json", *json, "Print JSON instead of text");
  cmd->callback([mesh, json] {
    LoadedSurface s = loadSurface(*mesh);
    nlohmann::json j = describe(s, *mesh);
    if (*json)
      std::printf("%s\n", j.dump(2).c_str());
    else
      printText(j);
  });
}

}  // namespace aspect::cli
