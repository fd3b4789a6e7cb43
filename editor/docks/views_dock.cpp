#include "docks/views_dock.h"

#include <QHBoxLayout>
#include <QIcon>
#include <QImage>
#include <QListWidget>
#include <QMenu>
#include <QPainter>
#include <QTimer>
#include <QToolButton>
#include <QVBoxLayout>

#include <algorithm>
#include <cmath>

#include "aspect/camera/preset_views.h"
#include "aspect/io/image_io.h"

namespace aspect::editor {
namespace {

constexpr int kThumbWidth = 96, kThumbHeight = 72;
constexpr int kNameRole = Qt::UserRole;

// An sRGB thumbnail of a linear image, on a dark background where it is transparent.
QImage thumbnailOf(const io::ImageRGBA& image) {
  const double scale =
      std::min(double(kThumbWidth) / image.width, double(kThumbHeight) / image.height);
  const int w = std::max(1, int(image.width * scale)), h = std::max(1, int(image.height * scale));
  QImage thumb(kThumbWidth, kThumbHeight, QImage::Format_RGB32);
  thumb.fill(QColor(40, 42, 46));
  const int ox = (kThumbWidth - w) / 2, oy = (kThumbHeight - h) / 2;
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      // A box filter over the source pixels this thumbnail pixel covers.
      const int x0 = int(x / scale), x1 = std::max(x0 + 1, int((x + 1) / scale));
      const int y0 = int(y / scale), y1 = std::max(y0 + 1, int((y + 1) / scale));
      float sum[4] = {0, 0, 0, 0};
      int n = 0;
      for (int sy = y0; sy < std::min(y1, image.height); ++sy)
        for (int sx = x0; sx < std::min(x1, image.width); ++sx, ++n) {
          const float* p = image.at(sx, sy);
          for (int c = 0; c < 4; ++c) sum[c] += p[c];
        }
      if (n == 0) continue;
      const float a = std::clamp(sum[3] / n, 0.0f, 1.0f);
      int rgb[3];
      for (int c = 0; c < 3; ++c) {
        const float linear = std::clamp(sum[c] / n, 0.0f, 1.0f);
        const float back = io::srgbToLinear(c == 2 ? 46.0f / 255 : 41.0f / 255);
        rgb[c] = int(std::lround(255.0f * io::linearToSrgb(a * linear + (1 - a) * back)));
      }
      thumb.setPixel(ox + x, oy + y, qRgb(rgb[0], rgb[1], rgb[2]));
    }
  return thumb;
}

QImage cameraOnlyThumbnail() {
  QImage thumb(kThumbWidth, kThumbHeight, QImage::Format_RGB32);
  thumb.fill(QColor(40, 42, 46));
  QPainter painter(&thumb);
  painter.setPen(QColor(150, 150, 150));
  painter.drawText(thumb.rect(), Qt::AlignCenter, QObject::tr("no image"));
  return thumb;
}

}  // namespace

