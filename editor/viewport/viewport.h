#pragma once
// The 3D view: a thin widget around the core's SurfaceRenderer, drawing the
// preview's per-eye slice (one texture tap per chart and pixel, fast enough to orbit on a CPU
// rasteriser). Navigation is orbit_camera.h's. When the eye has turned, the slice's charts are
// refilled on a worker thread while the last picture stays on screen; it converges when the
// camera stops. Nothing here reconstructs or bakes: that is the core's, driven by the preview
// engine. It draws into a native OpenGL window of its own (viewport_surface.h says why).

#include <QElapsedTimer>
#include <QFutureWatcher>
#include <QImage>
#include <QOpenGLFramebufferObject>
#include <QPainter>
#include <QTimer>
#include <QWidget>

#include <atomic>
#include <memory>
#include <optional>
#include <vector>

#include "aspect/gpu/surface_renderer.h"
#include "aspect/paint/brush.h"
#include "preview/preview_engine.h"
#include "viewport/orbit_camera.h"

namespace aspect::editor {

// An image as the screen shows it: sRGB, 8 bits, straight alpha.
QImage displayImage(const io::ImageRGBA& image);

// What the viewport can draw over the surface: where each chart takes over from its neighbours,
// the control mesh (its hidden edges faint), and where one view's samples lie.
enum class SurfaceOverlay : int { ChartBoundaries, ControlMesh, ViewSamples };

// What the left mouse button does in the viewport.
enum class Tool { Navigate, Brush, Eraser, Eyedropper };

class ViewportSurface;

class Viewport : public QWidget {
  Q_OBJECT

 public:
  // Linear colours behind the model and where the surface has no data.
  static inline const Vec3 kBackground{0.045, 0.05, 0.06};
  static inline const Vec3 kUnpainted{0.18, 0.18, 0.18};

  Viewport(ProjectDocument& document, PreviewEngine& engine, QWidget* parent = nullptr);
  ~Viewport() override;

  // The camera the viewport draws with, at its size in device pixels.
  camera::Camera camera() const;
  const OrbitCamera& orbitCamera() const { return orbit_; }
  void setOrbitCamera(const OrbitCamera& orbit);

  void frameAll();
  void lookAlong(Axis axis);
  // Moves to a view's own camera (animated unless `animate` is false) and keeps it exactly.
  void goToView(const camera::Camera& camera, bool animate = true);
  // The same for a named view: the brush then paints on that view's layer.
  void goToView(const std::string& view, bool animate = true);
  // The camera a fraction t of the way from view `from` to view `to` (the views' own cameras at
  // 0 and 1, a turntable move between): the blend dock's scrubber.
  void showBetween(const std::string& from, const std::string& to, double t);
  // Motion driven from outside (the scrubber being dragged) counts as navigating: half
  // resolution and light refills until it stops.
  void setExternallyMoving(bool moving);
  // The view the brush paints on: the one the viewport looks through, if any.
  std::string paintView() const;

  void setTool(Tool tool);
  Tool tool() const { return tool_; }
  void setBrush(const paint::Brush& brush) { brush_ = brush; }
  const paint::Brush& brush() const { return brush_; }
  // The view pixel under a point of the widget (while looking through a view).
  std::optional<Vec2> viewPixelAt(const QPointF& widgetPoint) const;
  // ... and the widget point over a view pixel (where the view is shown, fitted and centred).
  QPointF widgetPointOf(const camera::Camera& view, const Vec2& pixel) const;

  // How strongly the looked-through view's image shows over the model (0: not at all, 1:
  // opaque): for lining the image up with the model (dialogs/camera_dialog.h).
  void setImageOverlayOpacity(double opacity);
  // The picture on screen where the looked-through view is shown, at the view's own size (what
  // the view's camera sees of the model now); null when not looking through a view.
  QImage viewPicture();
  double imageOverlayOpacity() const { return imageOverlayOpacity_; }

  // Shows, instead of the blend, how many views saw each point of the surface (a heat map,
  // samples/coverage.h), in the colours of coverageColour.
  void setShowCoverage(bool on);
  bool showingCoverage() const { return showCoverage_; }
  // The heat map's colour for a point `views` views saw (1 to 5, 5 meaning 5 or more; invalid for
  // 0).
  static QColor coverageColour(int views);

  void setOverlayShown(SurfaceOverlay overlay, bool shown);
  bool overlayShown(SurfaceOverlay overlay) const { return overlays_[int(overlay)]; }
  // The view whose samples SurfaceOverlay::ViewSamples shows (empty: none).
  void setSampleSitesView(const std::string& view);
  const std::string& sampleSitesView() const { return sitesView_; }
  // At most this many points show a view's samples (evenly thinned).
  static constexpr size_t kMaxSampleSites = 6000;
  // The overlays' colours (sRGB), for the legend in the status bar and the tests.
  static QColor overlayColour(SurfaceOverlay overlay);

  // For the benchmark: each frame then waits for OpenGL to finish its uploads, its draw and the
  // overlay, and records how long each took (what Qt does after paintGL is not in them).
  struct FrameTimes {
    double uploadMs = 0.0, drawMs = 0.0, overlayMs = 0.0;
  };
  void setMeasuringFrames(bool on) { measuringFrames_ = on; }
  // Asks for a new frame. (QWidget::update would not draw one: the picture is the surface's.)
  void requestFrame();
  // The picture on screen, in device pixels, with everything drawn over the model.
  QImage grabFramebuffer();
  // The native window the picture is drawn in, which takes the input first (for tests that
  // deliver input as the window system does).
  QWindow* surfaceWindow() const;
  // Frames drawn so far (paintGL calls that drew the surface).
  uint64_t framesDrawn() const { return framesDrawn_; }
  const FrameTimes& lastFrame() const { return lastFrame_; }

