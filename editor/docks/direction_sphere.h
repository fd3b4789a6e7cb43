#pragma once
// The sphere of directions the model is seen from (the store's direction bins), drawn as two
// discs, the front half (+z toward the viewer) and the back half, with +y up: which directions
// hold samples of a view (seen), which only samples filled in from neighbouring directions, and
// which nothing; and where the eye is now. Where the eye is among empty directions, the blend is
// guessing.

#include <QWidget>

#include <vector>

#include "aspect/samples/coverage.h"

namespace aspect::editor {

class DirectionSphere : public QWidget {
  Q_OBJECT

 public:
  explicit DirectionSphere(QWidget* parent = nullptr);

  // The bins' directions (unit, outgoing, world) and what each holds.
  void setDirections(std::vector<Vec3> centres, std::vector<samples::DirectionState> states);
  // From the model toward the eye (unit).
  void setEye(const Vec3& towardEye);
  const Vec3& eye() const { return eye_; }
  // Bins in each state, for tests and the tooltip.
  int count(samples::DirectionState state) const;

  QSize sizeHint() const override { return {240, 128}; }
  QSize minimumSizeHint() const override { return {160, 88}; }

 protected:
  void paintEvent(QPaintEvent* event) override;

 private:
  std::vector<Vec3> centres_;
  std::vector<samples::DirectionState> states_;
  Vec3 eye_ = Vec3::UnitZ();
};

}  // namespace aspect::editor
