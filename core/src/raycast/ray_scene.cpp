#include "aspect/raycast/ray_scene.h"

#include <embree3/rtcore.h>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <Eigen/LU>
#include <array>
#include <atomic>
#include <cmath>
#include <limits>
#include <mutex>
#include <string>

#include "aspect/util/log.h"

namespace aspect::raycast {
namespace {

constexpr int kTileSize = 16;                // pixels per tile side
constexpr int kPacketSide = 4;               // 4 x 4 rays per rtcIntersect16
constexpr unsigned kAllMasks = 0xFFFFFFFFu;  // Debian's Embree is built with ray masks on

const char* errorName(RTCError code) {
  switch (code) {
    case RTC_ERROR_NONE:
      return "no error";
    case RTC_ERROR_UNKNOWN:
      return "unknown error";
    case RTC_ERROR_INVALID_ARGUMENT:
      return "invalid argument";
    case RTC_ERROR_INVALID_OPERATION:
      return "invalid operation";
    case RTC_ERROR_OUT_OF_MEMORY:
      return "out of memory";
    case RTC_ERROR_UNSUPPORTED_CPU:
      return "unsupported CPU";
    case RTC_ERROR_CANCELLED:
      return "cancelled";
  }
  return "unknown error";
}

// Rays go to Embree in the tessellation's frame, where its vertices are: origins moved and
// scaled, directions as they are (so distances along a ray are divided by the frame's unit).
void fillRay(const Ray& ray, const LocalFrame& frame, RTCRay* r) {
  const Vec3 o = frame.toLocal(ray.origin);
  r->org_x = static_cast<float>(o.x());
  r->org_y = static_cast<float>(o.y());
  r->org_z = static_cast<float>(o.z());
  r->dir_x = static_cast<float>(ray.direction.x());
  r->dir_y = static_cast<float>(ray.direction.y());
  r->dir_z = static_cast<float>(ray.direction.z());
  r->tnear = static_cast<float>(ray.tNear / frame.unit);
  r->tfar = static_cast<float>(ray.tFar / frame.unit);
  r->time = 0.0f;
  r->mask = kAllMasks;
  r->id = 0;
  r->flags = 0;
}

// Camera rays from affine functions of the pixel coordinates, origin o0 + ox px + oy py and
// direction d0 + dx px + dy py (then normalised): a perspective camera has a fixed origin, an
// orthographic one a fixed direction. The same rays as Camera::ray, for a few multiply-adds.
struct RayGenerator {
  Vec3 o0, ox, oy, d0, dx, dy;

