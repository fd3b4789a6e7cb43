#include "aspect/scene/synthetic_scene.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <mutex>

#include "aspect/render/supersampled_cast.h"

namespace aspect::scene {
namespace {

// One cell of an emitter's quadrature: its centre, the emitter's normal, and emitted radiance
// times the cell's area.
struct LightSample {
  Vec3 position;
  Vec3 normal;
  Vec3 radianceArea;
};

// A diffuse panel's irradiance at the centres of an nu x nv grid over (u, v).
struct Lightmap {
  int nu = 0, nv = 0;
  std::vector<Vec3f> irradiance;

  Vec3 at(double u, double v) const {
    const double x = std::clamp(u * nu - 0.5, 0.0, nu - 1.0);
    const double y = std::clamp(v * nv - 0.5, 0.0, nv - 1.0);
    const int x0 = std::min(int(x), nu - 1), y0 = std::min(int(y), nv - 1);
    const int x1 = std::min(x0 + 1, nu - 1), y1 = std::min(y0 + 1, nv - 1);
    const double fx = x - x0, fy = y - y0;
    auto e = [&](int i, int j) { return irradiance[size_t(j) * nu + i].cast<double>(); };
    return (1 - fy) * ((1 - fx) * e(x0, y0) + fx * e(x1, y0)) +
           fy * ((1 - fx) * e(x0, y1) + fx * e(x1, y1));
  }
};

// Offsets of the glossy pattern: Fibonacci points over a disk of radius 2 sigma (in units of
// sigma), weighted by the Gaussian. A fixed pattern keeps the truth deterministic and smooth in
// the direction.
struct LobeSample {
  double radius;  // in units of sigma
  double angle;
  double weight;
};

std::vector<LobeSample> lobePattern(int count) {
  std::vector<LobeSample> pattern;
  double total = 0.0;
  for (int j = 0; j < count; ++j) {
    const double radius = 2.0 * std::sqrt((j + 0.5) / count);
    const double weight = std::exp(-0.5 * radius * radius);
    pattern.push_back({radius, j * 2.399963229728653, weight});
    total += weight;
  }
  for (LobeSample& s : pattern) s.weight /= total;
  return pattern;
}

}  // namespace

struct SyntheticScene::Impl {
  const subd::LimitSurface* surface = nullptr;
  const raycast::RayScene* object = nullptr;
  Material material;
  PanelScene room;
  double ambient = 0.0;
  SceneOptions options;
  std::vector<LightSample> lights;
  std::vector<Lightmap> lightmaps;  // per panel; empty for all but diffuse panels
  std::vector<Vec3> panelNormals;
  std::vector<LobeSample> lobe;
  double lightmapSpacing = 0.2;
  double epsilon = 1e-4;  // ray offset off the object: beyond the tessellation's error

  explicit Impl(PanelScene r) : room(std::move(r)) {}

  bool occludedBetween(const Vec3& from, const Vec3& to) const {
    const Vec3 d = to - from;
    const double distance = d.norm();
    if (!(distance > 0)) return false;
    const Vec3 dir = d / distance;
    const double tFar = distance * (1.0 - 1e-5);
    raycast::Ray ray;
    ray.origin = from;
    ray.direction = dir;
    ray.tFar = tFar;
    return room.occluded(from, dir, 0.0, tFar) || object->occluded(ray);
  }

  // Direct irradiance at `p` with normal `n`; shadow rays leave from `p + offset n`, off the
  // surface (the tessellation is within `offset` of it).
  Vec3 directIrradiance(const Vec3& p, const Vec3& n, double offset) const {
    const Vec3 shadowOrigin = p + offset * n;
    Vec3 e = Vec3::Zero();
    for (const LightSample& light : lights) {
      const Vec3 d = light.position - p;
      const double r2 = d.squaredNorm();
      const Vec3 dir = d / std::sqrt(r2);
      const double cosSurface = n.dot(dir), cosLight = -light.normal.dot(dir);
      if (cosSurface <= 0 || cosLight <= 0) continue;
      if (occludedBetween(shadowOrigin, light.position)) continue;
      e += light.radianceArea * (cosSurface * cosLight / r2);
    }
    return e;
  }

