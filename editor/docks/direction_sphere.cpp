#include "docks/direction_sphere.h"

#include <QPainter>

#include <algorithm>
#include <cmath>

namespace aspect::editor {

DirectionSphere::DirectionSphere(QWidget* parent) : QWidget(parent) {
  setToolTip(
      tr("The directions the model is seen from: bright where a view's samples are, dim "
         "where the blend fills in from neighbouring directions, dark where there is "
         "nothing. The cross is the eye. Left: the front half (+z), right: the back."));
}

void DirectionSphere::setDirections(std::vector<Vec3> centres,
                                    std::vector<samples::DirectionState> states) {
  centres_ = std::move(centres);
  states_ = std::move(states);
  update();
}

void DirectionSphere::setEye(const Vec3& towardEye) {
  eye_ = towardEye.normalized();
  update();
}

int DirectionSphere::count(samples::DirectionState state) const {
  return int(std::count(states_.begin(), states_.end(), state));
}

void DirectionSphere::paintEvent(QPaintEvent*) {
  QPainter painter(this);
  painter.setRenderHint(QPainter::Antialiasing);
  const double radius = std::max(10.0, std::min(width() / 4.0, height() / 2.0) - 10.0);
  const QPointF centres[2] = {QPointF(width() / 4.0, height() / 2.0 - 4),
                              QPointF(3.0 * width() / 4.0, height() / 2.0 - 4)};
  for (const QPointF& c : centres) {
    painter.setPen(QPen(QColor(120, 120, 120), 1));
    painter.setBrush(QColor(30, 32, 36));
    painter.drawEllipse(c, radius, radius);
  }
  // A direction on its disc: the front seen from +z (x right), the back seen from -z (x left).
  auto place = [&](const Vec3& d) {
    const bool front = d.z() >= 0.0;
    const QPointF& c = centres[front ? 0 : 1];
    return QPointF(c.x() + (front ? d.x() : -d.x()) * radius, c.y() - d.y() * radius);
  };
  const double dot = std::clamp(radius / 28.0, 1.2, 3.0);
  for (size_t i = 0; i < centres_.size() && i < states_.size(); ++i) {
    const QColor colour = states_[i] == samples::DirectionState::Seen     ? QColor(120, 230, 120)
                          : states_[i] == samples::DirectionState::Filled ? QColor(150, 120, 50)
                                                                          : QColor(70, 70, 78);
    painter.setPen(Qt::NoPen);
    painter.setBrush(colour);
    painter.drawEllipse(place(centres_[i]), dot, dot);
  }
  const QPointF eye = place(eye_);
  painter.setPen(QPen(QColor(0, 0, 0), 4));
  painter.drawLine(eye + QPointF(-6, 0), eye + QPointF(6, 0));
  painter.drawLine(eye + QPointF(0, -6), eye + QPointF(0, 6));
  painter.setPen(QPen(QColor(255, 90, 90), 2));
  painter.drawLine(eye + QPointF(-6, 0), eye + QPointF(6, 0));
  painter.drawLine(eye + QPointF(0, -6), eye + QPointF(0, 6));
  painter.setPen(palette().color(QPalette::WindowText));
  const QFontMetrics metrics(font());
  painter.drawText(QRectF(0, height() - metrics.height(), width() / 2.0, metrics.height()),
                   Qt::AlignCenter, tr("front"));
  painter.drawText(
      QRectF(width() / 2.0, height() - metrics.height(), width() / 2.0, metrics.height()),
      Qt::AlignCenter, tr("back"));
}

}  // namespace aspect::editor
