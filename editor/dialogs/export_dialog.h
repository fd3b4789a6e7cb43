#pragma once
// File → Export Asset: where the glTF asset goes and how its atlas pages are stored, as images
// or as a wavelet (asset/gltf_export.h; `aspect export` takes the same choices).

#include <QDialog>

#include <filesystem>

#include "aspect/asset/gltf_export.h"

class QComboBox;
class QDoubleSpinBox;
class QLineEdit;
class QPushButton;
class QSpinBox;

namespace aspect::editor {

class ExportDialog : public QDialog {
  Q_OBJECT

 public:
  // `suggested`: the path offered (the project's name beside it, as .glb).
  ExportDialog(const std::filesystem::path& suggested, QWidget* parent = nullptr);

  std::filesystem::path path() const;
  asset::ExportOptions options() const;

 private:
  void update();

  QLineEdit* path_ = nullptr;
  QComboBox* format_ = nullptr;
  QSpinBox* quality_ = nullptr;
  QDoubleSpinBox* step_ = nullptr;
  QPushButton* export_ = nullptr;
};

}  // namespace aspect::editor
