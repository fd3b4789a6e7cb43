#include <tiny_obj_loader.h>

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstring>
#include <iterator>
#include <limits>
#include <sstream>

#include "aspect/mesh/control_mesh.h"
#include "aspect/util/atomic_file.h"
#include "aspect/util/input_file.h"
#include "aspect/util/log.h"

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
  long textureCoordinates = 0, normals = 0, unknownStatements = 0;
  Status status;
};

// Warnings about a file, at most a few in full and then one count, so that a garbage file
// cannot flood the terminal.
class FileWarnings {
 public:
  FileWarnings(const std::string& name, std::string rest) : name_(name), rest_(std::move(rest)) {}
  ~FileWarnings() {
    if (count_ > kShown)
      log(LogLevel::Warning, name_ + ": " + std::to_string(count_ - kShown) + " more " + rest_);
  }
  FileWarnings(const FileWarnings&) = delete;
  FileWarnings& operator=(const FileWarnings&) = delete;

  void warn(const std::string& what) {
    if (++count_ <= kShown) log(LogLevel::Warning, name_ + ": " + what);
  }

 private:
  static constexpr long kShown = 5;
  const std::string& name_;
  std::string rest_;
  long count_ = 0;
};

// A token as it may be shown on a terminal: control and non-ASCII bytes as '?', at most 24.
std::string printable(std::string_view tok) {
  std::string out;
  for (char c : tok.substr(0, 24)) out += (c >= 0x20 && c < 0x7f) ? c : '?';
  if (tok.size() > 24) out += "...";
  return out;
}

// Statements Aspect does not use but that are ordinary in OBJ files: ignored without a word.
bool isQuietlyIgnored(std::string_view cmd) {
  static constexpr std::string_view kKnown[] = {"vp", "g", "o", "s", "mtllib", "usemtl", "l", "p"};
  return cmd.front() == '#' ||
         std::find(std::begin(kKnown), std::end(kKnown), cmd) != std::end(kKnown);
}

// The next line of `text` from `pos`, ending at LF, CRLF or a lone CR (as tinyobjloader splits).
bool nextLine(std::string_view text, size_t& pos, std::string_view& line) {
  if (pos >= text.size()) return false;
  const size_t end = text.find_first_of("\r\n", pos);
  if (end == std::string_view::npos) {
    line = text.substr(pos);
    pos = text.size();
    return true;
  }
  line = text.substr(pos, end - pos);
  pos = end + (text[end] == '\r' && end + 1 < text.size() && text[end + 1] == '\n' ? 2 : 1);
  return true;
}

// Resolves an OBJ index (1-based, negative counts back from the last element) against `count`
// elements; 0 when it is not an index at all, -1 when it is out of range.
long resolveIndex(std::string_view text, long count, bool* isZero) {
  long index = 0;
  auto [ptr, ec] = std::from_chars(text.data(), text.data() + text.size(), index);
  *isZero = false;
  if (text.empty() || ec != std::errc() || ptr != text.data() + text.size()) return 0;
  if (index == 0) {
    *isZero = true;
    return -1;
  }
  const long resolved = index < 0 ? count + index + 1 : index;
  return resolved < 1 || resolved > count ? -1 : resolved;
}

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

// "ints/floats/strings", three counts of at most a line's length; false if it is not that.
bool parseTagCounts(std::string_view text, long* ni, long* nf, long* ns) {
  long* counts[3] = {ni, nf, ns};
  for (int i = 0; i < 3; ++i) {
    const size_t slash = i < 2 ? text.find('/') : text.size();
    if (slash == std::string_view::npos) return false;
    if (!parseInt(text.substr(0, slash), counts[i]) || *counts[i] < 0 ||
        *counts[i] > std::numeric_limits<int>::max())
      return false;
    text.remove_prefix(std::min(text.size(), slash + 1));
  }
  return true;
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

long countTokens(std::string_view s) {
  long count = 0;
  while (!nextToken(s).empty()) ++count;
  return count;
}

LineScan scanLines(std::string_view text, const std::string& name) {
  LineScan scan;
  FileWarnings unknown(name, "lines with statements Aspect does not read were ignored");
  std::string_view line;
  size_t pos = 0;
  int lineNumber = 0;
  long vertexCount = 0;
  auto fail = [&](const std::string& what) {
    scan.status = Error{name + ": line " + std::to_string(lineNumber) + ": " + what};
  };
  while (nextLine(text, pos, line)) {
    ++lineNumber;
    std::string_view rest(line);
    std::string_view cmd = nextToken(rest);
    if (cmd.empty()) continue;
    if (cmd == "vt") {
      ++scan.textureCoordinates;
    } else if (cmd == "vn") {
      ++scan.normals;
    } else if (cmd == "v") {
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
      long ni = 0, nf = 0, ns = 0;
      if (!parseTagCounts(counts, &ni, &nf, &ns))
        return fail("tag \"" + tagName + "\": \"" + printable(counts) +
                    "\" is not an ints/floats/strings count"),
               scan;
      // The counts are held to the values the line has before anything is allocated for them
      // (fuzzing: "t crease 2/133333333334/0" asked for 1.5 GB).
      if (const long values = countTokens(rest); ni + nf + ns > values)
        return fail("tag \"" + tagName + "\": \"" + counts + "\" announces " +
                    std::to_string(ni + nf + ns) + " values but the line has " +
                    std::to_string(values)),
               scan;
      std::vector<long> ints(static_cast<size_t>(ni));
      std::vector<double> floats(static_cast<size_t>(nf));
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
          scan.creases.push_back({int(ints[i]), int(ints[i + 1]),
                                  float(floats[size_t(std::min<long>(i / 2, nf - 1))])});
      } else if (tagName == "corner") {
        if (ni < 1 || nf < 1)
          return fail("tag \"corner\" needs vertex indices and a sharpness"), scan;
        for (int i = 0; i < ni; ++i)
          scan.corners.push_back({int(ints[i]), float(floats[size_t(std::min<long>(i, nf - 1))])});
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
        // v, v/vt, v//vn or v/vt/vn; texture and normal indices are not used but must be valid,
        // or the file is not what it claims to be.
        std::string_view parts[3];
        int partCount = 0;
        for (std::string_view t = tok; partCount < 4; ++partCount) {
          const size_t slash = t.find('/');
          if (partCount < 3) parts[partCount] = t.substr(0, slash);
          if (slash == std::string_view::npos) break;
          t = t.substr(slash + 1);
        }
        const std::string faceName = "face " + std::to_string(face);
        if (partCount > 2)
          return fail(faceName + ": \"" + printable(tok) +
                      "\" is not an index (v, v/vt, v//vn or v/vt/vn)"),
                 scan;
        struct Kind {
          const char* singular;
          const char* plural;
          long count;
        };
        const Kind kinds[3] = {
            {"vertex", "vertices", vertexCount},
            {"texture coordinate", "texture coordinates", scan.textureCoordinates},
            {"normal", "normals", scan.normals}};
        for (int k = 0; k <= partCount; ++k) {
          if (k == 1 && parts[1].empty() && partCount == 2) continue;  // v//vn
          bool isZero = false;
          const long resolved = resolveIndex(parts[k], kinds[k].count, &isZero);
          if (isZero)
            return fail(faceName + " uses " + kinds[k].singular +
                        " index 0 (OBJ indices start at 1)"),
                   scan;
          if (resolved == 0)
            return fail(
                       faceName + ": \"" + printable(tok) + "\" is not " +
                       (k == 0 ? "a vertex index" : "an index triple (v, v/vt, v//vn or v/vt/vn)")),
                   scan;
          if (resolved < 0)
            return fail(faceName + " refers to " + kinds[k].singular + " " + std::string(parts[k]) +
                        " but only " + std::to_string(kinds[k].count) + " " +
                        (kinds[k].count == 1 ? kinds[k].singular + std::string(" precedes it")
                                             : kinds[k].plural + std::string(" precede it"))),
                   scan;
        }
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
    } else if (!isQuietlyIgnored(cmd)) {
      ++scan.unknownStatements;
      unknown.warn("line " + std::to_string(lineNumber) + ": \"" + printable(cmd) +
                   "\" is not a statement Aspect reads; the line is ignored");
    }
  }
  return scan;
}

}  // namespace

