// A tessellation kept on disk, so that commands after the first do not build it again:
//   char[8]        magic "ASPTESS\0"
//   uint32         format version (kVersion)
//   uint32         triangle record size (kParamBytes)
//   uint64         key (Tessellation::keyOf)
//   uint64         vertex count V, triangle count T, mesh edge count E
//   double[3], 1   frame origin and unit; double tolerance
//   double[3], [3] bounds min and max
//   int32, int32   finest segments per edge, zero
//   float          vertices[3 V + 4]  (frame coordinates, then Embree's padding)
//   uint32         triangles[3 T]
//   record         params[T]: int32 ptex face, float u[3], float v[3], int8 warp corner,
//                  3 zero bytes, float warp p, float warp q
//   int32          segments per mesh edge[E]
//   uint64         checksum (fnv1a of every byte before it)
// Little-endian, as the machines Aspect runs on; a cache, so never moved between kinds of machine
// (a file from another kind reads as damaged and is rebuilt).

#include <algorithm>
#include <cmath>
#include <cstring>
#include <fstream>
#include <string>
#include <string_view>

#include "aspect/raycast/tessellation.h"
#include "aspect/util/atomic_file.h"
#include "aspect/util/hash.h"
#include "aspect/util/input_file.h"

namespace aspect::raycast {
namespace {

constexpr char kMagic[8] = {'A', 'S', 'P', 'T', 'E', 'S', 'S', '\0'};
// Raise when the tessellation's construction changes, so older caches are rebuilt.
constexpr uint32_t kVersion = 1;
constexpr uint32_t kParamBytes = 4 + 12 + 12 + 4 + 8;
constexpr size_t kHeaderBytes = 8 + 4 + 4 + 8 + 3 * 8 + 5 * 8 + 6 * 8 + 8;
constexpr InputLimit kTessellationFileLimit{64 * kGiB, "a tessellation file"};

class Writer {
 public:
  explicit Writer(size_t reserve) { bytes_.reserve(reserve); }
  template <class T>
  void put(const T& value) {
    bytes_.append(reinterpret_cast<const char*>(&value), sizeof(T));
  }
  template <class T>
  void putArray(const T* values, size_t count) {
    bytes_.append(reinterpret_cast<const char*>(values), count * sizeof(T));
  }
  std::string& bytes() { return bytes_; }

 private:
  std::string bytes_;
};

class Reader {
 public:
  explicit Reader(std::string_view bytes) : bytes_(bytes) {}
  template <class T>
  T get() {
    T value;
    std::memcpy(&value, bytes_.data() + at_, sizeof(T));
    at_ += sizeof(T);
    return value;
  }
  template <class T>
  void getArray(T* values, size_t count) {
    std::memcpy(values, bytes_.data() + at_, count * sizeof(T));
    at_ += count * sizeof(T);
  }

