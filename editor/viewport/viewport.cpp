#include "viewport/viewport.h"

#include <QMouseEvent>
#include <QOpenGLContext>
#include <QOpenGLExtraFunctions>
#include <QOpenGLFramebufferObject>
#include <QOpenGLFunctions>
#include <QOpenGLPaintDevice>
#include <QPainter>
#include <QPointingDevice>
#include <QVBoxLayout>
#include <QWheelEvent>
#include <QtConcurrent/QtConcurrentRun>

#include <tbb/task_arena.h>

#include <cmath>
#include <cstdio>

#include "aspect/drawable/overlay_geometry.h"
#include "aspect/samples/coverage.h"
#include "viewport/viewport_surface.h"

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
    : QWidget(parent), document_(document), engine_(engine) {
  surface_ = new ViewportSurface(
      *this, [this] { initializeGL(); }, [this] { paintGL(); });
  auto* layout = new QVBoxLayout(this);
  layout->setContentsMargins(0, 0, 0, 0);
  QWidget* container = QWidget::createWindowContainer(surface_, this);
  // Clicking the picture focuses the surface; its keys come back here (viewport_surface.h).
  container->setFocusPolicy(Qt::StrongFocus);
  layout->addWidget(container);
  setMinimumSize(320, 240);
  setFocusPolicy(Qt::StrongFocus);
  setFocusProxy(container);
  setToolTip(QString());
  // The model's bounds from its limit surface (display tessellation bounds come with a preview).
  bounds_ = document_.workspace().scene->tessellation().bounds();
  orbit_.frame(bounds_);
  connect(&engine_, &PreviewEngine::previewReady, this, &Viewport::takePreview);
  connect(&refill_, &QFutureWatcher<std::vector<int>>::finished, this, &Viewport::refillFinished);
  refillPause_.setSingleShot(true);
  connect(&refillPause_, &QTimer::timeout, this, &Viewport::startRefill);
  animation_.setInterval(15);
  connect(&animation_, &QTimer::timeout, this, [this] {
    const double t = std::min(1.0, animationClock_.elapsed() / double(kAnimationMs));
    const double eased = t * t * (3.0 - 2.0 * t);
    orbit_ = OrbitCamera::between(animationFrom_, animationTo_, t >= 1.0 ? 1.0 : eased);
    if (t >= 1.0) animation_.stop();
    moved();  // after the last step, a whole-resolution frame
  });
  setMouseTracking(true);
  connect(&document_, &ProjectDocument::paintChanged, this,
          [this](const std::string& view, const paint::PixelRect& rect) {
            if (view == paintView()) updateOverlay(rect);
          });
  connect(&document_, &ProjectDocument::changed, this, [this](const ChangeEvent& e) {
    if (e.kind == ChangeEvent::Kind::ViewRenamed && e.previousName == lockedView_)
      lockedView_ = e.view;
    if (e.kind == ChangeEvent::Kind::ViewRemoved && e.view == lockedView_) lockedView_.clear();
    if (e.kind == ChangeEvent::Kind::ViewRenamed && e.previousName == sitesView_)
      sitesView_ = e.view;
    // Looking through a view whose camera changed (an alignment): keep looking through it.
    if (e.kind == ChangeEvent::Kind::ViewCamera && e.view == lockedView_ && orbit_.locked() &&
        !animation_.isActive()) {
      goToView(document_.project().findView(e.view)->camera, false);
      enterPaintView();
    }
    if (e.kind == ChangeEvent::Kind::ViewSamples && e.view == lockedView_) loadImageOverlay();
    requestFrame();
  });
  connect(&engine_, &PreviewEngine::previewReady, this, [this] { requestFrame(); });
  takePreview();
}

Viewport::~Viewport() {
  refill_.waitForFinished();
  refilling_.reset();
  releaseGl();
  // The container destroys the surface and its context after this: nothing left to release.
  if (surface_->context()) disconnect(surface_->context(), nullptr, this, nullptr);
}

void Viewport::requestFrame() {
  surface_->update();
}

QWindow* Viewport::surfaceWindow() const {
  return surface_;
}