  // True when the picture on screen is the slice filled for the current eye from the current
  // preview (nothing left to refill): what tests and the benchmark wait for.
  bool converged() const;
  // Surface bounds of the model (for framing).
  const Bounds3& bounds() const { return bounds_; }

 Q_SIGNALS:
  void cameraChanged();
  void convergedChanged(bool converged);
  // The eyedropper picked a colour (sRGB, from the picture on screen).
  void colourPicked(const QColor& colour);
  // Something the artist should know (why a click did nothing, a refused stroke).
  void hint(const QString& message);

 protected:
  void mousePressEvent(QMouseEvent* event) override;
  void mouseMoveEvent(QMouseEvent* event) override;
  void mouseReleaseEvent(QMouseEvent* event) override;
  void wheelEvent(QWheelEvent* event) override;
  void leaveEvent(QEvent* event) override;

 private:
  void initializeGL();
  void paintGL();
  void takePreview();
  void startRefill();
  void refillFinished();
  void moved();
  // The camera is being moved by a drag or an animation.
  bool navigating() const;
  void adaptNavigationScale();
  void releaseGl();
  bool overlayNeeded() const;
  void paintOverlay(QPainter& painter);
  void updateOverlay(const paint::PixelRect& rect);
  void enterPaintView();
  void loadImageOverlay();
  void buildCoverage();
  // Gives the renderer the overlays' geometry where it is out of date.
  void updateSurfaceOverlays();
  // Where a view's picture lies in the widget (fitted and centred, as the view is shown).
  QRectF viewRect(const camera::Camera& view) const;
  double pressureOf(const QMouseEvent* event) const;

  ProjectDocument& document_;
  PreviewEngine& engine_;
  ViewportSurface* surface_ = nullptr;  // owned by its container, a child of this widget
  OrbitCamera orbit_;
  Bounds3 bounds_;

  std::shared_ptr<Preview> preview_;  // what the renderer was made from
  std::unique_ptr<gpu::SurfaceRenderer> renderer_;
  bool rendererStale_ = true;  // preview_ changed since the renderer was made
  // The surface as last drawn, for the camera it was drawn with (see paintGL).
  std::unique_ptr<QOpenGLFramebufferObject> surfaceFrame_;
  std::unique_ptr<QOpenGLFramebufferObject> navigationFrame_;  // half size, while navigating
  std::optional<camera::Camera> surfaceFrameCamera_;
  bool surfaceFrameStale_ = true;
  std::string glError_;
  unsigned grabTarget_ = 0;  // the framebuffer grabFramebuffer() draws into (0: the window's)

  // The slice refill on a worker: the preview it refills (kept alive; set from the start of a
  // refill until its result is taken, which QFutureWatcher::isRunning() does not tell) and the
  // eye it fills for.
  QFutureWatcher<std::vector<int>> refill_;
  std::shared_ptr<Preview> refilling_;
  std::shared_ptr<std::atomic<bool>> refillCancel_;  // set: the refill under way stops
  std::vector<int> pendingUpload_;
  bool uploadAll_ = true;
  drawable::Eye filledEye_;  // the eye of the last refill
  bool filled_ = false;      // the slice has been refilled since the preview arrived
  bool exact_ = false;       // ... and the last refill was for exactly filledEye_
  // How long the last refill took, and the time since it ended (or since this one started).
  QElapsedTimer refillClock_;
  double lastRefillMs_ = 0.0;
  QTimer refillPause_;  // starts the next refill while moving once the pause is over
  // While navigating, the surface is drawn at 1 / navigationScale_ of the size (2 to 4).
  int navigationScale_ = 2;
  QElapsedTimer navigationClock_;  // since the last navigating frame

  // Mouse navigation.
  enum class Drag { None, Orbit, Pan };
  Drag drag_ = Drag::None;
  QPointF lastMouse_;

  // Painting: the view looked through, its layer as an image masked to where the view sees the
  // surface (shown over the preview until the bake has caught up), and the brush's outline.
  Tool tool_ = Tool::Navigate;
  paint::Brush brush_;
  std::string lockedView_;
  QImage overlay_;
  QImage imageOverlay_;  // the view's image, loaded while the opacity is above 0
  std::string imageOverlayPath_;
  double imageOverlayOpacity_ = 0.0;
  bool measuringFrames_ = false;
  // The coverage heat map, in the layout of the preview it was made for.
  bool showCoverage_ = false;
  std::unique_ptr<drawable::EyeSlice> coverageSlice_;
  std::shared_ptr<Preview> coverageFor_;
  uint64_t coverageRevision_ = 0;
  uint64_t framesDrawn_ = 0;
  // Overlays: which are shown, and what the renderer holds (cleared when it is made again).
  bool overlays_[3] = {false, false, false};
  bool overlaysUploaded_[3] = {false, false, false};
  std::string sitesView_;
  uint64_t sitesRevision_ = 0;  // the samples revision of the uploaded sites
  bool externallyMoving_ = false;
  FrameTimes lastFrame_;
  std::vector<uint8_t> coverage_;  // per view pixel: 1 where its ray hits the surface
  bool stroking_ = false;
  QPointF mouse_;
  bool mouseInside_ = false;

  // An animated move to a view.
  QTimer animation_;
  QElapsedTimer animationClock_;
  OrbitCamera animationFrom_, animationTo_;
};

}  // namespace aspect::editor
