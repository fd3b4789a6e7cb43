#pragma once
// Draws the limit surface with the view-dependent colour, through OpenGL 3.3 core (functions
// loaded by libepoxy, so the same code runs in a headless EGL context and in the editor's
// QOpenGLWidget). Two ways to colour it, one picture:
//   * Shading::Slice: the per-eye slice (drawable::EyeSlice), one texture tap per chart and pixel.
//     Fast enough for an orbiting camera on a CPU rasteriser.
//   * Shading::Full: the reference shader, the image representation's 4D lookup per pixel
//     (sixteen pixels per chart, as four bilinear taps), for real GPUs and for the export.
// Both are one pass over drawable::ChartMesh's triangles: each fragment looks up the (up to four)
// charts of its triangle and divides their weighted sum by their weights.
//
// Every call needs the GL context current that was current at create(); so does destruction.

#include <memory>
#include <vector>

#include "aspect/camera/camera.h"
#include "aspect/compress/image_representation.h"
#include "aspect/drawable/chart_mesh.h"
#include "aspect/drawable/eye_slice.h"
#include "aspect/io/image_io.h"
#include "aspect/util/expected.h"

namespace aspect::gpu {

enum class Shading { Slice, Full };

struct DrawSettings {
  Vec3 holeColour = Vec3(0.5, 0.0, 0.5);  // surface no sample describes (as render:: draws it)
  Vec3 background = Vec3::Zero();
  float backgroundAlpha = 0.0f;
  bool encodeSrgb = false;  // true for 8-bit targets (a window): linear colour is encoded
  // Draw the coarse mesh given to create(), if any: while a camera moves, where a frame's time
  // matters more than its silhouette.
  bool coarse = false;
};

// Lines or round points drawn over the surface (the editor's chart boundaries, control mesh and
// a view's sample sites).
enum class OverlayPrimitive { Lines, Points };
struct OverlayStyle {
  Vec3 colour = Vec3::Ones();  // linear
  float opacity = 1.0f;
  float hiddenOpacity = 0.0f;  // for the parts the surface hides (0: not drawn)
  float pointSize = 3.0f;      // pixels across, for points
};

class SurfaceRenderer {
 public:
  // Uploads the mesh's geometry (and a coarser tessellation of the same charts, to draw with
  // DrawSettings::coarse) and compiles the shaders; fails with the GL's message when the
  // context lacks something (no 3.3 core, a shader that does not compile).
  static Expected<std::unique_ptr<SurfaceRenderer>> create(
      const drawable::ChartMesh& mesh, const drawable::ChartMesh* coarse = nullptr);
  ~SurfaceRenderer();
  SurfaceRenderer(const SurfaceRenderer&) = delete;
  SurfaceRenderer& operator=(const SurfaceRenderer&) = delete;

  // The slice's texels: all of them at the first call, when the atlas size changed, or when
  // `whole` (another slice of the same layout, e.g. a heat map), else only the tiles of `charts`
  // (what EyeSlice::update returned).
  void uploadSlice(const drawable::EyeSlice& slice, const std::vector<int>& charts,
                   bool whole = false);
  // The representation's pages, chart layouts and cell frames, for Shading::Full.
  Status uploadRepresentation(const compress::ImageRepresentation& representation);

  // Sets overlay `slot` (0 to kOverlaySlots - 1): world positions, two per segment for lines.
  // Every draw() then draws it after the surface, slots in order, moved toward the eye by a
  // thousandth of the surface's size so that what lies on the surface is not buried by it.
  // No positions clears the slot.
  static constexpr int kOverlaySlots = 8;
  void setOverlay(int slot, OverlayPrimitive primitive, const std::vector<Vec3>& world,
                  const OverlayStyle& style = {});
  void clearOverlay(int slot) { setOverlay(slot, OverlayPrimitive::Lines, {}); }
  bool hasOverlay(int slot) const;

  // Draws into framebuffer `target` (0: the default one; a QOpenGLWidget passes its own) at
  // width x height, viewport from (0, 0). The camera's image maps onto the whole target.
  void draw(const camera::Camera& camera, Shading shading, unsigned target, int width, int height,
            const DrawSettings& settings = {});
  // Draws offscreen at the camera's size times `supersampling` and reads the picture back as
  // render:: does: linear RGBA, alpha the coverage, each pixel the mean of its subpixels.
  Expected<io::ImageRGBA> render(const camera::Camera& camera, Shading shading,
                                 int supersampling = 1, const DrawSettings& settings = {});

  // Draws at the camera's size into the renderer's own offscreen target, for timing frames
  // without reading them back; finish() waits until the GL has drawn everything.
  void drawOffscreen(const camera::Camera& camera, Shading shading,
                     const DrawSettings& settings = {});
  void finish();

  // clip = clipFromLocal (x_local, 1) with x_local relative to the mesh origin: the camera's
  // projection (pixel (0, 0) at the top left of the viewport) with near and far planes around
  // `localBounds`. Exposed for tests.
  static Eigen::Matrix4f clipFromLocal(const camera::Camera& camera, const Vec3& origin,
                                       const Bounds3& localBounds);

 private:
  SurfaceRenderer() = default;
  void drawOverlays(const camera::Camera& camera, const Eigen::Matrix4f& clip,
                    const DrawSettings& settings);
  struct Gl;
  std::unique_ptr<Gl> gl_;
  Vec3 origin_ = Vec3::Zero();
  Bounds3 localBounds_;
  bool hasSlice_ = false, hasRepresentation_ = false;
};

}  // namespace aspect::gpu
