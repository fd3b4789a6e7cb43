#pragma once
// What the synthetic object is made of: a diffuse part lit by the room, and a glossy part that
// reflects the room and the object's own other parts (traced, not approximated).

#include <string>
#include <string_view>

#include "aspect/util/expected.h"
#include "aspect/util/math.h"

namespace aspect::scene {

struct Material {
  std::string name;
  Vec3 diffuse = Vec3::Zero();  // Lambertian albedo
  // When set, the albedo is diffuse times textureColour(position): colour varying over the
  // surface (a solid texture, so it is continuous across charts and faces).
  bool textured = false;
  Vec3 specular = Vec3::Zero();  // reflectance of the glossy lobe
  // Half-width of the glossy lobe in radians (the Gaussian's sigma); 0 is a perfect mirror.
  double roughness = 0.0;
  // Reflection rays per query at the first bounce (a fixed pattern over the lobe); deeper
  // bounces use one ray along the mirror direction.
  int glossySamples = 1;
};

// Diffuse blue with white highlights: the windows and lamps show as soft reflections.
Material plastic();
// Brushed brass: mirror-like, reflecting the room and itself, slightly rough.
Material metal();
// Matte, with a colour that changes everywhere over the surface.
Material textured();

// "plastic", "metal" or "textured"; otherwise an error listing them.
Expected<Material> materialByName(std::string_view name);

// The solid texture of the textured material at a world position, in [0, 1] per channel: smooth
// colour bands at two scales plus a lattice of dots, so it has low and high frequencies.
Vec3 textureColour(const Vec3& position);

}  // namespace aspect::scene