ViewsDock::ViewsDock(ProjectDocument& document, QWidget* parent)
    : QDockWidget(tr("Views"), parent), document_(document) {
  setObjectName("viewsDock");
  auto* body = new QWidget(this);
  auto* layout = new QVBoxLayout(body);
  layout->setContentsMargins(4, 4, 4, 4);
  list_ = new QListWidget(body);
  list_->setIconSize(QSize(kThumbWidth, kThumbHeight));
  list_->setSpacing(2);
  list_->setEditTriggers(QAbstractItemView::EditKeyPressed | QAbstractItemView::SelectedClicked);
  list_->setToolTip(
      tr("Double-click a view to look through its camera; the check box shows or "
         "hides its samples in the blend; F2 renames it"));
  layout->addWidget(list_);

  auto* buttons = new QHBoxLayout;
  auto button = [&](const QString& text, const char* icon, const QString& tip) {
    auto* b = new QToolButton(body);
    b->setText(text);
    b->setIcon(QIcon(QString(":/icons/%1.svg").arg(icon)));
    b->setToolButtonStyle(Qt::ToolButtonTextBesideIcon);
    b->setToolTip(tip);
    buttons->addWidget(b);
    return b;
  };
  add_ = button(tr("Add"), "add",
                tr("Add a view from the viewport's camera; the arrow offers the "
                   "report's nine views of the fish, framed on this model"));
  add_->setPopupMode(QToolButton::MenuButtonPopup);
  auto* presets = new QMenu(add_);
  presets->addAction(tr("From the Viewport…"), this, [this] { Q_EMIT addViewRequested(); });
  presets->addSeparator();
  auto addPresets = [this](std::vector<std::string> names) {
    const Status s = document_.addPresetViews(names, camera::kPresetWidth, camera::kPresetHeight);
    if (!s.ok()) Q_EMIT errorOccurred(QString::fromStdString(s.error().message));
  };
  presets->addAction(tr("The Nine Fish Views"), this, [addPresets] { addPresets({}); })
      ->setToolTip(tr("Top, front, back, both sides, and both sides tilted up and down"));
  for (const std::string& name : camera::presetViewNames())
    presets->addAction(QString::fromStdString(name), this,
                       [addPresets, name] { addPresets({name}); });
  add_->setMenu(presets);
  camera_ = button(tr("Camera…"), "camera",
                   tr("Edit the selected view's camera: look-at, field of view or K R t, and "
                      "align its image"));
  import_ = button(tr("Import\u2026"), "import",
                   tr("Import a drawing or photograph into the selected view"));
  up_ = button(tr("Up"), "up", tr("Move the selected view up"));
  down_ = button(tr("Down"), "down", tr("Move the selected view down"));
  // The arrows say it themselves (and their tooltips); the row fits a narrow dock.
  for (QToolButton* arrow : {up_, down_}) arrow->setToolButtonStyle(Qt::ToolButtonIconOnly);
  remove_ = button(tr("Delete"), "delete", tr("Delete the selected view (undo brings it back)"));
  buttons->addStretch();
  layout->addLayout(buttons);
  setWidget(body);

  connect(add_, &QToolButton::clicked, this, [this] { Q_EMIT addViewRequested(); });
  connect(camera_, &QToolButton::clicked, this, [this] {
    if (!selectedView().empty()) Q_EMIT editCameraRequested(selectedView());
  });
  connect(import_, &QToolButton::clicked, this, [this] {
    if (!selectedView().empty()) Q_EMIT importImageRequested(selectedView());
  });
  auto report = [this](const Status& s) {
    if (!s.ok()) Q_EMIT errorOccurred(QString::fromStdString(s.error().message));
  };
  connect(remove_, &QToolButton::clicked, this, [this, report] {
    if (!selectedView().empty()) report(document_.removeView(selectedView()));
  });
  auto move = [this, report](int by) {
    const std::string name = selectedView();
    const auto index = document_.project().indexOf(name);
    if (!index || (by < 0 && *index == 0)) return;
    report(document_.moveView(name, size_t(int(*index) + by)));
    select(name);
  };
  connect(up_, &QToolButton::clicked, this, [move] { move(-1); });
  connect(down_, &QToolButton::clicked, this, [move] { move(1); });
  connect(list_, &QListWidget::itemDoubleClicked, this, [this](QListWidgetItem* item) {
    Q_EMIT goToViewRequested(item->data(kNameRole).toString().toStdString());
  });
  connect(list_, &QListWidget::itemChanged, this, [this, report](QListWidgetItem* item) {
    if (rebuilding_) return;
    const std::string name = item->data(kNameRole).toString().toStdString();
    const project::View* view = document_.project().findView(name);
    if (!view) return;
    const std::string edited = item->text().trimmed().toStdString();
    if (edited != name) {
      const Status s = document_.renameView(name, edited);
      if (!s.ok()) {
        report(s);
        rebuild();
      }
      return;
    }
    const bool shown = item->checkState() == Qt::Checked;
    if (shown != (view->weight > 0.0f)) report(document_.setViewWeight(name, shown ? 1.0f : 0.0f));
  });
  connect(list_, &QListWidget::currentItemChanged, this, &ViewsDock::updateButtons);
  connect(&document_, &ProjectDocument::changed, this, [this](const ChangeEvent& e) {
    if (e.kind == ChangeEvent::Kind::Settings || e.kind == ChangeEvent::Kind::Saved ||
        e.kind == ChangeEvent::Kind::StrokeSamples)
      return;
    const std::string keep =
        e.kind == ChangeEvent::Kind::ViewAdded || e.kind == ChangeEvent::Kind::ViewRenamed
            ? e.view
            : selectedView();
    rebuild();
    select(keep);
  });
  rebuild();
  if (list_->count() > 0) list_->setCurrentRow(0);
}

std::string ViewsDock::selectedView() const {
  const QListWidgetItem* item = list_->currentItem();
  return item ? item->data(kNameRole).toString().toStdString() : std::string();
}

void ViewsDock::select(const std::string& name) {
  for (int i = 0; i < list_->count(); ++i)
    if (list_->item(i)->data(kNameRole).toString().toStdString() == name) {
      list_->setCurrentRow(i);
      // In sight, also when selected before the dock is laid out (at start).
      QTimer::singleShot(0, list_, [list = list_] {
        if (list->currentItem()) list->scrollToItem(list->currentItem());
      });
    }
  updateButtons();
}

QIcon ViewsDock::thumbnail(const project::View& view) {
  const std::string key = view.image ? view.image->string() : std::string();
  auto it = thumbnails_.find(key);
  if (it != thumbnails_.end()) return it->second;
  QImage thumb;
  if (view.image) {
    auto image = io::readImage(*view.image);
    thumb = image ? thumbnailOf(*image) : cameraOnlyThumbnail();
  } else {
    thumb = cameraOnlyThumbnail();
  }
  return thumbnails_[key] = QIcon(QPixmap::fromImage(thumb));
}

void ViewsDock::rebuild() {
  rebuilding_ = true;
  list_->clear();
  for (const project::View& v : document_.project().views()) {
    auto* item = new QListWidgetItem(thumbnail(v), QString::fromStdString(v.name), list_);
    item->setData(kNameRole, QString::fromStdString(v.name));
    item->setFlags(item->flags() | Qt::ItemIsEditable | Qt::ItemIsUserCheckable);
    item->setCheckState(v.weight > 0.0f ? Qt::Checked : Qt::Unchecked);
    item->setToolTip(
        v.image ? tr("%1: %2 samples from %3")
                      .arg(QString::fromStdString(v.name))
                      .arg(v.samples.size())
                      .arg(QString::fromStdString(v.image->filename().string()))
                : tr("%1: a camera without an image yet").arg(QString::fromStdString(v.name)));
  }
  rebuilding_ = false;
  updateButtons();
}

void ViewsDock::updateButtons() {
  const auto index = document_.project().indexOf(selectedView());
  import_->setEnabled(index.has_value());
  camera_->setEnabled(index.has_value());
  remove_->setEnabled(index.has_value());
  up_->setEnabled(index && *index > 0);
  down_->setEnabled(index && *index + 1 < document_.project().views().size());
}

}  // namespace aspect::editor
