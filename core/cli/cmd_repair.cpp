// aspect repair MESH -o OUT.obj: a control mesh the atlas refuses, made into one it accepts where
// that needs no guess (non-manifold vertices and edges split, duplicates welded, unused vertices
// dropped), with a report of every change.

#include <cstdio>

#include "aspect/mesh/repair.h"
#include "cli_support.h"

namespace aspect::cli {
namespace {

std::string plural(long n, const char* one, const char* many) {
  return std::to_string(n) + " " + (n == 1 ? one : many);
}

// "x.obj: face 3 ..." becomes "x.obj: cannot be repaired: face 3 ...".
BadInput cannotRepair(const std::string& name, const std::string& why) {
  const std::string prefix = name + ": ";
  const std::string rest = why.rfind(prefix, 0) == 0 ? why.substr(prefix.size()) : why;
  return BadInput{prefix + "cannot be repaired: " + rest};
}

}  // namespace

void addRepairCommand(CLI::App& app) {
  auto* cmd = app.add_subcommand(
      "repair",
      "Write a control mesh the atlas accepts: non-manifold vertices and edges split into "
      "manifold pieces, exact duplicate vertices welded, unused vertices dropped");
  struct Args {
    std::string mesh, output;
  };
  auto args = std::make_shared<Args>();
  cmd->add_option("MESH", args->mesh, "Control mesh (OBJ)")->required();
  cmd->add_option("-o,--output", args->output, "The repaired mesh to write (OBJ)")->required();
  cmd->callback([args] {
    const std::string& name = args->mesh;
    mesh::ObjFile file = orBadInput(mesh::readObjData(name));
    mesh::RepairedMesh repaired = orBadInput(mesh::repairMesh(file.data, name));
    auto built = mesh::ControlMesh::create(std::move(repaired.data), name);
    if (!built.ok()) throw cannotRepair(name, built.error().message);
    // The repaired mesh must pass what every other command asks of a mesh.
    if (auto limit = subd::LimitSurface::create(*built); !limit.ok())
      throw cannotRepair(name, limit.error().message);
    orBadInput(mesh::writeObj(*built, args->output));

    std::vector<std::string> changes;
    if (file.byteOrderMark) changes.push_back("stripped a UTF-8 byte-order mark");
    for (std::string& c : mesh::describeRepair(repaired.report)) changes.push_back(std::move(c));
    if (file.textureCoordinates > 0 || file.normals > 0)
      changes.push_back(
          "dropped " +
          plural(file.textureCoordinates, "texture coordinate", "texture coordinates") + " and " +
          plural(file.normals, "normal", "normals") + " (Aspect does not use them)");
    if (file.unknownStatements > 0)
      changes.push_back("dropped " + plural(file.unknownStatements, "line", "lines") +
                        " with statements Aspect does not read");
    std::printf("%s: written from %s (%s, %s)\n", args->output.c_str(), name.c_str(),
                plural(built->vertexCount(), "vertex", "vertices").c_str(),
                plural(built->faceCount(), "face", "faces").c_str());
    if (changes.empty()) std::printf("  nothing to repair\n");
    for (const std::string& c : changes) std::printf("  %s\n", c.c_str());
  });
}

}  // namespace aspect::cli
