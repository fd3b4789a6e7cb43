#pragma once
// The baseline a user would pick instead of Aspect: Unstructured Lumigraph Rendering (Buehler,
// Bosse, McMillan, Gortler, Cohen, SIGGRAPH 2001) with the exact limit surface as its geometric
// proxy. Every ray of the novel camera is cast onto the surface; at the hit P, each input view that
// sees P is a candidate with a penalty (how far its ray through P is from the novel ray), the k
// best are blended by Buehler's weights, and each contributes its image's colour where P
// projects. Nothing is learnt or stored: the input images are read directly.
//
// Per hit P, with D the novel camera's centre:
// * Input view i is a candidate when P projects inside its image (in front of it), the pixel
//   there has alpha >= alphaThreshold, P is visible from it (the ray from its centre toward P
//   meets no surface before P, within 4 x the tessellation tolerance plus 1e-5 of the distance),
//   and it sees P from the same side of the surface as the novel ray (this only matters on open
//   surfaces; on closed ones visibility already implies it).
// * penalty_i = angle(C_i - P, D - P) [radians] + resolutionWeight * max(0, |P - C_i| - |P - D|)
//   [world units]: Buehler's angular and resolution penalties. Orthographic cameras have no
//   centre: their direction toward P is minus their axis, and the resolution term is 0 when the
//   novel or the input camera is orthographic (they have no distance to compare).
// * Weights: see lumigraphWeights(). Colour: each candidate's image bilinearly interpolated at the
//   projection with alpha weighting (premultiplied, interpolated, divided by the interpolated
//   alpha), so background colour beside a silhouette does not bleed in.
// Hits with no candidate are holes and get holeColour.
//
// Not in this implementation: Buehler's field-of-view penalty feathering at the image border (a
// view stops counting abruptly at its border and at its alpha edge), and his real-time
// approximation of the blending field on a coarse grid (weights here are exact per ray).

#include <optional>
#include <span>
#include <vector>

#include "aspect/camera/camera.h"
#include "aspect/io/image_io.h"
#include "aspect/raycast/ray_scene.h"
#include "aspect/util/progress.h"

namespace aspect::render {

// One input view: a camera and its image (linear RGBA, straight alpha = coverage, the camera's
// size). Neither is owned; both must outlive the render.
struct LumigraphView {
  const camera::Camera* camera = nullptr;
  const io::ImageRGBA* image = nullptr;
};

enum class LumigraphBlend {
  // Buehler's weights, the linear ramp w_i = 1 - penalty_i / threshold. At the epipole
  // of an input view (the novel ray passes through its centre, penalty 0) that view gets weight 1
  // but the other k - 2 best keep theirs, so an input view is not reproduced exactly by its own
  // camera when k >= 3.
  Buehler,
  // The same ramp divided by the penalty, w_i = (1 - penalty_i / threshold) / penalty_i: still 0
  // at the threshold and continuous, and a view at penalty 0 takes all the weight (Buehler's
  // "epipole consistency" goal holds exactly).
  EpipoleConsistent,
};

struct LumigraphOptions {
  int k = 4;                      // the k best candidates; the k-th sets the threshold (>= 1)
  double resolutionWeight = 0.2;  // radians of penalty per world unit of resolution penalty (>= 0)
  LumigraphBlend blend = LumigraphBlend::Buehler;
  int supersampling = 1;        // rays per pixel along each axis
  float alphaThreshold = 0.5f;  // an input pixel counts when its alpha is at least this
  // Where a ray hits surface that no input view sees (a hole), this linear colour is drawn.
  Vec3 holeColour = Vec3(0.5, 0.0, 0.5);
};

struct LumigraphStats {
  long rays = 0;
  long hits = 0;
  long holes = 0;  // hits that no input view sees
};

// Buehler's blending weights for the penalties of one point's candidates, in their order; they sum
// to 1 (empty for no candidates). With n candidates, m = min(k, n) and threshold = the m-th
// smallest penalty: the m - 1 best get the ramp of `blend` (ties broken by order), every other
// candidate 0, and the weights are normalised. Buehler thresholds at the k-th best; with fewer
// than k candidates the worst one takes that role, so n candidates blend at most n - 1 of them
// (one candidate, or two, use the best alone). When the ramp gives nothing (the m best are tied,
// e.g. a single candidate) or a penalty is 0 under EpipoleConsistent, the tied best (those at
// penalty 0) share the weight equally.
std::vector<double> lumigraphWeights(std::span<const double> penalties, int k,
                                     LumigraphBlend blend = LumigraphBlend::Buehler);

// RGBA, linear; alpha is the fraction of the pixel the surface covers (holes included). Returns
// nullopt if cancelled. Views are checked (non-null, image the camera's size, k >= 1).
std::optional<io::ImageRGBA> renderUnstructuredLumigraph(const raycast::RayScene& scene,
                                                         std::span<const LumigraphView> views,
                                                         const camera::Camera& camera,
                                                         const LumigraphOptions& options = {},
                                                         const ProgressCallback& progress = {},
                                                         LumigraphStats* stats = nullptr);

}  // namespace aspect::render
