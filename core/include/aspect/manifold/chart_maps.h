#pragma once
// The closed-form maps between a face's ptex coordinates, its corner coordinates and the polar
// charts' (s, t) live in the subd module (aspect/subd/corner_coordinates.h), shared with the
// ray-cast tessellation; the manifold atlas uses them under these names. All maps are orientation
// preserving, so dX/ds x dX/dt points outward like the surface.

#include "aspect/subd/corner_coordinates.h"

namespace aspect::manifold {

using subd::characteristicExponent;
using subd::cornerFromPtex;
using subd::CornerPoint;
using subd::Jacobian2;
using subd::PolarMap;
using subd::ptexFromCorner;
using subd::ptexFromCornerJacobian;

}  // namespace aspect::manifold