  Vec3 albedoAt(const Vec3& position) const {
    return material.textured ? material.diffuse.cwiseProduct(textureColour(position))
                             : material.diffuse;
  }

  LitPoint light(const Vec3& position, const Vec3& normal) const {
    LitPoint lit;
    lit.position = position;
    lit.normal = normal;
    const Vec3 albedo = albedoAt(position);
    if (albedo.maxCoeff() > 0) {
      const Vec3 e = directIrradiance(position, normal, epsilon);
      lit.diffuseRadiance = albedo.cwiseProduct(e + Vec3::Constant(ambient)) / kPi;
    }
    return lit;
  }

  Vec3 objectRadiance(const LitPoint& lit, const Vec3& outgoing, int depth) const {
    Vec3 result = lit.diffuseRadiance;
    if (material.specular.maxCoeff() <= 0 || depth >= options.maxDepth) return result;
    const Vec3& n = lit.normal;
    const Vec3 mirror = (2.0 * outgoing.dot(n) * n - outgoing).normalized();
    const Vec3 origin = lit.position + epsilon * n;
    Vec3 reflected = Vec3::Zero();
    if (depth == 0 && material.roughness > 0 && lobe.size() > 1) {
      // The lobe's frame: one axis toward the normal, so the pattern turns with the surface.
      Vec3 a = n - n.dot(mirror) * mirror;
      if (a.squaredNorm() < 1e-12) a = mirror.unitOrthogonal();
      a.normalize();
      const Vec3 b = mirror.cross(a);
      double weight = 0.0;
      for (const LobeSample& s : lobe) {
        const double theta = s.radius * material.roughness;
        const Vec3 d = (std::cos(theta) * mirror +
                        std::sin(theta) * (std::cos(s.angle) * a + std::sin(s.angle) * b))
                           .normalized();
        if (d.dot(n) <= 0) continue;  // below the surface: the lobe is cut at the horizon
        reflected += s.weight * incoming(origin, d, depth + 1);
        weight += s.weight;
      }
      if (weight > 0) reflected /= weight;
    } else if (mirror.dot(n) > 0) {
      reflected = incoming(origin, mirror, depth + 1);
    }
    return result + material.specular.cwiseProduct(reflected);
  }

  Vec3 panelRadiance(const PanelHit& hit, const Vec3& direction, int depth) const {
    const Panel& panel = room.panels()[hit.panel];
    switch (panel.kind) {
      case Panel::Kind::Emitter:
        return hit.front ? panel.colourAt(hit.u, hit.v) : Vec3::Zero();
      case Panel::Kind::Diffuse: {
        const Vec3 albedo = panel.colourAt(hit.u, hit.v);
        const Vec3 e = hit.front ? lightmaps[hit.panel].at(hit.u, hit.v) : Vec3::Zero();
        return albedo.cwiseProduct(e + Vec3::Constant(ambient)) / kPi;
      }
      case Panel::Kind::Mirror: {
        if (!hit.front || depth >= options.maxDepth) return Vec3::Zero();
        const Vec3& n = panelNormals[hit.panel];
        const Vec3 p = panel.at(hit.u, hit.v) + 1e-4 * n;
        const Vec3 d = direction - 2.0 * direction.dot(n) * n;
        return panel.colour.cwiseProduct(incoming(p, d, depth + 1));
      }
    }
    return Vec3::Zero();
  }

  // The radiance arriving at `origin` from `direction`, the ray having bounced `depth` times.
  Vec3 incoming(const Vec3& origin, const Vec3& direction, int depth) const {
    raycast::Ray ray;
    ray.origin = origin;
    ray.direction = direction;
    const auto objectHit = object->intersect(ray);
    const double tObject = objectHit ? objectHit->t : std::numeric_limits<double>::infinity();
    const auto panelHit = room.intersect(origin, direction, 0.0, tObject);
    if (panelHit) return panelRadiance(*panelHit, direction, depth);
    if (!objectHit) return Vec3::Zero();
    const subd::LimitPoint at = surface->evaluate(objectHit->ptex);
    Vec3 n = at.normal();
    if (n.squaredNorm() == 0) n = -direction;
    return objectRadiance(light(at.P, n), -direction, depth);
  }

