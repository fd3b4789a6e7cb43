#include "dialogs/camera_dialog.h"

#include <QDialogButtonBox>
#include <QDoubleSpinBox>
#include <QFormLayout>
#include <QGridLayout>
#include <QGroupBox>
#include <QHBoxLayout>
#include <QLabel>
#include <QPushButton>
#include <QSlider>
#include <QTabWidget>
#include <QVBoxLayout>

#include <cmath>
#include <numbers>

#include "aspect/camera/image_alignment.h"
#include "dialogs/point_pairs_dialog.h"
#include "document/project_document.h"
#include "viewport/viewport.h"

namespace aspect::editor {
namespace {

QDoubleSpinBox* number(QWidget* parent, double range, int decimals, const QString& tip = {}) {
  auto* box = new QDoubleSpinBox(parent);
  box->setRange(-range, range);
  box->setDecimals(decimals);
  box->setKeyboardTracking(false);  // a change is applied when typing ends, not per keystroke
  box->setToolTip(tip);
  box->setFixedWidth(104);
  return box;
}

QWidget* row(QWidget* parent, const std::array<QDoubleSpinBox*, 3>& boxes) {
  auto* w = new QWidget(parent);
  auto* layout = new QHBoxLayout(w);
  layout->setContentsMargins(0, 0, 0, 0);
  for (QDoubleSpinBox* b : boxes) layout->addWidget(b);
  return w;
}

int nextMergeKey() {
  static int key = 0;
  return ++key;
}

}  // namespace

CameraDialog::CameraDialog(ProjectDocument& document, Viewport& viewport, std::string view,
                           QWidget* parent)
    : QDialog(parent),
      document_(document),
      viewport_(viewport),
      view_(std::move(view)),
      original_(document.project().findView(view_)->camera),
      base_(original_),
      mergeKey_(nextMergeKey()),
      undoIndexAtOpen_(document.undoStack().index()),
      overlayAtOpen_(viewport.imageOverlayOpacity()) {
  setObjectName("cameraDialog");
  setWindowTitle(tr("Camera of \u201c%1\u201d").arg(QString::fromStdString(view_)));
  setMaximumWidth(520);  // notes wrap rather than widen it over the viewport
  const project::View& v = *document.project().findView(view_);
  auto* layout = new QVBoxLayout(this);

  // ---- The camera by the numbers ----
  auto* cameraBox = new QGroupBox(tr("Camera (%1 x %2 pixels, the image's size)")
                                      .arg(original_.width())
                                      .arg(original_.height()),
                                  this);
  auto* cameraLayout = new QVBoxLayout(cameraBox);
  tabs_ = new QTabWidget(cameraBox);
  auto* lookAt = new QWidget(tabs_);
  auto* lookAtForm = new QFormLayout(lookAt);
  lookAtForm->setFieldGrowthPolicy(QFormLayout::FieldsStayAtSizeHint);
  for (int i = 0; i < 3; ++i) {
    eye_[size_t(i)] = number(lookAt, 1e9, 4);
    target_[size_t(i)] = number(lookAt, 1e9, 4);
    up_[size_t(i)] = number(lookAt, 1e3, 4);
  }
  lookAtForm->addRow(tr("Eye (x, y, z):"), row(lookAt, eye_));
  lookAtForm->addRow(tr("Looks at:"), row(lookAt, target_));
  lookAtForm->addRow(tr("Up:"), row(lookAt, up_));
  fov_ = number(lookAt, 179, 3, tr("The vertical field of view"));
  fov_->setRange(camera::kMinFovDegrees, camera::kMaxFovDegrees);
  fov_->setSuffix(tr("\u00b0"));
  lookAtForm->addRow(tr("Field of view:"), fov_);
  auto* lookAtNote = new QLabel(
      tr("A look-at has square pixels and the principal point at the image's centre."), lookAt);
  lookAtNote->setWordWrap(true);
  lookAtForm->addRow(lookAtNote);
  tabs_->addTab(lookAt, tr("Look-at"));

  auto* krt = new QWidget(tabs_);
  auto* krtGrid = new QGridLayout(krt);
  // K above, R and t below it: the dialog stays narrow enough to leave the viewport in sight.
  krtGrid->addWidget(new QLabel(tr("K (pixels)"), krt), 0, 0, 1, 3);
  krtGrid->addWidget(new QLabel(tr("R (camera from world)"), krt), 4, 0, 1, 3);
  krtGrid->addWidget(new QLabel(tr("t"), krt), 4, 3);
  for (int i = 0; i < 9; ++i) {
    K_[size_t(i)] = number(krt, 1e7, 4);
    R_[size_t(i)] = number(krt, 1.0, 6);
    krtGrid->addWidget(K_[size_t(i)], 1 + i / 3, i % 3);
    krtGrid->addWidget(R_[size_t(i)], 5 + i / 3, i % 3);
  }
  for (int i : {3, 6, 7, 8}) K_[size_t(i)]->setEnabled(false);  // 0 0 1 below the diagonal
  for (int i = 0; i < 3; ++i) {
    t_[size_t(i)] = number(krt, 1e9, 4);
    krtGrid->addWidget(t_[size_t(i)], 5 + i, 3);
  }
  auto* krtNote =
      new QLabel(tr("x = K (R X + t), the photogrammetry convention; R must be a rotation."), krt);
  krtNote->setWordWrap(true);
  krtGrid->addWidget(krtNote, 8, 0, 1, 4);
  tabs_->addTab(krt, tr("K R t"));
  cameraLayout->addWidget(tabs_);
  auto* apply = new QPushButton(tr("Apply These Numbers"), cameraBox);
  apply->setToolTip(tr("Give the view the camera above (its samples are captured again)"));
  cameraLayout->addWidget(apply, 0, Qt::AlignRight);
  layout->addWidget(cameraBox);

  // ---- Lining the image up ----
  auto* alignBox = new QGroupBox(tr("Line the image up with the model"), this);
  auto* alignForm = new QFormLayout(alignBox);
  alignForm->setFieldGrowthPolicy(QFormLayout::FieldsStayAtSizeHint);
  offsetX_ = number(alignBox, 1e5, 1, tr("Move the image right (negative: left), in pixels"));
  offsetY_ = number(alignBox, 1e5, 1, tr("Move the image down (negative: up), in pixels"));
  auto* offsetRow = new QWidget(alignBox);
  auto* offsetLayout = new QHBoxLayout(offsetRow);
  offsetLayout->setContentsMargins(0, 0, 0, 0);
  offsetLayout->addWidget(offsetX_);
  offsetLayout->addWidget(offsetY_);
  alignForm->addRow(tr("Move (x, y pixels):"), offsetRow);
  scale_ = number(alignBox, 1000, 2, tr("Scale the image about its centre"));
  scale_->setRange(1, 1000);
  scale_->setValue(100);
  scale_->setSuffix(tr(" %"));
  alignForm->addRow(tr("Scale:"), scale_);
  rotation_ = number(alignBox, 180, 2, tr("Turn the image about its centre, counter-clockwise"));
  rotation_->setSuffix(tr("\u00b0"));
  alignForm->addRow(tr("Turn:"), rotation_);
  opacity_ = new QSlider(Qt::Horizontal, alignBox);
  opacity_->setFixedWidth(212);
  opacity_->setRange(0, 100);
  opacity_->setToolTip(tr("How strongly the image shows over the model while this is open"));
  alignForm->addRow(tr("Image over the model:"), opacity_);
  offsetX_->setObjectName("offsetX");
  offsetY_->setObjectName("offsetY");
  scale_->setObjectName("scale");
  rotation_->setObjectName("rotation");
  opacity_->setObjectName("imageOpacity");
  auto* solveFromPoints = new QPushButton(tr("Solve From Points\u2026"), alignBox);
  solveFromPoints->setObjectName("solveFromPoints");
  solveFromPoints->setToolTip(
      tr("For a photograph: pick four or more features on the model and on the image, and solve "
         "the camera that lines them up"));
  alignForm->addRow(tr("Or:"), solveFromPoints);
  connect(solveFromPoints, &QPushButton::clicked, this, &CameraDialog::solveFromPoints);
  auto* alignNote = new QLabel(tr("The image stays as it was drawn: the camera changes so that "
                                  "the model lies under the image where you put it."),
                               alignBox);
  alignNote->setWordWrap(true);
  alignForm->addRow(alignNote);
  const bool hasImage = v.image.has_value();
  alignBox->setEnabled(hasImage && !original_.orthographic());
  if (!hasImage) alignBox->setTitle(tr("Line the image up with the model (the view has no image)"));
  layout->addWidget(alignBox);

  problem_ = new QLabel(this);
  problem_->setObjectName("cameraProblem");
  problem_->setWordWrap(true);
  problem_->setStyleSheet("color: #d9534f");
  problem_->hide();
  layout->addWidget(problem_);

  auto* buttons = new QDialogButtonBox(QDialogButtonBox::Ok | QDialogButtonBox::Cancel, this);
  buttons->button(QDialogButtonBox::Ok)->setToolTip(tr("Keep the camera"));
  buttons->button(QDialogButtonBox::Cancel)->setToolTip(tr("Give the view its camera back"));
  layout->addWidget(buttons);
  connect(buttons, &QDialogButtonBox::accepted, this, &QDialog::accept);
  connect(buttons, &QDialogButtonBox::rejected, this, &QDialog::reject);
  connect(apply, &QPushButton::clicked, this, &CameraDialog::applyFields);
  for (QDoubleSpinBox* box : {offsetX_, offsetY_, scale_, rotation_})
    connect(box, &QDoubleSpinBox::valueChanged, this, &CameraDialog::alignmentChanged);
  connect(opacity_, &QSlider::valueChanged, this,
          [this](int value) { viewport_.setImageOverlayOpacity(value / 100.0); });

  if (original_.orthographic()) {
    tabs_->setEnabled(false);
    apply->setEnabled(false);
    showProblem(tr("An orthographic camera is edited as JSON: aspect set PROJECT --view %1 "
                   "--camera C.json")
                    .arg(QString::fromStdString(view_)));
  }
  fillFrom(original_);
  opacity_->setValue(hasImage ? std::max(50, int(std::lround(overlayAtOpen_ * 100))) : 0);
}

CameraDialog::~CameraDialog() = default;

void CameraDialog::fillFrom(const camera::Camera& c) {
  filling_ = true;
  const Vec3 eye = c.position(), forward = c.forward();
  const Mat3& R = c.cameraFromWorldRotation();
  const Vec3 up = -R.row(1).transpose();  // image rows run down
  // Aim at the point of the optical axis nearest the model's centre.
  const Vec3 centre = viewport_.bounds().center();
  const double distance = std::max((centre - eye).dot(forward), 1e-3);
  const Vec3 target = eye + distance * forward;
  for (int i = 0; i < 3; ++i) {
    eye_[size_t(i)]->setValue(eye[i]);
    target_[size_t(i)]->setValue(target[i]);
    up_[size_t(i)]->setValue(up[i]);
    t_[size_t(i)]->setValue(c.cameraFromWorldTranslation()[i]);
  }
  fov_->setValue(2.0 * std::atan(0.5 * c.height() / c.K()(1, 1)) * 180.0 / std::numbers::pi);
  for (int i = 0; i < 9; ++i) {
    K_[size_t(i)]->setValue(c.K()(i / 3, i % 3));
    R_[size_t(i)]->setValue(R(i / 3, i % 3));
  }
  filling_ = false;
}

Expected<camera::Camera> CameraDialog::fieldsCamera() const {
  auto vec = [](const std::array<QDoubleSpinBox*, 3>& b) {
    return Vec3(b[0]->value(), b[1]->value(), b[2]->value());
  };
  if (tabs_->currentIndex() == 0)
    return camera::Camera::lookAt(vec(eye_), vec(target_), vec(up_), fov_->value(),
                                  original_.width(), original_.height());
  Mat3 K, R;
  for (int i = 0; i < 9; ++i) {
    K(i / 3, i % 3) = K_[size_t(i)]->value();
    R(i / 3, i % 3) = R_[size_t(i)]->value();
  }
  return camera::Camera::fromKRt(K, R, vec(t_), original_.width(), original_.height());
}

void CameraDialog::applyFields() {
  auto camera = fieldsCamera();
  if (!camera) return showProblem(QString::fromStdString(camera.error().message));
  startAlignmentFrom(*camera);
}

void CameraDialog::startAlignmentFrom(const camera::Camera& camera) {
  base_ = camera;
  filling_ = true;
  offsetX_->setValue(0);
  offsetY_->setValue(0);
  scale_->setValue(100);
  rotation_->setValue(0);
  filling_ = false;
  setCamera(base_);
}

void CameraDialog::alignmentChanged() {
  if (filling_) return;
  camera::ImageAlignment alignment;
  alignment.offset = Vec2(offsetX_->value(), offsetY_->value());
  alignment.scale = scale_->value() / 100.0;
  alignment.rotationDegrees = rotation_->value();
  auto camera = camera::aligned(base_, alignment);
  if (!camera) return showProblem(QString::fromStdString(camera.error().message));
  setCamera(*camera);
}

void CameraDialog::solveFromPoints() {
  const project::View* v = document_.project().findView(view_);
  if (!v || !v->image) return;
  auto image = io::readImage(*v->image);
  if (!image) return showProblem(QString::fromStdString(image.error().message));
  PointPairsDialog pairs(*document_.workspace().scene, v->camera, viewport_.viewPicture(),
                         displayImage(*image), this);
  if (pairs.exec() != QDialog::Accepted || !pairs.solved()) return;
  startAlignmentFrom(pairs.solved()->camera);
}

void CameraDialog::setCamera(const camera::Camera& camera) {
  const Status s = document_.setViewCamera(
      view_, camera, tr("Camera of \u201c%1\u201d").arg(QString::fromStdString(view_)), mergeKey_);
  if (!s.ok()) return showProblem(QString::fromStdString(s.error().message));
  problem_->hide();
  fillFrom(camera);
}

void CameraDialog::showProblem(const QString& problem) {
  problem_->setText(problem);
  problem_->show();
}

void CameraDialog::done(int result) {
  // Cancel: this dialog's changes are one merged step on top of the stack; take it back.
  if (result == QDialog::Rejected)
    while (document_.undoStack().index() > undoIndexAtOpen_) document_.undoStack().undo();
  viewport_.setImageOverlayOpacity(overlayAtOpen_);
  QDialog::done(result);
}

}  // namespace aspect::editor
