#pragma once
// The 3D view: a thin QOpenGLWidget adapter around the core's SurfaceRenderer, drawing the
// preview's per-eye slice (one texture tap per chart and pixel, fast enough to orbit on a CPU
// rasteriser). Navigation is orbit_camera.h's. When the eye has turned, the slice's charts are
// refilled on a worker thread while the last picture stays on screen; it converges when the
// camera stops. Nothing here reconstructs or bakes: that is the core's, driven by the preview
// engine.

#include <QElapsedTimer>
#include <QFutureWatcher>
#include <QOpenGLWidget>
#include <QTimer>

#include <memory>
#include <vector>

#include "aspect/gpu/surface_renderer.h"
#include "preview/preview_engine.h"
#include "viewport/orbit_camera.h"

namespace aspect::editor {

class Viewport : public QOpenGLWidget {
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

  // True when the picture on screen is the slice filled for the current eye from the current
  // preview (nothing left to refill): what tests and the benchmark wait for.
  bool converged() const;
  // Surface bounds of the model (for framing).
  const Bounds3& bounds() const { return bounds_; }

 Q_SIGNALS:
  void cameraChanged();
  void convergedChanged(bool converged);

 protected:
  void initializeGL() override;
  void paintGL() override;
  void mousePressEvent(QMouseEvent* event) override;
  void mouseMoveEvent(QMouseEvent* event) override;
  void mouseReleaseEvent(QMouseEvent* event) override;
  void wheelEvent(QWheelEvent* event) override;

 private:
  void takePreview();
  void startRefill();
  void refillFinished();
  void moved();
  void releaseGl();

  ProjectDocument& document_;
  PreviewEngine& engine_;
  OrbitCamera orbit_;
  Bounds3 bounds_;

  std::shared_ptr<Preview> preview_;  // what the renderer was made from
  std::unique_ptr<gpu::SurfaceRenderer> renderer_;
  bool rendererStale_ = true;  // preview_ changed since the renderer was made
  std::string glError_;

  // The slice refill on a worker: the preview it refills (kept alive) and the eye it fills for.
  QFutureWatcher<std::vector<int>> refill_;
  std::shared_ptr<Preview> refilling_;
  std::vector<int> pendingUpload_;
  bool uploadAll_ = true;
  drawable::Eye filledEye_;  // the eye of the last refill
  bool filled_ = false;      // the slice has been refilled since the preview arrived
  bool exact_ = false;       // ... and the last refill was for exactly filledEye_

  // Mouse navigation.
  enum class Drag { None, Orbit, Pan };
  Drag drag_ = Drag::None;
  QPointF lastMouse_;

  // An animated move to a view.
  QTimer animation_;
  QElapsedTimer animationClock_;
  OrbitCamera animationFrom_, animationTo_;
};

}  // namespace aspect::editor