Expected<ObjFile> readObjData(const fs::path& path) {
  auto text = readInputFile(path, kMeshFileLimit);
  if (!text.ok()) return text.error();
  return parseObjData(std::move(*text), path.string());
}

Expected<ObjFile> parseObjData(std::string text, const std::string& name) {
  ObjFile file;
  // Editors on Windows start UTF-8 files with a byte-order mark; left in, it hides the first
  // statement of the file.
  if (text.starts_with("\xEF\xBB\xBF")) {
    text.erase(0, 3);
    file.byteOrderMark = true;
  }
  if (text.find('\0') != std::string::npos)
    return Error{name + ": is a binary file, not an OBJ mesh"};

  LineScan scan = scanLines(text, name);
  if (!scan.status.ok()) return scan.status.error();

  tinyobj::ObjReaderConfig config;
  config.triangulate = false;  // keep n-gons: Catmull-Clark treats them natively
  config.vertex_color = false;
  config.mtl_search_path = "";
  tinyobj::ObjReader reader;
  // Parsed from memory so that a missing .mtl next to the file is not an error.
  if (!reader.ParseFromString(text, "", config)) {
    std::string why = reader.Error();
    while (!why.empty() && (why.back() == '\n' || why.back() == '.')) why.pop_back();
    return Error{name + ": " + (why.empty() ? "not a readable OBJ file" : why)};
  }
  std::string().swap(text);  // the text of a large mesh is no longer needed

  const tinyobj::attrib_t& attrib = reader.GetAttrib();
  MeshData& data = file.data;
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
  if (data.faceSizes != scan.faceSizes || data.positions.size() != scan.vertexLines.size())
    return Error{name + ": the faces could not be read consistently"};
  data.creases = std::move(scan.creases);
  data.corners = std::move(scan.corners);
  data.holes = std::move(scan.holes);
  data.faceLines = std::move(scan.faceLines);
  data.vertexLines = std::move(scan.vertexLines);
  file.textureCoordinates = scan.textureCoordinates;
  file.normals = scan.normals;
  file.unknownStatements = scan.unknownStatements;
  return file;
}

Expected<ControlMesh> readObj(const fs::path& path) {
  auto text = readInputFile(path, kMeshFileLimit);
  if (!text.ok()) return text.error();
  return parseObj(std::move(*text), path.string());
}

Expected<ControlMesh> parseObj(std::string text, const std::string& name) {
  auto file = parseObjData(std::move(text), name);
  if (!file.ok()) return file.error();
  const std::vector<int> vertexLines = file->data.vertexLines;
  auto mesh = ControlMesh::create(std::move(file->data), name);
  if (!mesh.ok()) return mesh;
  // A vertex no face uses has no chart and no limit surface: most likely an export mistake.
  FileWarnings unused(name, "vertices are used by no face and are ignored");
  for (int v = 0; v < mesh->vertexCount(); ++v)
    if (!mesh->isUsedVertex(v)) {
      const int line = v < int(vertexLines.size()) ? vertexLines[v] : 0;
      unused.warn("line " + std::to_string(line) + ": vertex " + std::to_string(v + 1) +
                  " is used by no face and is ignored (aspect repair drops it)");
    }
  return mesh;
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
