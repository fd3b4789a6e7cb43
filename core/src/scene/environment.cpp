#include "aspect/scene/environment.h"

#include <embree3/rtcore.h>

#include <algorithm>
#include <cmath>

namespace aspect::scene {
namespace {

double fract(double x) {
  return x - std::floor(x);
}

double smoothstep(double a, double b, double x) {
  const double t = std::clamp((x - a) / (b - a), 0.0, 1.0);
  return t * t * (3.0 - 2.0 * t);
}

Vec3 mix(const Vec3& a, const Vec3& b, double t) {
  return (1.0 - t) * a + t * b;
}

}  // namespace

Vec3 patternColour(Pattern pattern, double u, double v) {
  switch (pattern) {
    case Pattern::Plain:
      return Vec3::Ones();
    case Pattern::FloorTiles: {
      // One tile per unit; the grout is a thin dark border; alternate tiles warm and cool, with
      // a faint diagonal grain so reflections of the floor are not flat.
      const double fu = fract(u), fv = fract(v);
      const double edge = std::min({fu, 1.0 - fu, fv, 1.0 - fv});
      const bool odd = (int(std::floor(u)) + int(std::floor(v))) & 1;
      const Vec3 tile = odd ? Vec3(0.85, 0.72, 0.55) : Vec3(0.55, 0.62, 0.70);
      const double grain = 0.93 + 0.07 * std::sin(40.0 * (fu + 0.6 * fv));
      return mix(Vec3(0.12, 0.11, 0.10), grain * tile, smoothstep(0.015, 0.035, edge));
    }
    case Pattern::WallPanels: {
      // Vertical stripes of three colours per unit of u; below v = 0.18 a darker dado.
      const double fu = fract(u);
      const Vec3 stripe = fu < 0.4   ? Vec3(0.80, 0.30, 0.25)
                          : fu < 0.7 ? Vec3(0.90, 0.85, 0.60)
                                     : Vec3(0.25, 0.45, 0.70);
      const double dado = smoothstep(0.17, 0.19, v);
      return mix(Vec3(0.30, 0.22, 0.15), stripe, dado);
    }
    case Pattern::Bark: {
      const double band = 0.5 + 0.5 * std::sin(2.0 * kPi * v);
      return mix(Vec3(0.35, 0.25, 0.15), Vec3(0.65, 0.50, 0.32), smoothstep(0.3, 0.7, band));
    }
    case Pattern::Frond: {
      // Leaf along u: a pale midrib at v = 0.5 and darker edges.
      const double across = std::abs(fract(v) - 0.5) * 2.0;
      const Vec3 leaf = mix(Vec3(0.25, 0.65, 0.20), Vec3(0.10, 0.35, 0.10), across * across);
      return mix(Vec3(0.75, 0.85, 0.45), leaf, smoothstep(0.03, 0.08, across));
    }
    case Pattern::Checker: {
      const bool odd = (int(std::floor(2.0 * u)) + int(std::floor(2.0 * v))) & 1;
      return odd ? Vec3::Ones() : Vec3::Zero();
    }
  }
  return Vec3::Ones();
}

EnvironmentDescription paperRoom() {
  // Dimensions in world units (metres, say); the object sits in a unit-ish ball at the origin.
  const double floorY = -3.0, ceilingY = 4.5, wallX = 5.0, farZ = -7.0, nearZ = 5.0;
  const double height = ceilingY - floorY, width = 2 * wallX, depth = nearZ - farZ;
  EnvironmentDescription room;
  room.ambientIrradiance = 0.5;
  room.lightmapSpacing = 0.2;
  auto diffuse = [](std::string name, Vec3 origin, Vec3 edgeU, Vec3 edgeV, Vec3 colour,
                    Pattern pattern = Pattern::Plain, Vec2 repeat = Vec2::Ones()) {
    Panel p;
    p.name = std::move(name);
    p.origin = origin;
    p.edgeU = edgeU;
    p.edgeV = edgeV;
    p.colour = colour;
    p.pattern = pattern;
    p.patternRepeat = repeat;
    return p;
  };
  auto emitter = [](std::string name, Vec3 origin, Vec3 edgeU, Vec3 edgeV, Vec3 radiance,
                    int samples) {
    Panel p;
    p.name = std::move(name);
    p.kind = Panel::Kind::Emitter;
    p.origin = origin;
    p.edgeU = edgeU;
    p.edgeV = edgeV;
    p.colour = radiance;
    p.lightSamples = samples;
    return p;
  };
  auto& panels = room.panels;
  // Fronts face into the room. Floor: tiles of 1 x 1.
  panels.push_back(diffuse("floor", Vec3(-wallX, floorY, nearZ), Vec3(width, 0, 0),
                           Vec3(0, 0, -depth), Vec3::Ones(), Pattern::FloorTiles,
                           Vec2(width, depth)));
  panels.push_back(diffuse("ceiling", Vec3(-wallX, ceilingY, farZ), Vec3(width, 0, 0),
                           Vec3(0, 0, depth), Vec3(0.80, 0.80, 0.78)));
  // The textured wall, on the left (x = -5): stripes 1.5 wide, running along z.
  panels.push_back(diffuse("patterned wall", Vec3(-wallX, floorY, nearZ), Vec3(0, 0, -depth),
                           Vec3(0, height, 0), Vec3::Ones(), Pattern::WallPanels,
                           Vec2(depth / 1.5, 1.0)));
  panels.push_back(diffuse("right wall", Vec3(wallX, floorY, farZ), Vec3(0, 0, depth),
                           Vec3(0, height, 0), Vec3(0.70, 0.72, 0.68)));
  panels.push_back(diffuse("window wall", Vec3(-wallX, floorY, farZ), Vec3(width, 0, 0),
                           Vec3(0, height, 0), Vec3(0.75, 0.75, 0.80)));
  panels.push_back(diffuse("back wall", Vec3(wallX, floorY, nearZ), Vec3(-width, 0, 0),
                           Vec3(0, height, 0), Vec3(0.60, 0.55, 0.50)));
  // Two very bright windows (daylight, slightly blue), just in front of the far wall so shadow
  // rays that end on them are not stopped by the wall behind.
  const Vec3 daylight(14.0, 15.0, 17.0);
  for (int i = 0; i < 2; ++i) {
    const double x0 = i == 0 ? -3.6 : 1.4;
    panels.push_back(emitter(i == 0 ? "left window" : "right window", Vec3(x0, -1.2, farZ + 0.01),
                             Vec3(2.2, 0, 0), Vec3(0, 3.6, 0), daylight, 5));
  }
  // The overhead light, just under the ceiling, facing down.
  panels.push_back(emitter("overhead light", Vec3(-0.8, ceilingY - 0.01, -0.8), Vec3(1.6, 0, 0),
                           Vec3(0, 0, 1.6), Vec3(9.0, 8.5, 7.5), 4));
  // Two floor lamps (warm floods) in front of the object, tilted up toward it.
  for (int i = 0; i < 2; ++i) {
    const double side = i == 0 ? -1.0 : 1.0;
    const Vec3 centre(2.4 * side, floorY + 0.45, 2.2);
    const Vec3 toObject = (Vec3::Zero() - centre).normalized();
    const Vec3 across = Vec3::UnitY().cross(toObject).normalized();
    const Vec3 up = toObject.cross(across).normalized();
    Panel lamp =
        emitter(i == 0 ? "left floor lamp" : "right floor lamp", centre - 0.2 * across - 0.2 * up,
                0.4 * up, 0.4 * across, Vec3(90.0, 68.0, 40.0), 2);
    if (lamp.normal().dot(toObject) < 0) std::swap(lamp.edgeU, lamp.edgeV);
    panels.push_back(lamp);
    // The lamp's housing behind the light, so it is a thing standing on the floor.
    const Vec3 base = centre - 0.12 * toObject;
    panels.push_back(diffuse(lamp.name + " housing", base - 0.22 * across - 0.22 * up,
                             0.44 * across, 0.44 * up, Vec3(0.15, 0.15, 0.17)));
    if (panels.back().normal().dot(toObject) > 0)
      std::swap(panels.back().edgeU, panels.back().edgeV);
  }
  // The mirror on the floor under the object.
  Panel mirror = diffuse("mirror", Vec3(-1.6, floorY + 0.01, 1.6), Vec3(3.2, 0, 0),
                         Vec3(0, 0, -3.2), Vec3(0.90, 0.90, 0.92));
  mirror.kind = Panel::Kind::Mirror;
  panels.push_back(mirror);
  // A palm tree: a trunk of square segments from the floor behind and to the right, arching
  // over the object; fronds spreading from its crown above the object.
  const Vec3 base(3.2, floorY, -2.2), control(3.0, 2.8, -1.6), crown(0.5, 2.6, -0.3);
  auto trunkAt = [&](double s) {
    return (1 - s) * (1 - s) * base + 2 * s * (1 - s) * control + s * s * crown;
  };
  const int segments = 7;
  for (int i = 0; i < segments; ++i) {
    const Vec3 a = trunkAt(double(i) / segments), b = trunkAt(double(i + 1) / segments);
    const Vec3 axis = b - a;
    const Vec3 side1 = axis.cross(Vec3::UnitZ()).normalized();
    const Vec3 side2 = axis.normalized().cross(side1).normalized();
    const double r = 0.16 - 0.06 * i / segments;
    const Vec3 corners[4] = {a + r * (side1 + side2), a + r * (-side1 + side2),
                             a + r * (-side1 - side2), a + r * (side1 - side2)};
    for (int k = 0; k < 4; ++k) {
      const Vec3& c0 = corners[k];
      const Vec3& c1 = corners[(k + 1) % 4];
      Panel bark = diffuse("trunk", c0, c1 - c0, axis, Vec3::Ones(), Pattern::Bark, Vec2(1.0, 1.0));
      if (bark.normal().dot(c0 + 0.5 * (c1 - c0) - a) < 0) {
        bark.origin = c1;
        bark.edgeU = c0 - c1;
      }
      panels.push_back(bark);
    }
  }
  // Fronds: two-sided leaves made of two one-sided panels a little apart, each lit on its side.
  const int fronds = 7;
  for (int i = 0; i < fronds; ++i) {
    const double angle = 2 * kPi * (i + 0.3) / fronds;
    const Vec3 out(std::cos(angle), 0.0, std::sin(angle));
    const Vec3 across = Vec3::UnitY().cross(out).normalized();
    const Vec3 rising = 1.3 * out + Vec3(0, 0.25, 0), drooping = 1.1 * out + Vec3(0, -0.55, 0);
    const Vec3 starts[2] = {crown - 0.18 * across, crown + rising - 0.18 * across};
    const Vec3 lengths[2] = {rising, drooping};
    for (int part = 0; part < 2; ++part)
      for (int sideOfLeaf = 0; sideOfLeaf < 2; ++sideOfLeaf) {
        Panel leaf = diffuse("frond", starts[part], lengths[part], 0.36 * across, Vec3::Ones(),
                             Pattern::Frond);
        const bool wantUp = sideOfLeaf == 0;
        if ((leaf.normal().y() > 0) != wantUp) {
          leaf.origin += leaf.edgeV;
          leaf.edgeV = -leaf.edgeV;
        }
        leaf.origin += 0.004 * leaf.normal();
        panels.push_back(leaf);
      }
  }
  return room;
}

// ---- PanelScene ------------------------------------------------------------------------------

struct PanelScene::Impl {
  std::vector<Panel> panels;
  std::vector<Vec3> normals;
  RTCDevice device = nullptr;
  RTCScene scene = nullptr;
  ~Impl() {
    if (scene) rtcReleaseScene(scene);
    if (device) rtcReleaseDevice(device);
  }
};

Expected<PanelScene> PanelScene::create(std::vector<Panel> panels) {
  auto impl = std::make_unique<Impl>();
  for (const Panel& p : panels) {
    const std::string name = "panel '" + p.name + "'";
    if (!p.origin.allFinite() || !p.edgeU.allFinite() || !p.edgeV.allFinite() ||
        !p.colour.allFinite() || !p.patternRepeat.allFinite())
      return Error{name + " has a non-finite value"};
    if (!(p.area() > 1e-12)) return Error{name + " has zero area"};
    if ((p.colour.array() < 0).any()) return Error{name + " has a negative colour"};
    if (p.kind == Panel::Kind::Emitter && (p.lightSamples < 1 || p.lightSamples > 64))
      return Error{name + ": lightSamples must be 1 to 64"};
    impl->normals.push_back(p.normal());
  }
  impl->device = rtcNewDevice(nullptr);
  if (!impl->device) return Error{"Embree could not create a device"};
  impl->scene = rtcNewScene(impl->device);
  rtcSetSceneFlags(impl->scene, RTC_SCENE_FLAG_ROBUST);
  rtcSetSceneBuildQuality(impl->scene, RTC_BUILD_QUALITY_HIGH);
  if (!panels.empty()) {
    RTCGeometry geometry = rtcNewGeometry(impl->device, RTC_GEOMETRY_TYPE_QUAD);
    // Embree reads up to 16 bytes past the last vertex: one spare float4.
    auto* vertices = static_cast<float*>(
        rtcSetNewGeometryBuffer(geometry, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3,
                                3 * sizeof(float), 4 * panels.size() + 2));
    auto* quads = static_cast<uint32_t*>(rtcSetNewGeometryBuffer(
        geometry, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT4, 4 * sizeof(uint32_t), panels.size()));
    for (size_t i = 0; i < panels.size(); ++i) {
      const Panel& p = panels[i];
      const Vec3 corners[4] = {p.origin, p.origin + p.edgeU, p.origin + p.edgeU + p.edgeV,
                               p.origin + p.edgeV};
      for (int k = 0; k < 4; ++k)
        for (int c = 0; c < 3; ++c) vertices[3 * (4 * i + k) + c] = float(corners[k][c]);
      for (int k = 0; k < 4; ++k) quads[4 * i + k] = uint32_t(4 * i + k);
    }
    rtcCommitGeometry(geometry);
    rtcAttachGeometry(impl->scene, geometry);
    rtcReleaseGeometry(geometry);
  }
  rtcCommitScene(impl->scene);
  if (rtcGetDeviceError(impl->device) != RTC_ERROR_NONE)
    return Error{"Embree could not build the room"};
  impl->panels = std::move(panels);
  return PanelScene(std::move(impl));
}

PanelScene::PanelScene(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
PanelScene::PanelScene(PanelScene&&) noexcept = default;
PanelScene& PanelScene::operator=(PanelScene&&) noexcept = default;
PanelScene::~PanelScene() = default;

const std::vector<Panel>& PanelScene::panels() const {
  return impl_->panels;
}

namespace {

RTCRay makeRay(const Vec3& origin, const Vec3& direction, double tNear, double tFar) {
  RTCRay ray{};
  ray.org_x = float(origin.x());
  ray.org_y = float(origin.y());
  ray.org_z = float(origin.z());
  ray.dir_x = float(direction.x());
  ray.dir_y = float(direction.y());
  ray.dir_z = float(direction.z());
  ray.tnear = float(tNear);
  ray.tfar = std::isfinite(tFar) ? float(tFar) : std::numeric_limits<float>::infinity();
  ray.mask = 0xFFFFFFFFu;  // Debian's Embree has ray masks on: without this nothing is hit
  ray.flags = 0;
  return ray;
}

}  // namespace

std::optional<PanelHit> PanelScene::intersect(const Vec3& origin, const Vec3& direction,
                                              double tNear, double tFar) const {
  RTCIntersectContext context;
  rtcInitIntersectContext(&context);
  RTCRayHit rh{};
  rh.ray = makeRay(origin, direction, tNear, tFar);
  rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
  rtcIntersect1(impl_->scene, &context, &rh);
  if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) return std::nullopt;
  const int index = int(rh.hit.primID);
  const Panel& panel = impl_->panels[index];
  PanelHit hit;
  hit.panel = index;
  hit.t = rh.ray.tfar;
  // The exact (u, v) from the hit point (Embree's quad barycentrics are per triangle half).
  const Vec3 p = origin + hit.t * direction - panel.origin;
  const double uu = panel.edgeU.squaredNorm(), uv = panel.edgeU.dot(panel.edgeV),
               vv = panel.edgeV.squaredNorm();
  const double pu = p.dot(panel.edgeU), pv = p.dot(panel.edgeV);
  const double det = uu * vv - uv * uv;
  hit.u = std::clamp((pu * vv - pv * uv) / det, 0.0, 1.0);
  hit.v = std::clamp((pv * uu - pu * uv) / det, 0.0, 1.0);
  hit.front = direction.dot(impl_->normals[index]) < 0;
  return hit;
}

bool PanelScene::occluded(const Vec3& origin, const Vec3& direction, double tNear,
                          double tFar) const {
  RTCIntersectContext context;
  rtcInitIntersectContext(&context);
  RTCRay ray = makeRay(origin, direction, tNear, tFar);
  rtcOccluded1(impl_->scene, &context, &ray);
  return ray.tfar < 0.0f;  // Embree sets tfar to -inf when occluded
}

}  // namespace aspect::scene
