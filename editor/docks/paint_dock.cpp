#include "docks/paint_dock.h"

#include <QButtonGroup>
#include <QCheckBox>
#include <QColorDialog>
#include <QFormLayout>
#include <QHBoxLayout>
#include <QIcon>
#include <QLabel>
#include <QPushButton>
#include <QSettings>
#include <QSlider>
#include <QToolButton>
#include <QVBoxLayout>

#include "aspect/io/image_io.h"

namespace aspect::editor {
namespace {

QSlider* slider(int min, int max, int value, const QString& tip, QWidget* parent) {
  auto* s = new QSlider(Qt::Horizontal, parent);
  s->setRange(min, max);
  s->setValue(value);
  s->setToolTip(tip);
  return s;
}

}  // namespace

PaintDock::PaintDock(ProjectDocument& document, QWidget* parent)
    : QDockWidget(tr("Paint"), parent), document_(document) {
  setObjectName("paintDock");
  QSettings settings;
  auto* body = new QWidget(this);
  auto* layout = new QVBoxLayout(body);
  layout->setContentsMargins(8, 8, 8, 8);

  auto* toolRow = new QHBoxLayout;
  tools_ = new QButtonGroup(this);
  const struct {
    Tool tool;
    const char* text;
    const char* icon;
    const char* tip;
  } tools[] = {
      {Tool::Navigate, "Navigate", "navigate", "Orbit, pan and zoom with the left button too (N)"},
      {Tool::Brush, "Brush", "brush", "Paint on the view you look through (B)"},
      {Tool::Eraser, "Eraser", "eraser", "Erase that view's paint (E)"},
      {Tool::Eyedropper, "Pick", "eyedropper", "Pick the brush colour from the picture (I)"},
  };
  for (const auto& t : tools) {
    auto* b = new QToolButton(body);
    b->setText(tr(t.text));
    b->setIcon(QIcon(QString(":/icons/%1.svg").arg(t.icon)));
    b->setToolButtonStyle(Qt::ToolButtonTextBesideIcon);
    b->setToolTip(tr(t.tip));
    b->setCheckable(true);
    tools_->addButton(b, int(t.tool));
    toolRow->addWidget(b);
  }
  tools_->button(int(Tool::Navigate))->setChecked(true);
  toolRow->addStretch();
  layout->addLayout(toolRow);

  auto* form = new QFormLayout;
  colour_ = settings.value("brush/colour", QColor(200, 40, 40)).value<QColor>();
  colourButton_ = new QPushButton(body);
  colourButton_->setToolTip(tr("The brush's colour"));
  form->addRow(tr("Colour"), colourButton_);
  auto row = [&](const QString& name, QSlider* s, QLabel*& value) {
    auto* h = new QHBoxLayout;
    value = new QLabel(body);
    value->setMinimumWidth(40);
    h->addWidget(s);
    h->addWidget(value);
    form->addRow(name, h);
  };
  radius_ = slider(1, 200, settings.value("brush/radius", 12).toInt(),
                   tr("The brush's radius in the view's pixels"), body);
  hardness_ = slider(0, 100, settings.value("brush/hardness", 70).toInt(),
                     tr("How much of the radius is painted fully before the edge fades"), body);
  opacity_ = slider(1, 100, settings.value("brush/opacity", 100).toInt(),
                    tr("How opaque one stroke is; strokes over strokes build up"), body);
  row(tr("Size"), radius_, radiusValue_);
  row(tr("Hardness"), hardness_, hardnessValue_);
  row(tr("Opacity"), opacity_, opacityValue_);
  layout->addLayout(form);

  viewLabel_ = new QLabel(body);
  viewLabel_->setWordWrap(true);
  layout->addWidget(viewLabel_);
  showImage_ = new QCheckBox(tr("Image in the samples"), body);
  showImage_->setToolTip(tr("Whether the view's imported image takes part in its samples"));
  showPaint_ = new QCheckBox(tr("Paint in the samples"), body);
  showPaint_->setToolTip(tr("Whether the view's paint takes part in its samples"));
  clear_ = new QPushButton(tr("Clear Paint"), body);
  clear_->setToolTip(tr("Remove all of the view's paint (undo brings it back)"));
  layout->addWidget(showImage_);
  layout->addWidget(showPaint_);
  layout->addWidget(clear_, 0, Qt::AlignLeft);
  layout->addStretch();
  setWidget(body);

  connect(tools_, &QButtonGroup::idClicked, this, [this](int id) {
    tool_ = Tool(id);
    Q_EMIT toolChanged(tool_);
  });
  connect(colourButton_, &QPushButton::clicked, this, [this] {
    const QColor chosen = QColorDialog::getColor(colour_, this, tr("Brush Colour"));
    if (chosen.isValid()) setColour(chosen);
  });
  for (QSlider* s : {radius_, hardness_, opacity_})
    connect(s, &QSlider::valueChanged, this, &PaintDock::emitBrush);
  auto report = [this](const Status& s) {
    if (!s.ok()) Q_EMIT errorOccurred(QString::fromStdString(s.error().message));
  };
  connect(showImage_, &QCheckBox::toggled, this, [this, report](bool on) {
    if (!showing_ && !view_.empty()) report(document_.setLayerVisible(view_, false, on));
  });
  connect(showPaint_, &QCheckBox::toggled, this, [this, report](bool on) {
    if (!showing_ && !view_.empty()) report(document_.setLayerVisible(view_, true, on));
  });
  connect(clear_, &QPushButton::clicked, this, [this, report] {
    if (!view_.empty()) report(document_.clearPaint(view_));
  });
  connect(&document_, &ProjectDocument::changed, this, [this](const ChangeEvent& e) {
    if (e.kind == ChangeEvent::Kind::ViewRenamed && e.previousName == view_) view_ = e.view;
    if (e.kind == ChangeEvent::Kind::ViewRemoved && e.view == view_) view_.clear();
    showLayers();
  });
  setColour(colour_);
  showLayers();
}

paint::Brush PaintDock::brush() const {
  paint::Brush b;
  b.colour =
      Vec3(io::srgbToLinear(float(colour_.redF())), io::srgbToLinear(float(colour_.greenF())),
           io::srgbToLinear(float(colour_.blueF())));
  b.radius = radius_->value();
  b.hardness = hardness_->value() / 100.0;
  b.opacity = opacity_->value() / 100.0;
  b.eraser = tool_ == Tool::Eraser;
  return b;
}

void PaintDock::setTool(Tool tool) {
  tool_ = tool;
  tools_->button(int(tool))->setChecked(true);
  Q_EMIT toolChanged(tool);
}

void PaintDock::setColour(const QColor& colour) {
  colour_ = colour;
  colourButton_->setText(colour.name());
  colourButton_->setStyleSheet(
      QString("QPushButton { background: %1; color: %2; }")
          .arg(colour.name(), colour.lightnessF() > 0.55 ? "black" : "white"));
  emitBrush();
}

void PaintDock::emitBrush() {
  radiusValue_->setText(tr("%1 px").arg(radius_->value()));
  hardnessValue_->setText(tr("%1%").arg(hardness_->value()));
  opacityValue_->setText(tr("%1%").arg(opacity_->value()));
  QSettings settings;
  settings.setValue("brush/colour", colour_);
  settings.setValue("brush/radius", radius_->value());
  settings.setValue("brush/hardness", hardness_->value());
  settings.setValue("brush/opacity", opacity_->value());
  Q_EMIT brushChanged(brush());
}

void PaintDock::setView(const std::string& view) {
  view_ = view;
  showLayers();
}

void PaintDock::showLayers() {
  showing_ = true;
  const project::View* v = view_.empty() ? nullptr : document_.project().findView(view_);
  viewLabel_->setText(v ? tr("Layers of view %1:").arg(QString::fromStdString(v->name))
                        : tr("Select a view to see its layers."));
  showImage_->setEnabled(v && v->image);
  showImage_->setChecked(v && v->image && v->imageVisible);
  showPaint_->setEnabled(v && v->paint);
  showPaint_->setChecked(v && v->paint && v->paintVisible);
  clear_->setEnabled(v && v->paint);
  showing_ = false;
}

}  // namespace aspect::editor
