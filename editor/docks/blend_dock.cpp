#include "docks/blend_dock.h"

#include <QCheckBox>
#include <QComboBox>
#include <QFormLayout>
#include <QHBoxLayout>
#include <QLabel>
#include <QSignalBlocker>
#include <QSlider>

#include <algorithm>
#include <iterator>
#include <set>

#include "docks/direction_sphere.h"

namespace aspect::editor {
namespace {

// Icosahedral bin counts offered (the project may hold another; it is then listed too).
constexpr int kBinChoices[] = {200, 800, 3200, 12800};

}  // namespace

BlendDock::BlendDock(ProjectDocument& document, QWidget* parent)
    : QDockWidget(tr("Blend"), parent), document_(document) {
  setObjectName("blendDock");
  auto* body = new QWidget(this);
  auto* form = new QFormLayout(body);
  form->setContentsMargins(8, 8, 8, 8);

  auto* samplesRow = new QHBoxLayout;
  samples_ = new QSlider(Qt::Horizontal, body);
  samples_->setRange(1, 8);
  samples_->setPageStep(1);
  samples_->setTickPosition(QSlider::TicksBelow);
  samples_->setTickInterval(1);
  samples_->setToolTip(
      tr("Samples blended per direction: 1 switches crisply from one view to the "
         "next, 4 to 6 blend neighbouring views softly"));
  samplesValue_ = new QLabel(body);
  samplesValue_->setMinimumWidth(16);
  samplesRow->addWidget(samples_);
  samplesRow->addWidget(samplesValue_);
  form->addRow(tr("Samples per direction"), samplesRow);

  bins_ = new QComboBox(body);
  bins_->setToolTip(
      tr("Direction bins the samples are sorted into (the report's icosahedral "
         "bins): more keeps nearby views apart, fewer blends them sooner"));
  form->addRow(tr("Direction bins"), bins_);

  yiq_ = new QCheckBox(tr("Blend intensity and colour apart (YIQ)"), body);
  yiq_->setToolTip(
      tr("Intensity from the samples facing the right way, colour from the samples "
         "nearest on the surface"));
  form->addRow(yiq_);

  // The scrubber: from one view's camera to another's.
  from_ = new QComboBox(body);
  to_ = new QComboBox(body);
  from_->setToolTip(tr("The view the scrubber starts from"));
  to_->setToolTip(tr("The view the scrubber ends at"));
  auto* views = new QHBoxLayout;
  views->addWidget(from_, 1);
  views->addWidget(new QLabel(tr("to"), body));
  views->addWidget(to_, 1);
  form->addRow(tr("Between views"), views);
  between_ = new QSlider(Qt::Horizontal, body);
  between_->setRange(0, 100);
  between_->setToolTip(
      tr("Moves the camera from the first view to the second: watch the drawings hand over"));
  form->addRow(QString(), between_);
  sphere_ = new DirectionSphere(body);
  form->addRow(tr("Directions"), sphere_);
  setWidget(body);

  auto scrub = [this] {
    if (from_->currentIndex() < 0 || to_->currentIndex() < 0) return;
    Q_EMIT betweenViewsRequested(from_->currentText().toStdString(),
                                 to_->currentText().toStdString(), between_->value() / 100.0);
  };
  connect(between_, &QSlider::valueChanged, this, scrub);
  connect(between_, &QSlider::sliderPressed, this, [this] { Q_EMIT scrubbing(true); });
  connect(between_, &QSlider::sliderReleased, this, [this, scrub] {
    Q_EMIT scrubbing(false);
    scrub();
  });

  connect(samples_, &QSlider::valueChanged, this, [this](int k) {
    samplesValue_->setText(QString::number(k));
    if (showing_) return;
    project::Settings s = document_.project().settings();
    s.samplesPerDirection = k;
    apply(s);
  });
  connect(yiq_, &QCheckBox::toggled, this, [this](bool on) {
    if (showing_) return;
    project::Settings s = document_.project().settings();
    s.yiq = on;
    apply(s);
  });
  connect(bins_, &QComboBox::activated, this, [this](int index) {
    project::Settings s = document_.project().settings();
    s.directionBinTarget = bins_->itemData(index).toInt();
    apply(s);
  });
  connect(&document_, &ProjectDocument::changed, this, [this](const ChangeEvent& e) {
    if (e.kind == ChangeEvent::Kind::Settings) showSettings();
    if (e.kind == ChangeEvent::Kind::Settings || e.kind == ChangeEvent::Kind::ViewSamples ||
        e.kind == ChangeEvent::Kind::ViewAdded || e.kind == ChangeEvent::Kind::ViewRemoved)
      showDirections();
    if (e.kind == ChangeEvent::Kind::ViewAdded || e.kind == ChangeEvent::Kind::ViewRemoved ||
        e.kind == ChangeEvent::Kind::ViewRenamed || e.kind == ChangeEvent::Kind::ViewMoved)
      listViews();
  });
  showSettings();
  listViews();
  showDirections();
}

void BlendDock::showDirections() {
  const samples::SampleStore& store = document_.store();
  std::vector<Vec3> centres(size_t(store.bins().count()));
  for (int b = 0; b < store.bins().count(); ++b) centres[size_t(b)] = store.bins().centre(b);
  sphere_->setDirections(std::move(centres), samples::directionStates(store));
}

void BlendDock::listViews() {
  // Keep the choices by name where they survive; otherwise the first two views.
  const QString from = from_->currentText(), to = to_->currentText();
  const QSignalBlocker blockFrom(from_), blockTo(to_);
  from_->clear();
  to_->clear();
  for (const project::View& v : document_.project().views()) {
    from_->addItem(QString::fromStdString(v.name));
    to_->addItem(QString::fromStdString(v.name));
  }
  from_->setCurrentIndex(std::max(0, from_->findText(from)));
  const int toIndex = to_->findText(to);
  to_->setCurrentIndex(toIndex >= 0 ? toIndex : std::min(1, to_->count() - 1));
  between_->setEnabled(to_->count() >= 2);
}

void BlendDock::apply(const project::Settings& settings) {
  const Status s = document_.setSettings(settings);
  if (!s.ok()) {
    Q_EMIT errorOccurred(QString::fromStdString(s.error().message));
    showSettings();
  }
}

void BlendDock::showSettings() {
  showing_ = true;
  const project::Settings& s = document_.project().settings();
  samples_->setValue(std::clamp(s.samplesPerDirection, 1, 8));
  samplesValue_->setText(QString::number(s.samplesPerDirection));
  yiq_->setChecked(s.yiq);
  bins_->clear();
  std::set<int> choices(std::begin(kBinChoices), std::end(kBinChoices));
  choices.insert(s.directionBinTarget);
  for (int n : choices) bins_->addItem(QString::number(n), n);
  bins_->setCurrentIndex(bins_->findData(s.directionBinTarget));
  showing_ = false;
}

}  // namespace aspect::editor
