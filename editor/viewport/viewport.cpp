#include "viewport/viewport.h"

#include <QMouseEvent>
#include <QOpenGLContext>
#include <QPainter>
#include <QWheelEvent>
#include <QtConcurrent/QtConcurrentRun>

#include <cmath>

namespace aspect::editor {
namespace {

// The slice refills a chart when the direction to the eye turned by more than this; below it the
// difference is under the representation's own direction resolution.
constexpr double kRefillDegrees = 0.5;
constexpr int kAnimationMs = 350;

bool sameEye(const drawable::Eye& a, const drawable::Eye& b) {
  return a.orthographic == b.orthographic && a.position == b.position && a.towardEye == b.towardEye;
}

}  // namespace

Viewport::Viewport(ProjectDocument& document, PreviewEngine& engine, QWidget* parent)
    : QOpenGLWidget(parent), document_(document), engine_(engine) {
  setMinimumSize(320, 240);
  setFocusPolicy(Qt::StrongFocus);
  setToolTip(QString());
  // The model's bounds from its limit surface (display tessellation bounds come with a preview).
  bounds_ = document_.workspace().scene->tessellation().bounds();
  orbit_.frame(bounds_);
  connect(&engine_, &PreviewEngine::previewReady, this, &Viewport::takePreview);
  connect(&refill_, &QFutureWatcher<std::vector<int>>::finished, this, &Viewport::refillFinished);
  animation_.setInterval(15);
  connect(&animation_, &QTimer::timeout, this, [this] {
    const double t = std::min(1.0, animationClock_.elapsed() / double(kAnimationMs));
    const double eased = t * t * (3.0 - 2.0 * t);
    orbit_ = OrbitCamera::between(animationFrom_, animationTo_, t >= 1.0 ? 1.0 : eased);
    if (t >= 1.0) animation_.stop();
    moved();
  });
  takePreview();
}

Viewport::~Viewport() {
  refill_.waitForFinished();
  releaseGl();
}

void Viewport::releaseGl() {
  if (!renderer_) return;
  makeCurrent();
  renderer_.reset();
  doneCurrent();
}

camera::Camera Viewport::camera() const {
  const qreal dpr = devicePixelRatioF();
  return orbit_.camera(std::max(1, int(std::lround(width() * dpr))),
                       std::max(1, int(std::lround(height() * dpr))));
}

void Viewport::setOrbitCamera(const OrbitCamera& orbit) {
  animation_.stop();
  orbit_ = orbit;
  moved();
}

void Viewport::frameAll() {
  animationFrom_ = orbit_;
  OrbitCamera to = orbit_;
  to.frame(bounds_);
  animationTo_ = to;
  animationClock_.start();
  animation_.start();
}

void Viewport::lookAlong(Axis axis) {
  animationFrom_ = orbit_;
  OrbitCamera to = orbit_;
  to.lookAlong(axis, bounds_);
  animationTo_ = to;
  animationClock_.start();
  animation_.start();
}

void Viewport::goToView(const camera::Camera& camera, bool animate) {
  OrbitCamera to = orbit_;
  to.lock(camera, bounds_);
  if (!animate) {
    setOrbitCamera(to);
    return;
  }
  animationFrom_ = orbit_;
  animationTo_ = to;
  animationClock_.start();
  animation_.start();
}

bool Viewport::converged() const {
  if (!preview_) return !engine_.preview();
  return preview_ == engine_.preview() && renderer_ && !rendererStale_ && filled_ && exact_ &&
         !refill_.isRunning() && pendingUpload_.empty() && !uploadAll_ &&
         sameEye(filledEye_, drawable::Eye::of(camera()));
}

void Viewport::takePreview() {
  preview_ = engine_.preview();
  rendererStale_ = true;
  uploadAll_ = true;
  filled_ = false;
  exact_ = false;
  pendingUpload_.clear();
  update();
  startRefill();
}

void Viewport::moved() {
  Q_EMIT cameraChanged();
  update();
  startRefill();
}

void Viewport::startRefill() {
  if (!preview_ || refill_.isRunning()) return;
  const drawable::Eye eye = drawable::Eye::of(camera());
  const bool moving = animation_.isActive() || drag_ != Drag::None;
  // Moving: refill the charts whose direction to the eye turned by more than the threshold. When
  // the camera stops, one pass refills every chart not filled for exactly this eye, so the
  // picture converges on the representation's own.
  if (filled_ && sameEye(eye, filledEye_) && (moving || exact_)) return;
  const double degrees = moving ? kRefillDegrees : 0.0;
  refilling_ = preview_;
  filledEye_ = eye;
  exact_ = !moving;
  std::shared_ptr<Preview> p = preview_;
  refill_.setFuture(
      QtConcurrent::run([p, eye, degrees] { return p->slice->update(eye, degrees); }));
}

void Viewport::refillFinished() {
  std::vector<int> charts = refill_.result();
  const bool current = refilling_ == preview_;
  refilling_.reset();
  if (current) {
    pendingUpload_.insert(pendingUpload_.end(), charts.begin(), charts.end());
    filled_ = true;
    update();
  }
  startRefill();  // the eye may have moved on meanwhile, or the camera stopped
  Q_EMIT convergedChanged(converged());
}

void Viewport::initializeGL() {
  connect(context(), &QOpenGLContext::aboutToBeDestroyed, this, [this] {
    makeCurrent();
    renderer_.reset();
    rendererStale_ = true;
    doneCurrent();
  });
}

void Viewport::paintGL() {
  const qreal dpr = devicePixelRatioF();
  const int w = std::max(1, int(std::lround(width() * dpr)));
  const int h = std::max(1, int(std::lround(height() * dpr)));
  if (rendererStale_ && preview_) {
    renderer_.reset();
    auto created = gpu::SurfaceRenderer::create(preview_->mesh);
    if (created) {
      renderer_ = std::move(*created);
      glError_.clear();
    } else {
      glError_ = created.error().message;
    }
    rendererStale_ = false;
    uploadAll_ = true;
  }
  if (!preview_ || !renderer_ || !filled_) {
    QPainter painter(this);
    painter.fillRect(rect(), QColor::fromRgbF(0.24f, 0.25f, 0.27f));
    painter.setPen(QColor(220, 220, 220));
    const QString text =
        !glError_.empty()
            ? tr("OpenGL cannot draw the preview: %1").arg(QString::fromStdString(glError_))
        : document_.store().sampleCount() == 0
            ? tr("No samples yet.\nImport a drawing or photograph into a view (Views \u2192 Import "
                 "Image) to see the model.")
            : tr("Preparing the preview\u2026");
    painter.drawText(rect().adjusted(20, 20, -20, -20), Qt::AlignCenter | Qt::TextWordWrap, text);
    return;
  }
  if (uploadAll_) {
    renderer_->uploadSlice(*preview_->slice, {});
    uploadAll_ = false;
    pendingUpload_.clear();
  } else if (!pendingUpload_.empty()) {
    renderer_->uploadSlice(*preview_->slice, pendingUpload_);
    pendingUpload_.clear();
  }
  gpu::DrawSettings settings;
  settings.holeColour = kUnpainted;
  settings.background = kBackground;
  settings.backgroundAlpha = 1.0f;
  settings.encodeSrgb = true;
  renderer_->draw(orbit_.camera(w, h), gpu::Shading::Slice, defaultFramebufferObject(), w, h,
                  settings);
}

void Viewport::mousePressEvent(QMouseEvent* event) {
  const bool orbitButton =
      event->button() == Qt::MiddleButton ||
      (event->button() == Qt::LeftButton && (event->modifiers() & Qt::AltModifier));
  if (!orbitButton) return QOpenGLWidget::mousePressEvent(event);
  animation_.stop();
  drag_ = (event->modifiers() & Qt::ShiftModifier) ? Drag::Pan : Drag::Orbit;
  lastMouse_ = event->position();
  event->accept();
}

void Viewport::mouseMoveEvent(QMouseEvent* event) {
  if (drag_ == Drag::None) return QOpenGLWidget::mouseMoveEvent(event);
  const QPointF delta = event->position() - lastMouse_;
  lastMouse_ = event->position();
  if (drag_ == Drag::Orbit) {
    // A drag across the viewport's height turns half a turn.
    const double perPixel = kPi / std::max(1, height());
    orbit_.orbit(-delta.x() * perPixel, delta.y() * perPixel);
  } else {
    orbit_.pan(delta.x(), delta.y(), height());
  }
  moved();
}

void Viewport::mouseReleaseEvent(QMouseEvent* event) {
  if (drag_ == Drag::None) return QOpenGLWidget::mouseReleaseEvent(event);
  drag_ = Drag::None;
  startRefill();
}

void Viewport::wheelEvent(QWheelEvent* event) {
  animation_.stop();
  const double steps = event->angleDelta().y() / 120.0;
  orbit_.zoom(std::pow(0.85, steps));
  moved();
  event->accept();
}

}  // namespace aspect::editor
