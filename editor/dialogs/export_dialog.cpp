#include "dialogs/export_dialog.h"

#include <QComboBox>
#include <QDialogButtonBox>
#include <QDoubleSpinBox>
#include <QFileDialog>
#include <QFormLayout>
#include <QHBoxLayout>
#include <QLabel>
#include <QLineEdit>
#include <QPushButton>
#include <QSpinBox>

namespace aspect::editor {
namespace {

// The choices of the "Atlas pages" box.
enum class PagesAs { Jpeg, Png, SmoothWavelet, HaarWavelet };

}  // namespace

ExportDialog::ExportDialog(const std::filesystem::path& suggested, QWidget* parent)
    : QDialog(parent) {
  setWindowTitle(tr("Export Asset"));
  auto* form = new QFormLayout;
  path_ = new QLineEdit(QString::fromStdString(suggested.string()), this);
  path_->setMinimumWidth(360);
  auto* browse = new QPushButton(tr("Browse\u2026"), this);
  connect(browse, &QPushButton::clicked, this, [this] {
    const QString chosen =
        QFileDialog::getSaveFileName(this, tr("Export Asset"), path_->text(),
                                     tr("glTF binary (*.glb);;glTF with its data inline (*.gltf)"));
    if (!chosen.isEmpty()) path_->setText(chosen);
  });
  auto* row = new QHBoxLayout;
  row->addWidget(path_, 1);
  row->addWidget(browse);
  form->addRow(tr("File:"), row);

  format_ = new QComboBox(this);
  format_->addItem(tr("JPEG (small)"), int(PagesAs::Jpeg));
  format_->addItem(tr("PNG (lossless, 8-bit)"), int(PagesAs::Png));
  format_->addItem(tr("Smooth wavelet (smallest at a coarse step)"), int(PagesAs::SmoothWavelet));
  format_->addItem(tr("Haar wavelet (the report's; blocky at a coarse step)"),
                   int(PagesAs::HaarWavelet));
  form->addRow(tr("Atlas pages:"), format_);
  quality_ = new QSpinBox(this);
  quality_->setRange(1, 100);
  quality_->setValue(90);
  form->addRow(tr("JPEG quality:"), quality_);
  step_ = new QDoubleSpinBox(this);
  step_->setDecimals(3);
  step_->setRange(0.001, 1.0);
  step_->setSingleStep(0.008);
  step_->setValue(compress::WaveletOptions{}.step);
  step_->setToolTip(
      tr("The quantizer step in sRGB units: coefficients under it are dropped. "
         "Larger is smaller and blurrier (0.064 halves the fish's pages)."));
  form->addRow(tr("Wavelet step:"), step_);
  auto* note = new QLabel(
      tr("A glTF 2.0 asset: the surface with a view-independent base colour that any glTF "
         "viewer shows, and the view-dependent image representation (its pages as images or as "
         "a wavelet) with the shader that draws it."),
      this);
  note->setWordWrap(true);
  form->addRow(note);

  auto* buttons = new QDialogButtonBox(QDialogButtonBox::Cancel, this);
  export_ = buttons->addButton(tr("Export"), QDialogButtonBox::AcceptRole);
  connect(buttons, &QDialogButtonBox::accepted, this, &QDialog::accept);
  connect(buttons, &QDialogButtonBox::rejected, this, &QDialog::reject);
  connect(format_, &QComboBox::currentIndexChanged, this, &ExportDialog::update);
  connect(path_, &QLineEdit::textChanged, this, &ExportDialog::update);
  auto* layout = new QVBoxLayout(this);
  layout->addLayout(form);
  layout->addWidget(buttons);
  update();
}

void ExportDialog::update() {
  const auto pagesAs = PagesAs(format_->currentData().toInt());
  quality_->setEnabled(pagesAs == PagesAs::Jpeg);
  step_->setEnabled(pagesAs == PagesAs::SmoothWavelet || pagesAs == PagesAs::HaarWavelet);
  const QString suffix = QFileInfo(path_->text()).suffix().toLower();
  export_->setEnabled(suffix == "glb" || suffix == "gltf");
  export_->setToolTip(export_->isEnabled() ? QString() : tr("The file must end in .glb or .gltf"));
}

std::filesystem::path ExportDialog::path() const {
  return std::filesystem::path(path_->text().toStdString());
}

asset::ExportOptions ExportDialog::options() const {
  asset::ExportOptions options;
  const auto pagesAs = PagesAs(format_->currentData().toInt());
  options.format = pagesAs == PagesAs::Png ? asset::PageFormat::Png : asset::PageFormat::Jpeg;
  options.quality = quality_->value();
  if (pagesAs == PagesAs::SmoothWavelet || pagesAs == PagesAs::HaarWavelet) {
    options.representation = asset::AssetRepresentation::Wavelet;
    options.wavelet.wavelet =
        pagesAs == PagesAs::HaarWavelet ? compress::Wavelet::Haar : compress::Wavelet::Cdf53;
    options.wavelet.step = step_->value();
  }
  return options;
}

}  // namespace aspect::editor