  explicit RayGenerator(const camera::Camera& camera) {
    const Mat3 worldFromCamera = camera.cameraFromWorldRotation().transpose();
    const Mat3 Kinv = camera.K().inverse();
    if (camera.orthographic()) {
      // Camera-space origin (Kinv (px, py, 1)).xy on the plane z = 0.
      o0 = worldFromCamera *
           (Vec3(Kinv(0, 2), Kinv(1, 2), 0.0) - camera.cameraFromWorldTranslation());
      ox = worldFromCamera * Vec3(Kinv(0, 0), Kinv(1, 0), 0.0);
      oy = worldFromCamera * Vec3(Kinv(0, 1), Kinv(1, 1), 0.0);
      d0 = camera.forward();
      dx = dy = Vec3::Zero();
    } else {
      o0 = camera.position();
      ox = oy = Vec3::Zero();
      d0 = worldFromCamera * Kinv.col(2);
      dx = worldFromCamera * Kinv.col(0);
      dy = worldFromCamera * Kinv.col(1);
    }
  }
  Vec3 origin(double px, double py) const { return o0 + px * ox + py * oy; }
  Vec3 direction(double px, double py) const { return (d0 + px * dx + py * dy).normalized(); }
};

// One 4 x 4 packet of camera rays; lanes outside the image are invalid.
struct alignas(64) Packet {
  RTCRayHit16 rayhit;
  int valid[16];
};

void fillPacket(const camera::Camera& camera, const RayGenerator& rays, const LocalFrame& frame,
                int x0, int y0, Packet* p) {
  RTCRay16& r = p->rayhit.ray;
  RTCHit16& h = p->rayhit.hit;
  for (int lane = 0; lane < 16; ++lane) {
    const int x = x0 + lane % kPacketSide, y = y0 + lane / kPacketSide;
    const bool inside = x < camera.width() && y < camera.height();
    p->valid[lane] = inside ? -1 : 0;
    const Vec3 o = frame.toLocal(rays.origin(x + 0.5, y + 0.5)),
               d = rays.direction(x + 0.5, y + 0.5);
    r.org_x[lane] = static_cast<float>(o.x());
    r.org_y[lane] = static_cast<float>(o.y());
    r.org_z[lane] = static_cast<float>(o.z());
    r.dir_x[lane] = static_cast<float>(d.x());
    r.dir_y[lane] = static_cast<float>(d.y());
    r.dir_z[lane] = static_cast<float>(d.z());
    r.tnear[lane] = 0.0f;
    r.tfar[lane] = std::numeric_limits<float>::infinity();
    r.time[lane] = 0.0f;
    r.mask[lane] = kAllMasks;
    r.id[lane] = static_cast<unsigned>(lane);
    r.flags[lane] = 0;
    h.geomID[lane] = RTC_INVALID_GEOMETRY_ID;
    h.instID[0][lane] = RTC_INVALID_GEOMETRY_ID;
  }
}

PixelRect tileRect(const camera::Camera& camera, int tile) {
  const int tilesX = (camera.width() + kTileSize - 1) / kTileSize;
  const int x0 = (tile % tilesX) * kTileSize, y0 = (tile / tilesX) * kTileSize;
  return {x0, y0, std::min(x0 + kTileSize, camera.width()),
          std::min(y0 + kTileSize, camera.height())};
}

int tileCount(const camera::Camera& camera) {
  const int tilesX = (camera.width() + kTileSize - 1) / kTileSize;
  const int tilesY = (camera.height() + kTileSize - 1) / kTileSize;
  return tilesX * tilesY;
}

}  // namespace

struct RayScene::Impl {
  Tessellation tessellation;
  RTCDevice device = nullptr;
  RTCScene scene = nullptr;
  std::mutex errorMutex;
  std::string firstError;

  ~Impl() {
    if (scene) rtcReleaseScene(scene);
    if (device) rtcReleaseDevice(device);
  }

  static void onError(void* user, RTCError code, const char* message) {
    auto* self = static_cast<Impl*>(user);
    const std::string text =
        std::string("Embree: ") + errorName(code) + (message ? std::string(": ") + message : "");
    log(LogLevel::Error, text);
    std::lock_guard lock(self->errorMutex);
    if (self->firstError.empty()) self->firstError = text;
  }