QImage Viewport::grabFramebuffer() {
  // Not QOpenGLWindow::grabFramebuffer: that reads the window's back buffer, which after a swap
  // holds no particular frame. The frame is drawn again into a framebuffer of its own.
  if (!surface_->isValid()) return QImage();
  surface_->makeCurrent();
  const qreal dpr = devicePixelRatioF();
  QOpenGLFramebufferObject frame(std::max(1, int(std::lround(width() * dpr))),
                                 std::max(1, int(std::lround(height() * dpr))),
                                 QOpenGLFramebufferObject::CombinedDepthStencil);
  frame.bind();
  grabTarget_ = frame.handle();
  paintGL();
  grabTarget_ = 0;
  QImage picture = frame.toImage();
  frame.release();
  surface_->doneCurrent();
  return picture;
}

void Viewport::releaseGl() {
  if (!renderer_ && !surfaceFrame_ && !navigationFrame_) return;
  surface_->makeCurrent();
  renderer_.reset();
  surfaceFrame_.reset();
  navigationFrame_.reset();
  surface_->doneCurrent();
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

void Viewport::goToView(const std::string& view, bool animate) {
  const project::View* v = document_.project().findView(view);
  if (!v) return;
  lockedView_ = view;
  goToView(v->camera, animate);
  enterPaintView();
  loadImageOverlay();
}

std::string Viewport::paintView() const {
  if (lockedView_.empty() || !orbit_.locked() || animation_.isActive()) return {};
  const project::View* v = document_.project().findView(lockedView_);
  return v && !v->camera.orthographic() ? lockedView_ : std::string();
}

void Viewport::setTool(Tool tool) {
  tool_ = tool;
  const QCursor cursor(tool == Tool::Navigate     ? Qt::ArrowCursor
                       : tool == Tool::Eyedropper ? Qt::CrossCursor
                                                  : Qt::BlankCursor);
  setCursor(cursor);
  surface_->setCursor(cursor);  // what the pointer shows over the picture
  requestFrame();
}

std::optional<Vec2> Viewport::viewPixelAt(const QPointF& p) const {
  const std::string name = paintView();
  if (name.empty()) return std::nullopt;
  const camera::Camera& view = document_.project().findView(name)->camera;
  const camera::Camera shown = camera();
  const double dpr = devicePixelRatioF();
  // fittedInto: scale and centre; invert it.
  const double scale =
      std::min(double(shown.width()) / view.width(), double(shown.height()) / view.height());
  const double ox = 0.5 * (shown.width() - scale * view.width());
  const double oy = 0.5 * (shown.height() - scale * view.height());
  return Vec2((p.x() * dpr - ox) / scale, (p.y() * dpr - oy) / scale);
}

QPointF Viewport::widgetPointOf(const camera::Camera& view, const Vec2& pixel) const {
  const camera::Camera shown = camera();
  const double scale =
      std::min(double(shown.width()) / view.width(), double(shown.height()) / view.height());
  const double dpr = devicePixelRatioF();
  return QPointF((0.5 * (shown.width() - scale * view.width()) + scale * pixel.x()) / dpr,
                 (0.5 * (shown.height() - scale * view.height()) + scale * pixel.y()) / dpr);
}

void Viewport::enterPaintView() {
  const project::View* v = document_.project().findView(lockedView_);
  if (!v) return;
  // Where the view sees the surface: what a stroke can land on (capture ignores the rest).
  const camera::Camera& cam = v->camera;
  coverage_.assign(size_t(cam.width()) * cam.height(), 0);
  document_.workspace().scene->castImage(cam, [&](const raycast::TileHits& tile) {
    for (int y = tile.rect.y0; y < tile.rect.y1; ++y)
      for (int x = tile.rect.x0; x < tile.rect.x1; ++x)
        coverage_[size_t(y) * cam.width() + x] =
            tile.hits[size_t(y - tile.rect.y0) * tile.rect.width() + (x - tile.rect.x0)] ? 1 : 0;
    return true;
  });
  overlay_ = QImage(cam.width(), cam.height(), QImage::Format_ARGB32_Premultiplied);
  overlay_.fill(Qt::transparent);
  updateOverlay({0, 0, cam.width(), cam.height()});
  document_.prepareStroke(lockedView_);
}

void Viewport::updateOverlay(const paint::PixelRect& rect) {
  const project::View* v = document_.project().findView(lockedView_);
  if (!v || overlay_.isNull()) return;
  const io::ImageRGBA* layer =
      v->paint || document_.stroking() ? document_.paintLayer(lockedView_) : nullptr;
  const int w = overlay_.width();
  for (int y = std::max(0, rect.y0); y < std::min(overlay_.height(), rect.y1); ++y) {
    auto* row = reinterpret_cast<QRgb*>(overlay_.scanLine(y));
    for (int x = std::max(0, rect.x0); x < std::min(w, rect.x1); ++x) {
      const float* p = layer && layer->width == w ? layer->at(x, y) : nullptr;
      const float a = p && coverage_[size_t(y) * w + x] ? std::clamp(p[3], 0.0f, 1.0f) : 0.0f;
      auto channel = [&](int c) {
        return int(std::lround(255.0f * a * io::linearToSrgb(std::clamp(p[c], 0.0f, 1.0f))));
      };
      row[x] = a > 0.0f ? qRgba(channel(0), channel(1), channel(2), int(std::lround(255 * a)))
                        : qRgba(0, 0, 0, 0);
    }
  }
  requestFrame();
}

QRectF Viewport::viewRect(const camera::Camera& view) const {
  const double dpr = devicePixelRatioF();
  const double scale = std::min(width() * dpr / view.width(), height() * dpr / view.height()) / dpr;
  return QRectF((width() - scale * view.width()) / 2, (height() - scale * view.height()) / 2,
                scale * view.width(), scale * view.height());
}

QImage displayImage(const io::ImageRGBA& image) {
  QImage shown(image.width, image.height, QImage::Format_ARGB32);
  auto code = [](float c) {
    return int(std::lround(255.0f * io::linearToSrgb(std::clamp(c, 0.0f, 1.0f))));
  };
  for (int y = 0; y < image.height; ++y) {
    auto* row = reinterpret_cast<QRgb*>(shown.scanLine(y));
    for (int x = 0; x < image.width; ++x) {
      const float* p = image.at(x, y);
      row[x] = qRgba(code(p[0]), code(p[1]), code(p[2]),
                     int(std::lround(255.0f * std::clamp(p[3], 0.0f, 1.0f))));
    }
  }
  return shown;
}

QImage Viewport::viewPicture() {
  const std::string view = paintView();
  if (view.empty()) return {};
  const camera::Camera& cam = document_.project().findView(view)->camera;
  // The model alone: without the image laid over it for lining up.
  const double opacity = imageOverlayOpacity_;
  imageOverlayOpacity_ = 0.0;
  const QImage screen = grabFramebuffer();
  imageOverlayOpacity_ = opacity;
  const double dpr = devicePixelRatioF();
  const QRectF r = viewRect(cam);
  const QRect device(int(std::lround(r.x() * dpr)), int(std::lround(r.y() * dpr)),
                     int(std::lround(r.width() * dpr)), int(std::lround(r.height() * dpr)));
  return screen.copy(device).scaled(cam.width(), cam.height(), Qt::IgnoreAspectRatio,
                                    Qt::SmoothTransformation);
}

void Viewport::setImageOverlayOpacity(double opacity) {
  imageOverlayOpacity_ = std::clamp(opacity, 0.0, 1.0);
  loadImageOverlay();
  requestFrame();
}

void Viewport::loadImageOverlay() {
  const project::View* v = document_.project().findView(lockedView_);
  if (imageOverlayOpacity_ <= 0.0 || !v || !v->image) {
    imageOverlay_ = QImage();
    imageOverlayPath_.clear();
    return;
  }
  if (v->image->string() == imageOverlayPath_ && !imageOverlay_.isNull()) return;
  // Read as Aspect reads every image (any format OpenImageIO reads), shown in sRGB.
  auto image = io::readImage(*v->image);
  imageOverlayPath_ = v->image->string();
  imageOverlay_ = QImage();
  if (!image) return Q_EMIT hint(QString::fromStdString(image.error().message));
  imageOverlay_ = displayImage(*image);
}

void Viewport::paintOverlay(QPainter& painter) {
  const bool painting = tool_ == Tool::Brush || tool_ == Tool::Eraser;
  const std::string view = paintView();
  painter.setRenderHint(QPainter::SmoothPixmapTransform);
  if (!view.empty() && !imageOverlay_.isNull() && imageOverlayOpacity_ > 0.0) {
    // The view's image over the model, whole, to line the two up.
    painter.setOpacity(imageOverlayOpacity_);
    painter.drawImage(viewRect(document_.project().findView(view)->camera), imageOverlay_);
    painter.setOpacity(1.0);
  }
  if (!view.empty() && !overlay_.isNull() && (document_.stroking() || !engine_.upToDate())) {
    // The layer where the bake has not caught up yet: as the view shows it, fitted like the view.
    painter.drawImage(viewRect(document_.project().findView(view)->camera), overlay_);
  }
  if (painting && mouseInside_) {
    // The brush's outline, at its size on screen.
    double radius = 10.0;
    if (!view.empty()) {
      const project::View* v = document_.project().findView(view);
      const double dpr = devicePixelRatioF();
      radius = brush_.radius *
               std::min(width() * dpr / v->camera.width(), height() * dpr / v->camera.height()) /
               dpr;
    }
    painter.setRenderHint(QPainter::Antialiasing);
    painter.setBrush(Qt::NoBrush);
    painter.setPen(QPen(QColor(0, 0, 0, 160), 2.5));
    painter.drawEllipse(mouse_, radius, radius);
    painter.setPen(QPen(view.empty() ? QColor(255, 120, 120) : QColor(255, 255, 255), 1.2));
    painter.drawEllipse(mouse_, radius, radius);
  }
}

double Viewport::pressureOf(const QMouseEvent* event) const {
  const QPointingDevice* device = event->pointingDevice();
  if (device && device->type() == QInputDevice::DeviceType::Stylus && !event->points().isEmpty())
    return std::clamp(double(event->points().first().pressure()), 0.0, 1.0);
  return 1.0;
}

bool Viewport::converged() const {
  if (!preview_) return !engine_.preview();
  if (showCoverage_)  // the heat map does not depend on the eye
    return preview_ == engine_.preview() && renderer_ && !rendererStale_ && filled_ &&
           coverageSlice_ && coverageFor_ == preview_ &&
           coverageRevision_ == document_.samplesRevision();
  return preview_ == engine_.preview() && renderer_ && !rendererStale_ && filled_ && exact_ &&
         !refilling_ && pendingUpload_.empty() && !uploadAll_ &&
         sameEye(filledEye_, drawable::Eye::of(camera()));
}

void Viewport::takePreview() {
  preview_ = engine_.preview();
  rendererStale_ = true;
  uploadAll_ = true;
  filled_ = false;
  exact_ = false;
  pendingUpload_.clear();
  requestFrame();
  startRefill();
}

void Viewport::setShowCoverage(bool on) {
  if (on == showCoverage_) return;
  showCoverage_ = on;
  if (!on) {
    coverageSlice_.reset();
    coverageFor_.reset();
    uploadAll_ = true;  // the preview's slice back, with what was refilled meanwhile
  }
  requestFrame();
}

QColor Viewport::coverageColour(int views) {
  // One hue per count, dark to bright: the fewer views, the less a blend has to work with.
  static const QColor ramp[] = {QColor(40, 70, 160), QColor(30, 150, 160), QColor(60, 170, 60),
                                QColor(230, 200, 40), QColor(220, 60, 40)};
  return views <= 0 ? QColor() : ramp[std::min(views, 5) - 1];
}

void Viewport::buildCoverage() {
  // Each texel of the preview's layout coloured by how many views saw it (samples/coverage.h).
  const samples::CoverageMap map(document_.store());
  Vec3 linear[6];
  for (int n = 1; n <= 5; ++n) {
    const QColor c = coverageColour(n);
    linear[n] = Vec3(io::srgbToLinear(float(c.redF())), io::srgbToLinear(float(c.greenF())),
                     io::srgbToLinear(float(c.blueF())));
  }
  coverageSlice_ = std::make_unique<drawable::EyeSlice>(
      *preview_->representation, preview_->slice->options(), preview_->slice.get());
  coverageSlice_->fillWith([&](int chart, const Vec2& st) -> std::optional<Vec3> {
    const int views = map.viewsSeeing(chart, st);
    if (views <= 0) return std::nullopt;
    return linear[std::min(views, 5)];
  });
  coverageFor_ = preview_;
  coverageRevision_ = document_.samplesRevision();
}

QColor Viewport::overlayColour(SurfaceOverlay overlay) {
  switch (overlay) {
    case SurfaceOverlay::ChartBoundaries:
      return QColor(235, 235, 235);
    case SurfaceOverlay::ControlMesh:
      return QColor(255, 150, 40);
    case SurfaceOverlay::ViewSamples:
      return QColor(40, 220, 255);
  }
  return {};
}

void Viewport::setOverlayShown(SurfaceOverlay overlay, bool shown) {
  if (overlays_[int(overlay)] == shown) return;
  overlays_[int(overlay)] = shown;
  overlaysUploaded_[int(overlay)] = false;
  surfaceFrameStale_ = true;
  requestFrame();
}

void Viewport::setSampleSitesView(const std::string& view) {
  if (view == sitesView_) return;
  sitesView_ = view;
  overlaysUploaded_[int(SurfaceOverlay::ViewSamples)] = false;
  if (overlays_[int(SurfaceOverlay::ViewSamples)]) {
    surfaceFrameStale_ = true;
    requestFrame();
  }
}

void Viewport::updateSurfaceOverlays() {
  auto styleOf = [this](SurfaceOverlay overlay) {
    const QColor c = overlayColour(overlay);
    gpu::OverlayStyle style;
    style.colour = Vec3(io::srgbToLinear(float(c.redF())), io::srgbToLinear(float(c.greenF())),
                        io::srgbToLinear(float(c.blueF())));
    return style;
  };
  // The samples' sites follow the samples.
  const int sites = int(SurfaceOverlay::ViewSamples);
  if (overlays_[sites] && sitesRevision_ != document_.samplesRevision())
    overlaysUploaded_[sites] = false;
  for (int k = 0; k < 3; ++k) {
    if (overlaysUploaded_[k]) continue;
    overlaysUploaded_[k] = true;
    surfaceFrameStale_ = true;
    if (!overlays_[k]) {
      renderer_->clearOverlay(k);
      continue;
    }
    const auto overlay = SurfaceOverlay(k);
    gpu::OverlayStyle style = styleOf(overlay);
    if (overlay == SurfaceOverlay::ChartBoundaries) {
      // Thin and half transparent: the picture under them is what matters.
      style.opacity = 0.55f;
      renderer_->setOverlay(k, gpu::OverlayPrimitive::Lines,
                            drawable::chartBoundarySegments(preview_->mesh), style);
    } else if (overlay == SurfaceOverlay::ControlMesh) {
      style.opacity = 0.9f;
      style.hiddenOpacity = 0.25f;  // the whole cage, its far side faint
      renderer_->setOverlay(k, gpu::OverlayPrimitive::Lines,
                            drawable::controlMeshSegments(document_.workspace().surface.mesh()),
                            style);
    } else {
      style.pointSize = float(2.0 * devicePixelRatioF());
      const project::View* view =
          sitesView_.empty() ? nullptr : document_.project().findView(sitesView_);
      renderer_->setOverlay(
          k, gpu::OverlayPrimitive::Points,
          view ? samples::sourceSites(document_.store(), view->source, kMaxSampleSites)
               : std::vector<Vec3>{},
          style);
      sitesRevision_ = document_.samplesRevision();
    }
  }
}

void Viewport::adaptNavigationScale() {
  // Dynamic resolution while the camera moves: from the time between navigating frames (what
  // the artist sees, Qt's part included), a coarser frame when they come slower than 30 a
  // second, a finer one when there is time to spare. Halving is the finest; a quarter the
  // coarsest.
  if (navigationClock_.isValid() && navigationClock_.elapsed() < 250) {
    const qint64 ms = navigationClock_.elapsed();
    if (ms > 36 && navigationScale_ < 4)
      ++navigationScale_;
    else if (ms < 22 && navigationScale_ > 2)
      --navigationScale_;
  }
  navigationClock_.start();
}

bool Viewport::navigating() const {
  return animation_.isActive() || drag_ != Drag::None || externallyMoving_;
}

void Viewport::setExternallyMoving(bool moving) {
  externallyMoving_ = moving;
  requestFrame();
  if (!moving) startRefill();  // converge on the camera where it stopped
}

void Viewport::showBetween(const std::string& from, const std::string& to, double t) {
  const project::View* a = document_.project().findView(from);
  const project::View* b = document_.project().findView(to);
  if (!a || !b) return;
  if (t <= 0.0) return goToView(from, false);
  if (t >= 1.0) return goToView(to, false);
  OrbitCamera start = orbit_, end = orbit_;
  start.lock(a->camera, bounds_);
  end.lock(b->camera, bounds_);
  lockedView_.clear();  // between views the brush has no view to paint on
  setOrbitCamera(OrbitCamera::between(start, end, t));
}

void Viewport::moved() {
  Q_EMIT cameraChanged();
  requestFrame();
  startRefill();
}

void Viewport::startRefill() {
  const bool moving = navigating();
  if (refilling_) {
    // The camera stopped during a refill for the moving eye: it is stopped (the charts it did
    // stay filled), and refillFinished() comes back here for the exact one.
    if (!moving && !exact_) refillCancel_->store(true);
    return;
  }
  if (!preview_) return;
  const drawable::Eye eye = drawable::Eye::of(camera());
  // Moving: refill the charts whose direction to the eye turned by more than the threshold. When
  // the camera stops, one pass refills every chart not filled for exactly this eye, so the
  // picture converges on the representation's own.
  if (filled_ && sameEye(eye, filledEye_) && (moving || exact_)) return;
  // While moving, a refill waits as long after the last one as that one took: on two cores the
  // rasteriser draws each frame with the core a refill would take, so the frame rate halves while
  // one runs. The colours follow the eye a few times a second; at the stop they converge.
  if (moving && filled_ && refillClock_.isValid() &&
      refillClock_.elapsed() < qint64(lastRefillMs_)) {
    if (!refillPause_.isActive())
      refillPause_.start(int(lastRefillMs_ - refillClock_.elapsed()) + 1);
    return;
  }
  refillPause_.stop();
  const double degrees = moving ? kRefillDegrees : 0.0;
  refilling_ = preview_;  // also: a refill is under way until refillFinished()
  filledEye_ = eye;
  exact_ = !moving;
  std::shared_ptr<Preview> p = preview_;
  refillCancel_ = std::make_shared<std::atomic<bool>>(false);
  refillClock_.start();
  refill_.setFuture(QtConcurrent::run([p, eye, degrees, moving, cancel = refillCancel_] {
    // While the camera moves, the refill keeps to one thread: the rasteriser (llvmpipe on a
    // machine without a GPU) draws each frame with the others.
    tbb::task_arena arena(moving ? 1 : tbb::task_arena::automatic);
    return arena.execute([&] { return p->slice->update(eye, degrees, cancel.get()); });
  }));
}

void Viewport::refillFinished() {
  // (A stopped refill says nothing of how long one takes.)
  if (!refillCancel_->load()) lastRefillMs_ = double(refillClock_.elapsed());
  refillClock_.start();  // from now, the pause
  std::vector<int> charts = refill_.result();
  const bool current = refilling_ == preview_;
  refilling_.reset();
  if (current) {
    pendingUpload_.insert(pendingUpload_.end(), charts.begin(), charts.end());
    filled_ = true;
    requestFrame();
  }
  startRefill();  // the eye may have moved on meanwhile, or the camera stopped
  Q_EMIT convergedChanged(converged());
}

void Viewport::initializeGL() {
  connect(surface_->context(), &QOpenGLContext::aboutToBeDestroyed, this, [this] {
    surface_->makeCurrent();
    renderer_.reset();
    surfaceFrame_.reset();
    navigationFrame_.reset();
    surfaceFrameStale_ = true;
    rendererStale_ = true;
    surface_->doneCurrent();
  });
}

void Viewport::paintGL() {
  const qreal dpr = devicePixelRatioF();
  const int w = std::max(1, int(std::lround(width() * dpr)));
  const int h = std::max(1, int(std::lround(height() * dpr)));
  const GLuint target = grabTarget_ ? grabTarget_ : surface_->defaultFramebufferObject();
  // QPainter draws into whichever framebuffer is bound: the window's or the grab's.
  QOpenGLPaintDevice device(QSize(w, h));
  device.setDevicePixelRatio(dpr);
  if (rendererStale_ && preview_) {
    renderer_.reset();
    auto created = gpu::SurfaceRenderer::create(preview_->mesh, &preview_->navigationMesh);
    if (created) {
      renderer_ = std::move(*created);
      glError_.clear();
    } else {
      glError_ = created.error().message;
    }
    rendererStale_ = false;
    uploadAll_ = true;
    surfaceFrameStale_ = true;
    for (bool& uploaded : overlaysUploaded_) uploaded = false;
  }
  if (!preview_ || !renderer_ || !filled_) {
    QPainter painter(&device);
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
  QElapsedTimer frameClock;
  frameClock.start();
  // The benchmark's split of a frame: uploads and the draw, each waited for (llvmpipe renders
  // when the commands are flushed), apart from what Qt then does to put the frame on screen.
  auto finished = [&](double& ms) {
    if (!measuringFrames_) return;
    surface_->context()->functions()->glFinish();
    ms = frameClock.nsecsElapsed() / 1e6;
    frameClock.restart();
  };
  if (showCoverage_) {
    // The heat map stands in for the preview; the preview's refills wait until it is gone.
    if (!coverageSlice_ || coverageRevision_ != document_.samplesRevision() ||
        coverageFor_ != preview_) {
      buildCoverage();
      renderer_->uploadSlice(*coverageSlice_, {}, true);
      surfaceFrameStale_ = true;
    }
  } else if (uploadAll_) {
    renderer_->uploadSlice(*preview_->slice, {}, true);
    uploadAll_ = false;
    pendingUpload_.clear();
    surfaceFrameStale_ = true;
  } else if (!pendingUpload_.empty()) {
    renderer_->uploadSlice(*preview_->slice, pendingUpload_);
    pendingUpload_.clear();
    surfaceFrameStale_ = true;
  }
  updateSurfaceOverlays();
  finished(lastFrame_.uploadMs);
  gpu::DrawSettings settings;
  settings.holeColour = kUnpainted;
  settings.background = kBackground;
  settings.backgroundAlpha = 1.0f;
  settings.encodeSrgb = true;
  // The surface is drawn into a frame of its own and copied to the screen: a frame in which only
  // the overlay changed (a brush's dab, its outline) copies it again rather than drawing the
  // surface, a few milliseconds instead of a whole pass on a CPU rasteriser. While the camera is
  // being moved (a drag, an animation) the surface is drawn at half the resolution and scaled up,
  // as 3D viewports do on slow machines; the picture is whole again when the camera stops.
  const bool reduced = navigating();
  if (reduced) adaptNavigationScale();
  const int fw = reduced ? std::max(1, (w + navigationScale_ - 1) / navigationScale_) : w,
            fh = reduced ? std::max(1, (h + navigationScale_ - 1) / navigationScale_) : h;
  const camera::Camera cam = orbit_.camera(fw, fh);
  settings.coarse = reduced;
  auto drawSurface = [&] {
    auto* gl = surface_->context()->extraFunctions();
    std::unique_ptr<QOpenGLFramebufferObject>& frame = reduced ? navigationFrame_ : surfaceFrame_;
    if (!frame || frame->size() != QSize(fw, fh)) {
      frame = std::make_unique<QOpenGLFramebufferObject>(fw, fh, QOpenGLFramebufferObject::Depth,
                                                         GL_TEXTURE_2D, GL_RGBA8);
      surfaceFrameStale_ = true;
    }
    const bool sameCamera =
        !reduced && surfaceFrameCamera_ && surfaceFrameCamera_->width() == fw &&
        surfaceFrameCamera_->K() == cam.K() &&
        surfaceFrameCamera_->cameraFromWorldRotation() == cam.cameraFromWorldRotation() &&
        surfaceFrameCamera_->cameraFromWorldTranslation() == cam.cameraFromWorldTranslation();
    if (reduced || surfaceFrameStale_ || !sameCamera) {
      renderer_->draw(cam, gpu::Shading::Slice, frame->handle(), fw, fh, settings);
      if (reduced) {
        surfaceFrameCamera_.reset();  // the full frame is out of date now
      } else {
        surfaceFrameCamera_ = cam;
        surfaceFrameStale_ = false;
      }
    }
    gl->glBindFramebuffer(GL_READ_FRAMEBUFFER, frame->handle());
    gl->glBindFramebuffer(GL_DRAW_FRAMEBUFFER, target);
    gl->glBlitFramebuffer(0, 0, fw, fh, 0, 0, w, h, GL_COLOR_BUFFER_BIT,
                          reduced ? GL_LINEAR : GL_NEAREST);
    gl->glBindFramebuffer(GL_FRAMEBUFFER, target);
  };
  ++framesDrawn_;
  if (!overlayNeeded()) {
    drawSurface();
    finished(lastFrame_.drawMs);
    lastFrame_.overlayMs = 0.0;
    return;
  }
  // Qt's way of mixing: the renderer's GL between begin and end of native painting, so neither
  // QPainter nor the renderer finds the other's state.
  QPainter painter(&device);
  painter.beginNativePainting();
  drawSurface();
  finished(lastFrame_.drawMs);
  painter.endNativePainting();
  paintOverlay(painter);
  painter.end();
  finished(lastFrame_.overlayMs);
}

bool Viewport::overlayNeeded() const {
  const bool painting = tool_ == Tool::Brush || tool_ == Tool::Eraser;
  const bool layerShown =
      !paintView().empty() && !overlay_.isNull() && (document_.stroking() || !engine_.upToDate());
  const bool imageShown =
      !paintView().empty() && !imageOverlay_.isNull() && imageOverlayOpacity_ > 0.0;
  return layerShown || imageShown || (painting && mouseInside_);
}

void Viewport::mousePressEvent(QMouseEvent* event) {
  if (event->button() == Qt::LeftButton && !(event->modifiers() & Qt::AltModifier) &&
      tool_ != Tool::Navigate) {
    event->accept();
    if (tool_ == Tool::Eyedropper) {
      const QImage picture = grabFramebuffer();
      const double dpr = devicePixelRatioF();
      const QPoint p(int(event->position().x() * dpr), int(event->position().y() * dpr));
      if (picture.rect().contains(p)) Q_EMIT colourPicked(picture.pixelColor(p));
      return;
    }
    const std::string view = paintView();
    if (view.empty())
      return Q_EMIT hint(tr("Look through a view to paint on it: double-click it in Views"));
    paint::Brush brush = brush_;
    brush.eraser = tool_ == Tool::Eraser;
    const Status s = document_.beginStroke(view, brush);
    if (!s.ok()) return Q_EMIT hint(QString::fromStdString(s.error().message));
    stroking_ = true;
    if (auto pixel = viewPixelAt(event->position()))
      document_.strokeTo({*pixel, pressureOf(event)});
    return;
  }
  const bool orbitButton =
      event->button() == Qt::MiddleButton ||
      (event->button() == Qt::LeftButton && (event->modifiers() & Qt::AltModifier));
  if (!orbitButton) return QWidget::mousePressEvent(event);
  animation_.stop();
  drag_ = (event->modifiers() & Qt::ShiftModifier) ? Drag::Pan : Drag::Orbit;
  lastMouse_ = event->position();
  event->accept();
}

void Viewport::mouseMoveEvent(QMouseEvent* event) {
  mouse_ = event->position();
  mouseInside_ = true;
  if (stroking_) {
    if (auto pixel = viewPixelAt(event->position()))
      document_.strokeTo({*pixel, pressureOf(event)});
    return;
  }
  if (tool_ == Tool::Brush || tool_ == Tool::Eraser) requestFrame();  // the outline follows
  if (drag_ == Drag::None) return QWidget::mouseMoveEvent(event);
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
  if (stroking_ && event->button() == Qt::LeftButton) {
    stroking_ = false;
    const Status s = document_.endStroke();
    if (!s.ok()) Q_EMIT hint(QString::fromStdString(s.error().message));
    requestFrame();
    return;
  }
  if (drag_ == Drag::None) return QWidget::mouseReleaseEvent(event);
  drag_ = Drag::None;
  requestFrame();  // the whole resolution again
  startRefill();
}

void Viewport::leaveEvent(QEvent* event) {
  mouseInside_ = false;
  requestFrame();
  QWidget::leaveEvent(event);
}

void Viewport::wheelEvent(QWheelEvent* event) {
  if (stroking_) return;
  animation_.stop();
  const double steps = event->angleDelta().y() / 120.0;
  orbit_.zoom(std::pow(0.85, steps));
  moved();
  event->accept();
}

}  // namespace aspect::editor
