#include "aspect/scene/material.h"

#include <algorithm>
#include <cmath>

namespace aspect::scene {

Material plastic() {
  Material m;
  m.name = "plastic";
  m.diffuse = Vec3(0.10, 0.22, 0.55);
  m.specular = Vec3::Constant(0.06);
  m.roughness = 0.05;
  m.glossySamples = 12;
  return m;
}

Material metal() {
  Material m;
  m.name = "metal";
  m.diffuse = Vec3::Zero();
  m.specular = Vec3(0.92, 0.78, 0.50);
  m.roughness = 0.035;
  m.glossySamples = 16;
  return m;
}

Material textured() {
  Material m;
  m.name = "textured";
  m.diffuse = Vec3::Constant(0.85);
  m.textured = true;
  return m;
}

Expected<Material> materialByName(std::string_view name) {
  if (name == "plastic") return plastic();
  if (name == "metal") return metal();
  if (name == "textured") return textured();
  return Error{"unknown material '" + std::string(name) + "' (plastic, metal or textured)"};
}

Vec3 textureColour(const Vec3& p) {
  // Broad bands: each channel a sinusoid along its own direction (wavelength about 2.5).
  const Vec3 base(0.5 + 0.5 * std::sin(2.3 * p.x() + 1.7 * p.y() + 0.4),
                  0.5 + 0.5 * std::sin(1.9 * p.y() - 2.1 * p.z() + 1.2),
                  0.5 + 0.5 * std::sin(2.7 * p.z() + 1.3 * p.x() + 2.5));
  Vec3 colour = Vec3::Constant(0.12) + 0.78 * base;
  // Finer stripes (wavelength about 0.6) darken it in bands.
  const double stripes = 0.5 + 0.5 * std::sin(10.0 * (p.x() + 0.6 * p.y() - 0.4 * p.z()));
  colour *= 0.6 + 0.4 * stripes;
  // Dots on a lattice of spacing 0.36 (ball radius 0.09): where the surface cuts them, spots of
  // many sizes with soft edges.
  const double spacing = 0.36;
  const Vec3 cell = p / spacing;
  const Vec3 offset = (cell - cell.array().round().matrix()) * spacing;
  const double d = offset.norm();
  const double dot = 1.0 - std::clamp((d - 0.075) / 0.02, 0.0, 1.0);
  const Vec3 spot(0.95, 0.90, 0.75);
  return (1.0 - dot) * colour + dot * spot;
}

}  // namespace aspect::scene