  void bake() {
    struct Texel {
      int panel, i, j;
    };
    std::vector<Texel> texels;
    const auto& panels = room.panels();
    lightmaps.assign(panels.size(), {});
    const double spacing = lightmapSpacing;
    for (size_t p = 0; p < panels.size(); ++p) {
      if (panels[p].kind != Panel::Kind::Diffuse) continue;
      Lightmap& map = lightmaps[p];
      map.nu = std::clamp(int(std::ceil(panels[p].edgeU.norm() / spacing)), 2, 256);
      map.nv = std::clamp(int(std::ceil(panels[p].edgeV.norm() / spacing)), 2, 256);
      map.irradiance.assign(size_t(map.nu) * map.nv, Vec3f::Zero());
      for (int j = 0; j < map.nv; ++j)
        for (int i = 0; i < map.nu; ++i) texels.push_back({int(p), i, j});
    }
    tbb::parallel_for(size_t(0), texels.size(), [&](size_t k) {
      const Texel& t = texels[k];
      const Panel& panel = panels[t.panel];
      Lightmap& map = lightmaps[t.panel];
      const Vec3& n = panelNormals[t.panel];
      const Vec3 p = panel.at((t.i + 0.5) / map.nu, (t.j + 0.5) / map.nv);
      map.irradiance[size_t(t.j) * map.nu + t.i] = directIrradiance(p, n, 1e-3).cast<float>();
    });
  }
};

Expected<SyntheticScene> SyntheticScene::create(const subd::LimitSurface& surface,
                                                const raycast::RayScene& object, Material material,
                                                EnvironmentDescription environment,
                                                const SceneOptions& options) {
  if (!(environment.ambientIrradiance >= 0) || !std::isfinite(environment.ambientIrradiance))
    return Error{"the room's ambient irradiance must be finite and not negative"};
  if (!(environment.lightmapSpacing > 0) || !std::isfinite(environment.lightmapSpacing))
    return Error{"the room's lightmap spacing must be positive"};
  if (options.maxDepth < 0) return Error{"the reflection depth must not be negative"};
  if (!material.diffuse.allFinite() || !material.specular.allFinite() ||
      (material.diffuse.array() < 0).any() || (material.specular.array() < 0).any() ||
      !(material.roughness >= 0) || material.glossySamples < 1 || material.glossySamples > 256)
    return Error{"material '" + material.name + "' has a negative or non-finite value"};
  auto room = PanelScene::create(std::move(environment.panels));
  if (!room) return Error{"room: " + room.error().message};

  auto impl = std::make_unique<Impl>(std::move(*room));
  impl->surface = &surface;
  impl->object = &object;
  impl->material = std::move(material);
  impl->ambient = environment.ambientIrradiance;
  impl->options = options;
  impl->lightmapSpacing = environment.lightmapSpacing;
  impl->lobe = lobePattern(impl->material.glossySamples);
  const Bounds3& bounds = object.tessellation().bounds();
  impl->epsilon = std::max(4.0 * object.tessellation().tolerance(), 1e-6 * bounds.diagonal());
  for (const Panel& panel : impl->room.panels()) {
    impl->panelNormals.push_back(panel.normal());
    if (panel.kind != Panel::Kind::Emitter) continue;
    const int n = panel.lightSamples;
    const double cellArea = panel.area() / (n * n);
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i) {
        const double u = (i + 0.5) / n, v = (j + 0.5) / n;
        impl->lights.push_back({panel.at(u, v), panel.normal(), panel.colourAt(u, v) * cellArea});
      }
  }
  impl->bake();
  return SyntheticScene(std::move(impl));
}

