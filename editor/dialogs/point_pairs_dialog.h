#pragma once
// Solving a photograph's camera from points picked in pairs (camera/resection.h): a feature
// clicked on the model, as the view's camera shows it, and the same feature clicked on the image.
// Four pairs or more solve the pose and focal length; the dialog shows the fit's error and hands
// the solved camera back to the camera dialog, which applies it as any other change.

#include <QDialog>
#include <QImage>
#include <QWidget>

#include <optional>
#include <vector>

#include "aspect/camera/resection.h"
#include "aspect/io/image_io.h"

class QLabel;
class QListWidget;
class QPushButton;

namespace aspect::raycast {
class RayScene;
}

namespace aspect::editor {

// A picture shown fitted into the widget, clicked in the picture's own pixels, with numbered
// markers drawn over it.
class PointCanvas : public QWidget {
  Q_OBJECT

 public:
  explicit PointCanvas(QImage picture, QWidget* parent = nullptr);
  void setPicture(QImage picture);
  void setMarkers(std::vector<std::optional<Vec2>> markers);  // by pair; nullopt: none yet
  QSize sizeHint() const override { return {400, 300}; }

 Q_SIGNALS:
  void clicked(const aspect::Vec2& pixel);

 protected:
  void paintEvent(QPaintEvent* event) override;
  void mousePressEvent(QMouseEvent* event) override;

 private:
  QRectF pictureRect() const;
  QImage picture_;
  std::vector<std::optional<Vec2>> markers_;
};

class PointPairsDialog : public QDialog {
  Q_OBJECT

 public:
  // `model`: the model as `camera` shows it (the viewport looking through the view), at the
  // camera's size; `image`: the view's image.
  PointPairsDialog(const raycast::RayScene& scene, const camera::Camera& camera, QImage model,
                   QImage image, QWidget* parent = nullptr);
  // After Solve: the camera that fits the pairs.
  const std::optional<camera::Resection>& solved() const { return solved_; }
  // Complete pairs so far (tests pick them through the canvases' signals).
  std::vector<camera::Correspondence> pairs() const;
  PointCanvas* modelCanvas() const { return modelCanvas_; }
  PointCanvas* imageCanvas() const { return imageCanvas_; }

 private:
  struct Pair {
    std::optional<Vec3> surface;
    std::optional<Vec2> modelPixel;  // where it was clicked on the model
    std::optional<Vec2> imagePixel;
  };
  void pickedOnModel(const Vec2& pixel);
  void pickedOnImage(const Vec2& pixel);
  void refresh();
  void solve();

  const raycast::RayScene& scene_;
  camera::Camera camera_;
  std::vector<Pair> pairs_;
  std::optional<camera::Resection> solved_;
  PointCanvas *modelCanvas_, *imageCanvas_;
  QListWidget* list_;
  QPushButton *solve_, *ok_;
  QLabel* status_;
};

}  // namespace aspect::editor