  std::string takeError() {
    std::lock_guard lock(errorMutex);
    return std::exchange(firstError, {});
  }
};

RayScene::RayScene(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
RayScene::RayScene(RayScene&&) noexcept = default;
RayScene& RayScene::operator=(RayScene&&) noexcept = default;
RayScene::~RayScene() = default;

Expected<RayScene> RayScene::create(Tessellation tessellation) {
  auto impl = std::make_unique<Impl>();
  impl->tessellation = std::move(tessellation);
  // No device configuration: in particular no "threads=N", which would cap every TBB loop in
  // the process (DESIGN.md section 4).
  impl->device = rtcNewDevice(nullptr);
  if (!impl->device)
    return Error{std::string("Embree: cannot create a device: ") +
                 errorName(rtcGetDeviceError(nullptr))};
  rtcSetDeviceErrorFunction(impl->device, &Impl::onError, impl.get());

  impl->scene = rtcNewScene(impl->device);
  if (!impl->scene) return Error{"cannot create the Embree scene: " + impl->takeError()};
  // Compact: on a 2.55 M-triangle scene the peak memory of a project command fell from 788 to
  // 641 MB for 0-15% fewer raw rays a second (noisy; rays mapped to charts barely change).
  rtcSetSceneFlags(impl->scene, RTC_SCENE_FLAG_ROBUST | RTC_SCENE_FLAG_COMPACT);
  rtcSetSceneBuildQuality(impl->scene, RTC_BUILD_QUALITY_HIGH);

  const Tessellation& t = impl->tessellation;
  if (t.triangleCount() > 0) {
    RTCGeometry geometry = rtcNewGeometry(impl->device, RTC_GEOMETRY_TYPE_TRIANGLE);
    if (!geometry) return Error{"cannot create the Embree geometry: " + impl->takeError()};
    rtcSetGeometryBuildQuality(geometry, RTC_BUILD_QUALITY_HIGH);
    // Shared buffers: the tessellation lives in Impl, which never moves. Its vertex array has
    // the 16 bytes of padding Embree reads past the last vertex.
    rtcSetSharedGeometryBuffer(geometry, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3,
                               t.vertices().data(), 0, 3 * sizeof(float),
                               static_cast<size_t>(t.vertexCount()));
    rtcSetSharedGeometryBuffer(geometry, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3,
                               t.triangles().data(), 0, 3 * sizeof(uint32_t),
                               static_cast<size_t>(t.triangleCount()));
    rtcCommitGeometry(geometry);
    rtcAttachGeometry(impl->scene, geometry);
    rtcReleaseGeometry(geometry);
  }
  rtcCommitScene(impl->scene);
  if (std::string error = impl->takeError(); !error.empty())
    return Error{"cannot build the ray-casting scene: " + error};
  return RayScene(std::move(impl));
}

const Tessellation& RayScene::tessellation() const {
  return impl_->tessellation;
}

std::optional<SurfaceHit> RayScene::intersect(const Ray& ray) const {
  RTCIntersectContext context;
  rtcInitIntersectContext(&context);
  RTCRayHit rh;
  fillRay(ray, impl_->tessellation.frame(), &rh.ray);
  rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
  rh.hit.primID = RTC_INVALID_GEOMETRY_ID;
  rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
  rtcIntersect1(impl_->scene, &context, &rh);
  if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) return std::nullopt;
  SurfaceHit hit;
  hit.t = rh.ray.tfar * impl_->tessellation.frame().unit;
  hit.position = ray.origin + hit.t * ray.direction;
  hit.triangle = static_cast<int>(rh.hit.primID);
  hit.ptex = impl_->tessellation.ptexAt(hit.triangle, rh.hit.u, rh.hit.v);
  return hit;
}

bool RayScene::occluded(const Ray& ray) const {
  RTCIntersectContext context;
  rtcInitIntersectContext(&context);
  RTCRay r;
  fillRay(ray, impl_->tessellation.frame(), &r);
  rtcOccluded1(impl_->scene, &context, &r);
  return r.tfar == -std::numeric_limits<float>::infinity();
}

namespace {

// Runs `body(tiles)` over every tile index in parallel, each task with its own COHERENT context
// (camera tiles are what Embree's packet traversal is fast for) and packet buffer.
template <class Body>
void forEachTile(const camera::Camera& camera, const Body& body) {
  tbb::parallel_for(tbb::blocked_range<int>(0, tileCount(camera), 1),
                    [&](const tbb::blocked_range<int>& tiles) {
                      RTCIntersectContext context;
                      rtcInitIntersectContext(&context);
                      context.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
                      Packet packet;
                      for (int tile = tiles.begin(); tile < tiles.end(); ++tile)
                        if (!body(tileRect(camera, tile), &context, &packet)) return;
                    });
}

// Traces the tile's rays packet by packet and calls onPacket(packet, x0, y0) after each.
template <class OnPacket>
void tracePackets(RTCScene scene, const LocalFrame& frame, const camera::Camera& camera,
                  const RayGenerator& rays, const PixelRect& rect, RTCIntersectContext* context,
                  Packet* packet, const OnPacket& onPacket) {
  for (int y0 = rect.y0; y0 < rect.y1; y0 += kPacketSide)
    for (int x0 = rect.x0; x0 < rect.x1; x0 += kPacketSide) {
      fillPacket(camera, rays, frame, x0, y0, packet);
      rtcIntersect16(packet->valid, scene, context, &packet->rayhit);
      onPacket(*packet, x0, y0);
    }
}

}  // namespace

bool RayScene::castImage(const camera::Camera& camera,
                         const std::function<bool(const TileHits&)>& onTile,
                         const PixelRect* region) const {
  std::atomic<bool> cancelled{false};
  const Tessellation& tess = impl_->tessellation;
  const RayGenerator rays(camera);
  forEachTile(camera, [&](const PixelRect& rect, RTCIntersectContext* context, Packet* packet) {
    if (cancelled.load(std::memory_order_relaxed)) return false;
    if (region && (rect.x1 <= region->x0 || region->x1 <= rect.x0 || rect.y1 <= region->y0 ||
                   region->y1 <= rect.y0))
      return true;
    std::array<std::optional<SurfaceHit>, kTileSize * kTileSize> hits;
    const int stride = rect.width();
    tracePackets(
        impl_->scene, tess.frame(), camera, rays, rect, context, packet,
        [&](const Packet& p, int x0, int y0) {
          for (int lane = 0; lane < 16; ++lane) {
            if (!p.valid[lane] || p.rayhit.hit.geomID[lane] == RTC_INVALID_GEOMETRY_ID) continue;
            const int x = x0 + lane % kPacketSide, y = y0 + lane / kPacketSide;
            SurfaceHit& hit = hits[size_t((y - rect.y0) * stride + (x - rect.x0))].emplace();
            // The packet's directions are unit vectors, so Embree's t is the distance.
            const Vec3 d = rays.direction(x + 0.5, y + 0.5);
            const double t = p.rayhit.ray.tfar[lane] * tess.frame().unit;
            hit.position = rays.origin(x + 0.5, y + 0.5) + t * d;
            hit.t = t;
            hit.triangle = static_cast<int>(p.rayhit.hit.primID[lane]);
            hit.ptex = tess.ptexAt(hit.triangle, p.rayhit.hit.u[lane], p.rayhit.hit.v[lane]);
          }
        });
    const TileHits tileHits{rect,
                            std::span(hits).first(size_t(rect.width()) * size_t(rect.height()))};
    if (!onTile(tileHits)) {
      cancelled.store(true, std::memory_order_relaxed);
      return false;
    }
    return true;
  });
  return !cancelled.load();
}

int64_t RayScene::castImageRaw(const camera::Camera& camera) const {
  std::atomic<int64_t> total{0};
  const RayGenerator rays(camera);
  forEachTile(camera, [&](const PixelRect& rect, RTCIntersectContext* context, Packet* packet) {
    int64_t count = 0;
    tracePackets(impl_->scene, impl_->tessellation.frame(), camera, rays, rect, context, packet,
                 [&](const Packet& p, int, int) {
                   for (int lane = 0; lane < 16; ++lane)
                     count += p.valid[lane] && p.rayhit.hit.geomID[lane] != RTC_INVALID_GEOMETRY_ID;
                 });
    total.fetch_add(count, std::memory_order_relaxed);
    return true;
  });
  return total.load();
}

SurfaceHit refineToLimit(const subd::LimitSurface& surface, const Ray& ray, const SurfaceHit& hit,
                         int maxSteps) {
  if (hit.ptex.face < 0 || !surface.hasSurface(hit.ptex.face)) return hit;
  double t = hit.t, u = hit.ptex.u, v = hit.ptex.v;
  for (int step = 0;; ++step) {
    const subd::LimitPoint p = surface.evaluate({hit.ptex.face, u, v});
    const Vec3 onRay = ray.origin + t * ray.direction;
    const Vec3 residual = onRay - p.P;
    const double scale = onRay.norm() + p.P.norm() + ray.origin.norm();
    if (residual.norm() <= 1e-12 * scale) {
      if (!(t >= ray.tNear && t <= ray.tFar)) return hit;
      SurfaceHit refined = hit;
      refined.t = t;
      refined.position = onRay;
      refined.ptex = {hit.ptex.face, u, v};
      return refined;
    }
    if (step >= maxSteps) return hit;
    // Newton on F(t, u, v) = o + t d - S(u, v): J = [d, -Du, -Dv].
    Mat3 J;
    J.col(0) = ray.direction;
    J.col(1) = -p.Du;
    J.col(2) = -p.Dv;
    const double det = J.determinant();
    if (!(std::abs(det) > 1e-14 * ray.direction.norm() * p.Du.norm() * p.Dv.norm())) return hit;
    const Vec3 delta = J.inverse() * residual;
    t -= delta[0];
    u = std::clamp(u - delta[1], 0.0, 1.0);
    v = std::clamp(v - delta[2], 0.0, 1.0);
    if (!std::isfinite(t)) return hit;
  }
}

}  // namespace aspect::raycast
