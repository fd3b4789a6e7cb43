#include "dialogs/point_pairs_dialog.h"

#include <QDialogButtonBox>
#include <QHBoxLayout>
#include <QLabel>
#include <QListWidget>
#include <QMouseEvent>
#include <QPainter>
#include <QPushButton>
#include <QVBoxLayout>

#include <algorithm>
#include <cmath>

#include "aspect/raycast/ray_scene.h"
#include "viewport/viewport.h"

namespace aspect::editor {

// ---- PointCanvas ------------------------------------------------------------------------------

PointCanvas::PointCanvas(QImage picture, QWidget* parent)
    : QWidget(parent), picture_(std::move(picture)) {
  setMinimumSize(240, 180);
  setCursor(Qt::CrossCursor);
}

void PointCanvas::setPicture(QImage picture) {
  picture_ = std::move(picture);
  update();
}

void PointCanvas::setMarkers(std::vector<std::optional<Vec2>> markers) {
  markers_ = std::move(markers);
  update();
}

QRectF PointCanvas::pictureRect() const {
  if (picture_.isNull()) return {};
  const double scale =
      std::min(double(width()) / picture_.width(), double(height()) / picture_.height());
  const double w = scale * picture_.width(), h = scale * picture_.height();
  return QRectF((width() - w) / 2, (height() - h) / 2, w, h);
}

void PointCanvas::paintEvent(QPaintEvent*) {
  QPainter painter(this);
  painter.fillRect(rect(), QColor(40, 42, 46));
  const QRectF target = pictureRect();
  painter.setRenderHint(QPainter::SmoothPixmapTransform);
  painter.drawImage(target, picture_);
  painter.setRenderHint(QPainter::Antialiasing);
  const double scale = picture_.isNull() ? 1.0 : target.width() / picture_.width();
  for (size_t i = 0; i < markers_.size(); ++i) {
    if (!markers_[i]) continue;
    const QPointF at(target.x() + markers_[i]->x() * scale, target.y() + markers_[i]->y() * scale);
    painter.setPen(QPen(QColor(0, 0, 0, 200), 3));
    painter.drawEllipse(at, 6, 6);
    painter.setPen(QPen(QColor(255, 210, 60), 1.5));
    painter.drawEllipse(at, 6, 6);
    painter.drawText(at + QPointF(8, -8), QString::number(i + 1));
  }
}

void PointCanvas::mousePressEvent(QMouseEvent* event) {
  const QRectF target = pictureRect();
  if (event->button() != Qt::LeftButton || !target.contains(event->position())) return;
  const double scale = target.width() / picture_.width();
  Q_EMIT clicked(Vec2((event->position().x() - target.x()) / scale,
                      (event->position().y() - target.y()) / scale));
}

// ---- PointPairsDialog -------------------------------------------------------------------------

PointPairsDialog::PointPairsDialog(const raycast::RayScene& scene, const camera::Camera& camera,
                                   QImage model, QImage image, QWidget* parent)
    : QDialog(parent), scene_(scene), camera_(camera) {
  setObjectName("pointPairsDialog");
  setWindowTitle(tr("Solve the Camera From Points"));
  auto* layout = new QVBoxLayout(this);
  auto* help = new QLabel(
      tr("Click a feature on the model (left), then the same feature on the image (right). Four "
         "pairs or more, spread over the model, solve the camera's position, direction and field "
         "of view."),
      this);
  help->setWordWrap(true);
  layout->addWidget(help);
  auto* canvases = new QHBoxLayout;
  modelCanvas_ = new PointCanvas(std::move(model), this);
  modelCanvas_->setToolTip(tr("The model as the view's camera sees it now"));
  imageCanvas_ = new PointCanvas(std::move(image), this);
  imageCanvas_->setToolTip(tr("The view's image"));
  canvases->addWidget(modelCanvas_);
  canvases->addWidget(imageCanvas_);
  layout->addLayout(canvases, 1);
  auto* row = new QHBoxLayout;
  list_ = new QListWidget(this);
  list_->setMaximumHeight(96);
  row->addWidget(list_, 1);
  auto* buttons = new QVBoxLayout;
  auto* removeLast = new QPushButton(tr("Remove the Last Pair"), this);
  solve_ = new QPushButton(tr("Solve"), this);
  solve_->setToolTip(tr("Fit the camera to the pairs (at least four)"));
  buttons->addWidget(removeLast);
  buttons->addWidget(solve_);
  buttons->addStretch();
  row->addLayout(buttons);
  layout->addLayout(row);
  status_ = new QLabel(this);
  status_->setObjectName("pointPairsStatus");
  status_->setWordWrap(true);
  layout->addWidget(status_);
  auto* box = new QDialogButtonBox(QDialogButtonBox::Ok | QDialogButtonBox::Cancel, this);
  ok_ = box->button(QDialogButtonBox::Ok);
  ok_->setText(tr("Use the Solved Camera"));
  layout->addWidget(box);
  connect(box, &QDialogButtonBox::accepted, this, &QDialog::accept);
  connect(box, &QDialogButtonBox::rejected, this, &QDialog::reject);
  connect(modelCanvas_, &PointCanvas::clicked, this, &PointPairsDialog::pickedOnModel);
  connect(imageCanvas_, &PointCanvas::clicked, this, &PointPairsDialog::pickedOnImage);
  connect(removeLast, &QPushButton::clicked, this, [this] {
    if (!pairs_.empty()) pairs_.pop_back();
    solved_.reset();
    refresh();
  });
  connect(solve_, &QPushButton::clicked, this, &PointPairsDialog::solve);
  resize(900, 560);
  refresh();
}

std::vector<camera::Correspondence> PointPairsDialog::pairs() const {
  std::vector<camera::Correspondence> out;
  for (const Pair& p : pairs_)
    if (p.surface && p.imagePixel) out.push_back({*p.imagePixel, *p.surface});
  return out;
}

void PointPairsDialog::pickedOnModel(const Vec2& pixel) {
  const camera::CameraRay ray = camera_.ray(pixel.x(), pixel.y());
  raycast::Ray r;
  r.origin = ray.origin;
  r.direction = ray.direction;
  const auto hit = scene_.intersect(r);
  if (!hit) {
    status_->setText(tr("That point misses the model: click on the surface."));
    return;
  }
  if (pairs_.empty() || pairs_.back().surface) pairs_.push_back({});
  pairs_.back().surface = hit->position;
  pairs_.back().modelPixel = pixel;
  solved_.reset();
  refresh();
}

void PointPairsDialog::pickedOnImage(const Vec2& pixel) {
  if (pairs_.empty() || !pairs_.back().surface || pairs_.back().imagePixel) {
    status_->setText(tr("Click the feature on the model first, then on the image."));
    return;
  }
  pairs_.back().imagePixel = pixel;
  solved_.reset();
  refresh();
}

void PointPairsDialog::refresh() {
  std::vector<std::optional<Vec2>> onModel, onImage;
  list_->clear();
  for (size_t i = 0; i < pairs_.size(); ++i) {
    const Pair& p = pairs_[i];
    onModel.push_back(p.modelPixel);
    onImage.push_back(p.imagePixel);
    QString text = tr("%1: model (%2, %3, %4)")
                       .arg(i + 1)
                       .arg(p.surface->x(), 0, 'f', 3)
                       .arg(p.surface->y(), 0, 'f', 3)
                       .arg(p.surface->z(), 0, 'f', 3);
    text += p.imagePixel ? tr(" \u2194 image (%1, %2)")
                               .arg(p.imagePixel->x(), 0, 'f', 1)
                               .arg(p.imagePixel->y(), 0, 'f', 1)
                         : tr(" \u2194 click it on the image");
    list_->addItem(text);
  }
  modelCanvas_->setMarkers(onModel);
  imageCanvas_->setMarkers(onImage);
  const size_t complete = pairs().size();
  solve_->setEnabled(complete >= size_t(camera::kMinCorrespondences));
  ok_->setEnabled(solved_.has_value());
  if (!solved_)
    status_->setText(
        complete >= size_t(camera::kMinCorrespondences)
            ? tr("%1 pairs: ready to solve.").arg(complete)
            : tr("%1 of at least %2 pairs.").arg(complete).arg(camera::kMinCorrespondences));
}

void PointPairsDialog::solve() {
  auto solved = camera::solveCamera(camera_, pairs());
  if (!solved) {
    solved_.reset();
    status_->setText(QString::fromStdString(solved.error().message));
  } else {
    solved_ = *solved;
    status_->setText(tr("Solved: the pairs are %1 pixels apart on average (RMS), %2 at worst.")
                         .arg(solved->rmsErrorPixels, 0, 'f', 2)
                         .arg(solved->worstErrorPixels, 0, 'f', 2));
  }
  ok_->setEnabled(solved_.has_value());
}

}  // namespace aspect::editor