 private:
  std::string_view bytes_;
  size_t at_ = 0;
};

void hashMesh(const mesh::ControlMesh& mesh, uint64_t& h) {
  h = fnv1a(h, mesh.positions().data(), mesh.positions().size() * sizeof(Vec3));
  for (int f = 0; f < mesh.faceCount(); ++f) {
    const auto verts = mesh.faceVertices(f);
    const int n = static_cast<int>(verts.size()), hole = mesh.isHole(f);
    h = fnv1a(h, &n, sizeof n);
    h = fnv1a(h, verts.data(), verts.size() * sizeof(int));
    h = fnv1a(h, &hole, sizeof hole);
  }
  for (const mesh::CreaseTag& c : mesh.creases()) {
    h = fnv1a(h, &c.v0, sizeof c.v0);
    h = fnv1a(h, &c.v1, sizeof c.v1);
    h = fnv1a(h, &c.sharpness, sizeof c.sharpness);
  }
  for (const mesh::CornerTag& c : mesh.corners()) {
    h = fnv1a(h, &c.vertex, sizeof c.vertex);
    h = fnv1a(h, &c.sharpness, sizeof c.sharpness);
  }
}

}  // namespace

uint64_t Tessellation::keyOf(const subd::LimitSurface& surface,
                             const TessellationOptions& options) {
  uint64_t h = kFnvOffsetBasis;
  h = fnv1a(h, &kVersion, sizeof kVersion);
  hashMesh(surface.mesh(), h);
  const int counts[5] = {options.minSegmentsPerEdge, options.maxSegmentsPerEdge,
                         surface.options().approxLevelSmooth, surface.options().approxLevelSharp,
                         surface.options().farAboveValence};
  h = fnv1a(h, &options.relativeTolerance, sizeof options.relativeTolerance);
  return fnv1a(h, counts, sizeof counts);
}

Status Tessellation::write(const std::filesystem::path& path, uint64_t key) const {
  const size_t T = params_.size(), E = edgeSegments_.size();
  Writer w(kHeaderBytes + vertices_.size() * 4 + triangles_.size() * 4 + T * kParamBytes + E * 4 +
           8);
  w.putArray(kMagic, 8);
  w.put(kVersion);
  w.put(kParamBytes);
  w.put(key);
  w.put(uint64_t(vertexCount_));
  w.put(uint64_t(T));
  w.put(uint64_t(E));
  w.putArray(frame_.origin.data(), 3);
  w.put(frame_.unit);
  w.put(tolerance_);
  w.putArray(bounds_.min.data(), 3);
  w.putArray(bounds_.max.data(), 3);
  w.put(int32_t(segmentsPerEdge_));
  w.put(int32_t(0));
  w.putArray(vertices_.data(), vertices_.size());
  w.putArray(triangles_.data(), triangles_.size());
  for (const TriangleParam& p : params_) {
    // Field by field: the struct's padding bytes are not the file's.
    w.put(int32_t(p.ptexFace));
    w.putArray(p.u, 3);
    w.putArray(p.v, 3);
    w.put(p.warpCorner);
    w.putArray("\0\0\0", 3);
    w.put(p.warpP);
    w.put(p.warpQ);
  }
  w.putArray(edgeSegments_.data(), E);
  w.put(fnv1a(kFnvOffsetBasis, w.bytes().data(), w.bytes().size()));
  return writeFileAtomically(path, w.bytes());
}

Expected<Tessellation> Tessellation::read(const std::filesystem::path& path,
                                          const subd::LimitSurface& surface, uint64_t key) {
  const std::string name = path.string();
  auto size = checkInputFile(path, kTessellationFileLimit);
  if (!size) return size.error();
  auto damaged = [&](const std::string& why) { return Error{name + ": damaged (" + why + ")"}; };
  // Read straight into the arrays (a copy of the whole file would double the peak memory), the
  // checksum kept as it goes.
  std::ifstream in(path, std::ios::binary);
  uint64_t hash = kFnvOffsetBasis;
  auto readHashed = [&](void* to, size_t bytes) {
    if (!in.read(static_cast<char*>(to), std::streamsize(bytes))) return false;
    hash = fnv1a(hash, to, bytes);
    return true;
  };
  char header[kHeaderBytes];
  if (*size < kHeaderBytes + 8 || !readHashed(header, kHeaderBytes) ||
      std::memcmp(header, kMagic, 8) != 0)
    return damaged("not a tessellation file");
  Reader r(std::string_view(header, kHeaderBytes));
  char magic[8];
  r.getArray(magic, 8);
  const uint32_t version = r.get<uint32_t>(), paramBytes = r.get<uint32_t>();
  if (version != kVersion || paramBytes != kParamBytes)
    return Error{name + ": stale (format version " + std::to_string(version) + ", this Aspect " +
                 std::to_string(kVersion) + ")"};
  if (r.get<uint64_t>() != key) return Error{name + ": stale (made for another mesh or settings)"};
  const uint64_t V = r.get<uint64_t>(), T = r.get<uint64_t>(), E = r.get<uint64_t>();
  const mesh::ControlMesh& mesh = surface.mesh();
  if (E != uint64_t(mesh.edgeCount()) || V > (uint64_t(1) << 32) || T > (uint64_t(1) << 34))
    return damaged("its counts do not fit the mesh");
  const uint64_t expected =
      kHeaderBytes + (3 * V + 4) * 4 + 3 * T * 4 + T * kParamBytes + E * 4 + 8;
  if (*size != expected)
    return damaged(std::to_string(*size) + " bytes where its counts need " +
                   std::to_string(expected));

  Tessellation t;
  r.getArray(t.frame_.origin.data(), 3);
  t.frame_.unit = r.get<double>();
  t.tolerance_ = r.get<double>();
  r.getArray(t.bounds_.min.data(), 3);
  r.getArray(t.bounds_.max.data(), 3);
  t.segmentsPerEdge_ = r.get<int32_t>();
  t.vertexCount_ = static_cast<int>(V);
  t.vertices_.resize(3 * V + 4);
  t.triangles_.resize(3 * T);
  t.params_.resize(T);
  t.edgeSegments_.resize(E);
  const char* shortRead = "shorter than its counts need";
  if (!readHashed(t.vertices_.data(), t.vertices_.size() * 4) ||
      !readHashed(t.triangles_.data(), t.triangles_.size() * 4))
    return damaged(shortRead);
  const int ptexFaces = mesh.ptexFaceCount();
  auto unit = [](float x) { return x >= 0.0f && x <= 1.0f; };  // false for NaN
  bool outside = false;
  constexpr size_t kChunk = 4096;  // records per read
  std::vector<char> records(kChunk * kParamBytes);
  for (size_t first = 0; first < T; first += kChunk) {
    const size_t count = std::min<size_t>(kChunk, T - first);
    if (!readHashed(records.data(), count * kParamBytes)) return damaged(shortRead);
    Reader rr(std::string_view(records.data(), count * kParamBytes));
    for (size_t i = 0; i < count; ++i) {
      TriangleParam& p = t.params_[first + i];
      p.ptexFace = rr.get<int32_t>();
      rr.getArray(p.u, 3);
      rr.getArray(p.v, 3);
      p.warpCorner = rr.get<int8_t>();
      char pad[3];
      rr.getArray(pad, 3);
      p.warpP = rr.get<float>();
      p.warpQ = rr.get<float>();
      outside = outside || p.ptexFace < 0 || p.ptexFace >= ptexFaces ||
                !surface.hasSurface(p.ptexFace) || !unit(p.u[0]) || !unit(p.u[1]) ||
                !unit(p.u[2]) || !unit(p.v[0]) || !unit(p.v[1]) || !unit(p.v[2]) ||
                p.warpCorner < -1 || p.warpCorner > 3 || !(p.warpP > 0.0f) || !(p.warpQ > 0.0f) ||
                !std::isfinite(p.warpP) || !std::isfinite(p.warpQ);
    }
  }
  if (!readHashed(t.edgeSegments_.data(), E * 4)) return damaged(shortRead);
  uint64_t stored = 0;
  if (!in.read(reinterpret_cast<char*>(&stored), 8)) return damaged(shortRead);
  if (stored != hash) return damaged("checksum mismatch");
  // Sound bytes, but are they a tessellation of this mesh? (A file written by a buggy or
  // foreign program must not make the ray caster read out of bounds.)
  if (outside) return damaged("a triangle outside the mesh's faces");
  for (uint32_t index : t.triangles_)
    if (index >= V) return damaged("a triangle corner past the vertices");
  for (float x : t.vertices_)
    if (!std::isfinite(x)) return damaged("a vertex that is not a number");
  if (!(t.frame_.unit > 0.0) || !std::isfinite(t.frame_.unit) || !t.frame_.origin.allFinite() ||
      !(t.tolerance_ > 0.0))
    return damaged("its frame");
  return t;
}

}  // namespace aspect::raycast
