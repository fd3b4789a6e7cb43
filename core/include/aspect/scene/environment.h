#pragma once
// The room a synthetic object sits in (seed section 8.1, Figure 11): flat panels that are lit
// diffuse surfaces, mirrors or light sources, intersected with Embree. Everything is in linear
// radiance (high dynamic range: the windows are far brighter than 1).

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "aspect/util/expected.h"
#include "aspect/util/math.h"

namespace aspect::scene {

// Procedural colour over a panel's (u, v) in [0, 1]^2, multiplied into its colour.
enum class Pattern {
  Plain,
  FloorTiles,  // square tiles, alternating warm and cool, with dark grout
  WallPanels,  // vertical stripes of three colours with a dado rail
  Bark,        // bands along v
  Frond,       // a leaf: a midrib and darker edges
  Checker,     // 8 x 8 black and white (tests: a known environment)
};

// The colour a pattern takes at (u, v) (one period per unit), in [0, 1] per channel.
Vec3 patternColour(Pattern pattern, double u, double v);

// A parallelogram origin + u edgeU + v edgeV, (u, v) in [0, 1]^2. Its front faces along
// normal() = edgeU x edgeV.
struct Panel {
  enum class Kind {
    Diffuse,  // Lambertian, colour * pattern; lit by the emitters (with shadows) and the ambient
    Mirror,   // reflects with colour as reflectance
    Emitter,  // emits colour * pattern from its front; black behind
  };
  std::string name;
  Kind kind = Kind::Diffuse;
  Vec3 origin = Vec3::Zero(), edgeU = Vec3::UnitX(), edgeV = Vec3::UnitZ();
  Vec3 colour = Vec3::Constant(0.5);
  Pattern pattern = Pattern::Plain;
  Vec2 patternRepeat = Vec2::Ones();  // periods of the pattern along u and v
  // Emitters are sampled at the centres of lightSamples x lightSamples cells: a fixed, noise-free
  // quadrature, so every query of the scene gives the same answer.
  int lightSamples = 4;

  Vec3 normal() const { return edgeU.cross(edgeV).normalized(); }
  double area() const { return edgeU.cross(edgeV).norm(); }
  Vec3 at(double u, double v) const { return origin + u * edgeU + v * edgeV; }
  Vec3 colourAt(double u, double v) const {
    return colour.cwiseProduct(
        patternColour(pattern, u * patternRepeat.x(), v * patternRepeat.y()));
  }
};

struct EnvironmentDescription {
  std::vector<Panel> panels;
  // Irradiance added everywhere on lit surfaces (object and room), standing in for the light that
  // bounces between diffuse surfaces, which the tracer does not follow.
  double ambientIrradiance = 0.0;
  // Diffuse panels store their irradiance on a grid of about this spacing (world units).
  double lightmapSpacing = 0.2;
};

// The room of Figure 11 around an object of radius about 1.2 at the origin: floor y = -3,
// ceiling y = 4.5, walls x = +-5, z = -7 (two very bright windows) and z = +5; an overhead light,
// two floor lamps aimed at the object, tiled floor, a patterned wall (x = -5), a mirror on the
// floor under the object and a palm tree arching over it.
EnvironmentDescription paperRoom();

// A hit on a panel.
struct PanelHit {
  int panel = -1;
  double t = 0.0;
  double u = 0.0, v = 0.0;
  bool front = true;  // the ray came from the panel's front side
};

// The panels as an Embree scene (one quad each).
class PanelScene {
 public:
  // Refuses degenerate panels (zero area) and non-finite values, naming the panel.
  static Expected<PanelScene> create(std::vector<Panel> panels);
  PanelScene(PanelScene&&) noexcept;
  PanelScene& operator=(PanelScene&&) noexcept;
  ~PanelScene();

  std::optional<PanelHit> intersect(const Vec3& origin, const Vec3& direction, double tNear,
                                    double tFar) const;
  bool occluded(const Vec3& origin, const Vec3& direction, double tNear, double tFar) const;
  const std::vector<Panel>& panels() const;

 private:
  struct Impl;
  explicit PanelScene(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace aspect::scene
