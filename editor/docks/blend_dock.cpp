#include "docks/blend_dock.h"

#include <QCheckBox>
#include <QComboBox>
#include <QFormLayout>
#include <QHBoxLayout>
#include <QLabel>
#include <QSlider>

#include <algorithm>
#include <iterator>
#include <set>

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
  setWidget(body);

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
  });
  showSettings();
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
