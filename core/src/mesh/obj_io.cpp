#include <tiny_obj_loader.h>

#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstring>
#include <fstream>
#include <sstream>

#include "aspect/mesh/control_mesh.h"
#include "aspect/util/atomic_file.h"

namespace aspect::mesh {
namespace {

namespace fs = std::filesystem;

// tinyobjloader reads the data but forgets where it came from: it drops faces with fewer than
// three vertices, turns unparsable numbers ("nan", "inf") into 0 and only warns about indices out
// of range. This pass over the lines keeps what error messages need (the line of every face) and
// catches exactly those cases, so a bad file is refused with its line number.
struct LineScan {
  std::vector<int> faceLines;
  Status status;
};

std::string_view nextToken(std::string_view& s) {
  size_t b = s.find_first_not_of(" \t\r");
  if (b == std::string_view::npos) {
    s = {};
    return {};
  }
  size_t e = s.find_first_of(" \t\r", b);
  std::string_view tok = s.substr(b, e == std::string_view::npos ? std::string_view::npos : e - b);
  s = e == std::string_view::npos ? std::string_view{} : s.substr(e);
  return tok;
}

LineScan scanLines(const std::string& text, const std::string& name) {
  LineScan scan;
  std::istringstream in(text);
  std::string line;
  int lineNumber = 0;
  long vertexCount = 0;
  auto fail = [&](const std::string& what) {
    scan.status = Error{name + ": line " + std::to_string(lineNumber) + ": " + what};
  };
  while (std::getline(in, line)) {
    ++lineNumber;
    std::string_view rest(line);
    std::string_view cmd = nextToken(rest);
    if (cmd == "v") {
      ++vertexCount;
      for (int c = 0; c < 3; ++c) {
        std::string tok(nextToken(rest));
        if (tok.empty())
          return fail("vertex " + std::to_string(vertexCount) + " has fewer than 3 coordinates"),
                 scan;
        char* end = nullptr;
        errno = 0;
        double value = std::strtod(tok.c_str(), &end);
        if (end == tok.c_str() || *end != '\0')
          return fail("vertex " + std::to_string(vertexCount) + ": \"" + tok +
                      "\" is not a number"),
                 scan;
        if (!std::isfinite(value) || errno == ERANGE)
          return fail("vertex " + std::to_string(vertexCount) +
                      " has a non-finite or overflowing coordinate \"" + tok + "\""),
                 scan;
      }
    } else if (cmd == "f") {
      const int face = static_cast<int>(scan.faceLines.size()) + 1;
      scan.faceLines.push_back(lineNumber);
      int count = 0;
      for (std::string_view tok = nextToken(rest); !tok.empty(); tok = nextToken(rest)) {
        ++count;
        std::string_view indexText = tok.substr(0, tok.find('/'));
        long index = 0;
        auto [ptr, ec] =
            std::from_chars(indexText.data(), indexText.data() + indexText.size(), index);
        if (ec != std::errc() || ptr != indexText.data() + indexText.size())
          return fail("face " + std::to_string(face) + ": \"" + std::string(tok) +
                      "\" is not a vertex index"),
                 scan;
        long resolved = index < 0 ? vertexCount + index + 1 : index;
        if (index == 0)
          return fail("face " + std::to_string(face) + " uses index 0 (OBJ indices start at 1)"),
                 scan;
        if (resolved < 1 || resolved > vertexCount)
          return fail("face " + std::to_string(face) + " refers to vertex " +
                      std::to_string(index) + " but only " + std::to_string(vertexCount) +
                      " vertices precede it"),
                 scan;
      }
      if (count < 3)
        return fail("face " + std::to_string(face) + " has " + std::to_string(count) +
                    " vertices; a face needs at least 3"),
               scan;
    }
  }
  return scan;
}

Expected<std::string> readWholeFile(const fs::path& path) {
  std::error_code ec;
  if (fs::is_directory(path, ec)) return Error{path.string() + ": is a directory, not a mesh file"};
  std::ifstream in(path, std::ios::binary);
  if (!in) return Error{path.string() + ": cannot open: " + std::strerror(errno)};
  std::ostringstream ss;
  ss << in.rdbuf();
  if (in.bad()) return Error{path.string() + ": read error"};
  return ss.str();
}

}  // namespace

Expected<ControlMesh> readObj(const fs::path& path) {
  const std::string name = path.string();
  auto text = readWholeFile(path);
  if (!text.ok()) return text.error();
  if (text->find('\0') != std::string::npos)
    return Error{name + ": is a binary file, not an OBJ mesh"};

  LineScan scan = scanLines(*text, name);
  if (!scan.status.ok()) return scan.status.error();

  tinyobj::ObjReaderConfig config;
  config.triangulate = false;  // keep n-gons: Catmull-Clark treats them natively
  config.vertex_color = false;
  config.mtl_search_path = "";
  tinyobj::ObjReader reader;
  // Parsed from memory so that a missing .mtl next to the file is not an error.
  if (!reader.ParseFromString(*text, "", config)) {
    std::string why = reader.Error();
    while (!why.empty() && (why.back() == '\n' || why.back() == '.')) why.pop_back();
    return Error{name + ": " + (why.empty() ? "not a readable OBJ file" : why)};
  }

  const tinyobj::attrib_t& attrib = reader.GetAttrib();
  MeshData data;
  data.positions.reserve(attrib.vertices.size() / 3);
  for (size_t i = 0; i + 2 < attrib.vertices.size(); i += 3)
    data.positions.emplace_back(attrib.vertices[i], attrib.vertices[i + 1], attrib.vertices[i + 2]);

  for (const tinyobj::shape_t& shape : reader.GetShapes()) {
    const tinyobj::mesh_t& m = shape.mesh;
    size_t offset = 0;
    for (auto n : m.num_face_vertices) {
      data.faceSizes.push_back(n);
      for (size_t i = 0; i < n; ++i)
        data.faceVertices.push_back(m.indices[offset + i].vertex_index);
      offset += n;
    }
    for (const tinyobj::tag_t& tag : m.tags) {
      auto bad = [&](const char* what) {
        return Error{name + ": tag \"t " + tag.name + "\": " + what};
      };
      if (tag.name == "crease") {
        if (tag.intValues.size() < 2 || tag.floatValues.empty())
          return bad("needs two vertex indices and a sharpness");
        // One sharpness for all pairs, or one per pair.
        for (size_t i = 0; i + 1 < tag.intValues.size(); i += 2) {
          size_t s = std::min(i / 2, tag.floatValues.size() - 1);
          data.creases.push_back(
              {tag.intValues[i], tag.intValues[i + 1], float(tag.floatValues[s])});
        }
      } else if (tag.name == "corner") {
        if (tag.intValues.empty() || tag.floatValues.empty())
          return bad("needs a vertex index and a sharpness");
        for (size_t i = 0; i < tag.intValues.size(); ++i) {
          size_t s = std::min(i, tag.floatValues.size() - 1);
          data.corners.push_back({tag.intValues[i], float(tag.floatValues[s])});
        }
      } else if (tag.name == "hole") {
        if (tag.intValues.empty()) return bad("needs a face index");
        for (int f : tag.intValues) data.holes.push_back(f);
      }
      // Other OpenSubdiv tags (interpolateboundary, facevaryingpropagatecorners...) are ignored.
    }
  }
  // tinyobjloader limits face sizes to 255 (an unsigned char); the scan saw the true count.
  if (data.faceSizes.size() != scan.faceLines.size())
    return Error{name + ": " + std::to_string(scan.faceLines.size()) +
                 " faces in the file but only " + std::to_string(data.faceSizes.size()) +
                 " could be read (faces of more than 255 vertices are not supported)"};
  data.faceLines = std::move(scan.faceLines);
  return ControlMesh::create(std::move(data), name);
}

Status writeObj(const ControlMesh& mesh, const fs::path& path) {
  std::ostringstream os;
  os.precision(17);
  os << "# written by aspect\n";
  for (const Vec3& p : mesh.positions())
    os << "v " << p.x() << ' ' << p.y() << ' ' << p.z() << '\n';
  for (int f = 0; f < mesh.faceCount(); ++f) {
    os << 'f';
    for (int v : mesh.faceVertices(f)) os << ' ' << v + 1;
    os << '\n';
  }
  for (const CreaseTag& c : mesh.creases())
    os << "t crease 2/1/0 " << c.v0 << ' ' << c.v1 << ' ' << c.sharpness << '\n';
  for (const CornerTag& c : mesh.corners())
    os << "t corner 1/1/0 " << c.vertex << ' ' << c.sharpness << '\n';
  for (int f : mesh.holes()) os << "t hole 1/0/0 " << f << '\n';
  return writeFileAtomically(path, os.str());
}

}  // namespace aspect::mesh
