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
  std::vector<int> vertexLines;
  std::vector<int> faceSizes;
  std::vector<CreaseTag> creases;
  std::vector<CornerTag> corners;
  std::vector<int> holes;
  Status status;
};

// Reads a token as an integer or a number; false if it is not entirely one.
bool parseInt(std::string_view tok, long* out) {
  auto [ptr, ec] = std::from_chars(tok.data(), tok.data() + tok.size(), *out);
  return ec == std::errc() && ptr == tok.data() + tok.size();
}

bool parseNumber(std::string_view tok, double* out) {
  std::string text(tok);
  char* end = nullptr;
  *out = std::strtod(text.c_str(), &end);
  return !text.empty() && end == text.c_str() + text.size();
}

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
      scan.vertexLines.push_back(lineNumber);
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
        // Underflow (ERANGE with a tiny result) is a zero coordinate, not an error.
        if (!std::isfinite(value) || (errno == ERANGE && std::abs(value) > 1.0))
          return fail("vertex " + std::to_string(vertexCount) +
                      " has a non-finite or overflowing coordinate \"" + tok + "\""),
                 scan;
      }
    } else if (cmd == "t") {
      // OpenSubdiv's tag: t NAME ints/floats/strings followed by that many values.
      const std::string tagName(nextToken(rest));
      const std::string counts(nextToken(rest));
      int ni = 0, nf = 0, ns = 0;
      if (std::sscanf(counts.c_str(), "%d/%d/%d", &ni, &nf, &ns) != 3 || ni < 0 || nf < 0 || ns < 0)
        return fail("tag \"" + tagName + "\": \"" + counts +
                    "\" is not an ints/floats/strings count"),
               scan;
      std::vector<long> ints(ni);
      std::vector<double> floats(nf);
      for (int i = 0; i < ni; ++i) {
        std::string_view tok = nextToken(rest);
        if (!parseInt(tok, &ints[i]) || ints[i] < 0 || ints[i] > std::numeric_limits<int>::max())
          return fail("tag \"" + tagName + "\": \"" + std::string(tok) + "\" is not an index"),
                 scan;
      }
      for (int i = 0; i < nf; ++i) {
        std::string_view tok = nextToken(rest);
        if (!parseNumber(tok, &floats[i]) || !std::isfinite(floats[i]))
          return fail("tag \"" + tagName + "\": \"" + std::string(tok) + "\" is not a number"),
                 scan;
      }
      if (tagName == "crease") {
        if (ni < 2 || ni % 2 != 0 || nf < 1)
          return fail("tag \"crease\" needs pairs of vertex indices and a sharpness"), scan;
        for (int i = 0; i + 1 < ni; i += 2)  // one sharpness for all pairs, or one per pair
          scan.creases.push_back(
              {int(ints[i]), int(ints[i + 1]), float(floats[std::min(i / 2, nf - 1)])});
      } else if (tagName == "corner") {
        if (ni < 1 || nf < 1)
          return fail("tag \"corner\" needs vertex indices and a sharpness"), scan;
        for (int i = 0; i < ni; ++i)
          scan.corners.push_back({int(ints[i]), float(floats[std::min(i, nf - 1)])});
      } else if (tagName == "hole") {
        if (ni < 1) return fail("tag \"hole\" needs face indices"), scan;
        for (long f : ints) scan.holes.push_back(int(f));
      }
      // Other OpenSubdiv tags (interpolateboundary, ...) are read and ignored.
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
      // tinyobjloader keeps face sizes in a byte.
      if (count > 255)
        return fail("face " + std::to_string(face) + " has " + std::to_string(count) +
                    " vertices; at most 255 are supported"),
               scan;
      scan.faceSizes.push_back(count);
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
  }
  // tinyobjloader repeats every tag in every group, so the tags come from the scan.
  if (data.faceSizes != scan.faceSizes)
    return Error{name + ": the faces could not be read consistently"};
  data.creases = std::move(scan.creases);
  data.corners = std::move(scan.corners);
  data.holes = std::move(scan.holes);
  data.faceLines = std::move(scan.faceLines);
  data.vertexLines = std::move(scan.vertexLines);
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