SyntheticScene::SyntheticScene(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
SyntheticScene::SyntheticScene(SyntheticScene&&) noexcept = default;
SyntheticScene& SyntheticScene::operator=(SyntheticScene&&) noexcept = default;
SyntheticScene::~SyntheticScene() = default;

Vec3 SyntheticScene::radiance(const Vec3& position, const Vec3& normal,
                              const Vec3& outgoing) const {
  return impl_->objectRadiance(impl_->light(position, normal), outgoing, 0);
}

LitPoint SyntheticScene::light(const Vec3& position, const Vec3& normal) const {
  return impl_->light(position, normal);
}

Vec3 SyntheticScene::radiance(const LitPoint& point, const Vec3& outgoing) const {
  return impl_->objectRadiance(point, outgoing, 0);
}

Vec3 SyntheticScene::incoming(const Vec3& origin, const Vec3& direction) const {
  return impl_->incoming(origin, direction, 0);
}

capture::PreparedRadianceFunction SyntheticScene::uniformRadiance() const {
  const Impl* impl = impl_.get();
  return [impl](const capture::SurfacePoint& point) {
    const LitPoint lit = impl->light(point.position, point.normal);
    return capture::PointRadiance(
        [impl, lit](const Vec3& outgoing) { return impl->objectRadiance(lit, outgoing, 0); });
  };
}

std::optional<io::ImageRGBA> SyntheticScene::render(const camera::Camera& camera,
                                                    const SynthRenderOptions& options,
                                                    const ProgressCallback& progress,
                                                    SynthRenderStats* stats) const {
  const int ss = render::clampSupersampling(camera, options.supersampling);
  const camera::Camera fine = render::fineCamera(camera, ss);
  std::atomic<long> objectHits{0};
  const Impl& impl = *impl_;
  auto objectColour = [&](const raycast::SurfaceHit& hit, const Vec3& direction) {
    objectHits.fetch_add(1, std::memory_order_relaxed);
    const subd::LimitPoint at = impl.surface->evaluate(hit.ptex);
    Vec3 n = at.normal();
    if (n.squaredNorm() == 0) n = -direction;
    return impl.objectRadiance(impl.light(at.P, n), -direction, 0);
  };

  std::optional<io::ImageRGBA> image;
  if (!options.drawRoom) {
    image = render::castSupersampled(
        *impl.object, camera, ss,
        [&](int x, int y, const raycast::SurfaceHit& hit) {
          return objectColour(hit, fine.ray(x + 0.5, y + 0.5).direction);
        },
        progress);
  } else {
    // The whole room: every ray traced through everything, so the picture shows what lights
    // the object. Rows in parallel; supersamples averaged.
    io::ImageRGBA out(camera.width(), camera.height());
    std::atomic<bool> cancelled{false};
    std::mutex mutex;
    int rowsDone = 0;
    tbb::parallel_for(0, camera.height(), [&](int y) {
      if (cancelled.load(std::memory_order_relaxed)) return;
      for (int x = 0; x < camera.width(); ++x) {
        Vec3 sum = Vec3::Zero();
        for (int j = 0; j < ss; ++j)
          for (int i = 0; i < ss; ++i) {
            const camera::CameraRay r = fine.ray(ss * x + i + 0.5, ss * y + j + 0.5);
            raycast::Ray ray;
            ray.origin = r.origin;
            ray.direction = r.direction;
            const auto hit = impl.object->intersect(ray);
            const double t = hit ? hit->t : std::numeric_limits<double>::infinity();
            const auto panel = impl.room.intersect(r.origin, r.direction, 0.0, t);
            if (panel)
              sum += impl.panelRadiance(*panel, r.direction, 0);
            else if (hit)
              sum += objectColour(*hit, r.direction);
          }
        float* p = out.at(x, y);
        for (int c = 0; c < 3; ++c) p[c] = float(sum[c] / (ss * ss));
        p[3] = 1.0f;
      }
      std::lock_guard lock(mutex);
      ++rowsDone;
      if (progress && !cancelled && !progress(double(rowsDone) / camera.height())) cancelled = true;
    });
    if (!cancelled) image = std::move(out);
  }
  if (image && stats) {
    stats->rays = long(fine.width()) * fine.height();
    stats->objectHits = objectHits;
  }
  return image;
}

const Material& SyntheticScene::material() const {
  return impl_->material;
}
const PanelScene& SyntheticScene::room() const {
  return impl_->room;
}
double SyntheticScene::ambientIrradiance() const {
  return impl_->ambient;
}

}  // namespace aspect::scene
