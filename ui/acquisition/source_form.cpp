#include "ui/acquisition/source_form.h"

#include <QCheckBox>
#include <QComboBox>
#include <QDoubleSpinBox>
#include <QFileDialog>
#include <QFormLayout>
#include <QHBoxLayout>
#include <QLabel>
#include <QLineEdit>
#include <QSignalBlocker>
#include <QSpinBox>
#include <QToolButton>
#include <algorithm>

#include "core/lab/scenes.h"

namespace sp::ui {

SourceForm::SourceForm(QWidget* parent) : QGroupBox(tr("Scene"), parent) {
  auto* sf = new QFormLayout(this);
  form_ = sf;
  sf->setFieldGrowthPolicy(QFormLayout::AllNonFixedFieldsGrow);
  kind_combo_ = new QComboBox(this);
  kind_combo_->addItem(tr("Virtual lab scene"), int(SourceKind::kScene));
  kind_combo_->addItem(tr("Dense transport (.npy)"), int(SourceKind::kNpy));
  sf->addRow(tr("Source"), kind_combo_);
  scene_combo_ = new QComboBox(this);
  for (const core::SceneInfo& s : core::SceneCatalog()) {
    scene_combo_->addItem(QString::fromStdString(s.name), QString::fromStdString(s.name));
    scene_combo_->setItemData(scene_combo_->count() - 1, QString::fromStdString(s.description),
                              Qt::ToolTipRole);
  }
  scene_combo_->setCurrentIndex(
      std::max(0, scene_combo_->findData(QStringLiteral("groove-textured"))));
  sf->addRow(tr("Scene"), scene_combo_);
  auto* npy_row = new QHBoxLayout;
  npy_row_ = npy_row;
  npy_edit_ = new QLineEdit(this);
  npy_edit_->setPlaceholderText(tr("transport.npy (n x n or n x n x 3, n = W H)"));
  npy_browse_ = new QToolButton(this);
  npy_browse_->setText(tr("\u2026"));
  npy_row->addWidget(npy_edit_, 1);
  npy_row->addWidget(npy_browse_);
  sf->addRow(tr("File"), npy_row);
  npy_noise_ = new QDoubleSpinBox(this);
  npy_noise_->setDecimals(5);
  npy_noise_->setRange(0, 0.5);
  npy_noise_->setSingleStep(1e-4);
  npy_noise_->setValue(1e-3);
  npy_noise_->setToolTip(
      tr("Gaussian noise of the dense measurement, as a fraction of the brightest floodlit pixel"));
  sf->addRow(tr("Noise"), npy_noise_);
  npy_symmetrize_ = new QCheckBox(tr("Symmetrize (T + T\u1d40) / 2"), this);
  sf->addRow(QString(), npy_symmetrize_);
  auto* size_row = new QHBoxLayout;
  width_spin_ = new QSpinBox(this);
  width_spin_->setRange(1, 4096);
  width_spin_->setValue(64);
  height_spin_ = new QSpinBox(this);
  height_spin_->setRange(1, 4096);
  height_spin_->setValue(64);
  size_presets_ = new QComboBox(this);
  size_presets_->addItem(tr("Presets"), QString());
  for (const char* s : {"16x16", "32x32", "64x64", "96x96", "128x128", "310x350", "390x600"})
    size_presets_->addItem(QString::fromLatin1(s), QString::fromLatin1(s));
  size_presets_->setToolTip(
      tr("310x350: the paper's Fig. 2 scenes; 390x600: 3x3 views of 130x200 (Fig. 7)"));
  size_row->addWidget(width_spin_);
  size_row->addWidget(new QLabel(QStringLiteral("\u00d7"), this));
  size_row->addWidget(height_spin_);
  size_row->addWidget(size_presets_, 1);
  sf->addRow(tr("Rays"), size_row);
  channels_combo_ = new QComboBox(this);
  channels_combo_->addItem(tr("RGB"), 3);
  channels_combo_->addItem(tr("Grey"), 1);
  sf->addRow(tr("Channels"), channels_combo_);
  seed_spin_ = new QSpinBox(this);
  seed_spin_->setRange(0, 1 << 30);
  seed_spin_->setValue(1);
  seed_spin_->setToolTip(tr("Seed of the camera noise: the same seed gives the same captures"));
  sf->addRow(tr("Noise seed"), seed_spin_);
  status_ = new QLabel(this);
  status_->setWordWrap(true);
  status_->setStyleSheet(QStringLiteral("color: palette(mid);"));
  sf->addRow(status_);

  connect(npy_browse_, &QToolButton::clicked, this, &SourceForm::browseNpy);
  connect(size_presets_, &QComboBox::activated, this, [this](int i) {
    const QStringList wh = size_presets_->itemData(i).toString().split(QLatin1Char('x'));
    if (wh.size() == 2) {
      const QSignalBlocker b1(width_spin_), b2(height_spin_);
      width_spin_->setValue(wh[0].toInt());
      height_spin_->setValue(wh[1].toInt());
      emit changed();
    }
    size_presets_->setCurrentIndex(0);
  });
  connect(kind_combo_, &QComboBox::currentIndexChanged, this, &SourceForm::updateRows);
  for (QComboBox* c : {kind_combo_, scene_combo_, channels_combo_})
    connect(c, &QComboBox::currentIndexChanged, this, &SourceForm::changed);
  for (QSpinBox* s : {width_spin_, height_spin_, seed_spin_})
    connect(s, qOverload<int>(&QSpinBox::valueChanged), this, &SourceForm::changed);
  connect(npy_edit_, &QLineEdit::editingFinished, this, &SourceForm::changed);
  connect(npy_noise_, qOverload<double>(&QDoubleSpinBox::valueChanged), this, &SourceForm::changed);
  connect(npy_symmetrize_, &QCheckBox::toggled, this, &SourceForm::changed);
  updateRows();
}

SourceSpec SourceForm::spec() const {
  SourceSpec s;
  s.kind = static_cast<SourceKind>(kind_combo_->currentData().toInt());
  s.scene = scene_combo_->currentData().toString().toStdString();
  s.npy_path = npy_edit_->text().toStdString();
  s.width = width_spin_->value();
  s.height = height_spin_->value();
  s.channels = channels_combo_->currentData().toInt();
  s.seed = uint64_t(seed_spin_->value());
  s.npy_noise_relative = npy_noise_->value();
  s.npy_symmetrize = npy_symmetrize_->isChecked();
  return s;
}

void SourceForm::setSpec(const SourceSpec& s) {
  const QSignalBlocker b1(kind_combo_), b2(scene_combo_), b3(npy_edit_), b4(width_spin_),
      b5(height_spin_), b6(channels_combo_), b7(seed_spin_), b8(npy_noise_), b9(npy_symmetrize_);
  kind_combo_->setCurrentIndex(std::max(0, kind_combo_->findData(int(s.kind))));
  const int scene = scene_combo_->findData(QString::fromStdString(s.scene));
  if (scene >= 0) scene_combo_->setCurrentIndex(scene);
  npy_edit_->setText(QString::fromStdString(s.npy_path));
  width_spin_->setValue(s.width);
  height_spin_->setValue(s.height);
  channels_combo_->setCurrentIndex(std::max(0, channels_combo_->findData(s.channels)));
  seed_spin_->setValue(static_cast<int>(s.seed));
  npy_noise_->setValue(s.npy_noise_relative);
  npy_symmetrize_->setChecked(s.npy_symmetrize);
  updateRows();
}

QString SourceForm::status() const { return status_->text(); }

void SourceForm::setStatus(const QString& text) { status_->setText(text); }

void SourceForm::updateRows() {
  const bool npy = kind_combo_->currentData().toInt() == int(SourceKind::kNpy);
  form_->setRowVisible(scene_combo_, !npy);
  form_->setRowVisible(channels_combo_, !npy);
  form_->setRowVisible(npy_row_, npy);
  form_->setRowVisible(npy_noise_, npy);
  form_->setRowVisible(npy_symmetrize_, npy);
}

void SourceForm::browseNpy() {
  const QString path = QFileDialog::getOpenFileName(this, tr("Dense transport"), npy_edit_->text(),
                                                    tr("NumPy (*.npy)"));
  if (path.isEmpty()) return;
  {
    const QSignalBlocker b1(npy_edit_), b2(kind_combo_);
    npy_edit_->setText(path);
    kind_combo_->setCurrentIndex(kind_combo_->findData(int(SourceKind::kNpy)));
  }
  updateRows();
  emit changed();
}

QString SourceForm::failureText(const core::SourceError& e) {
  const QString what = QString::fromStdString(e.what());
  const std::string& field = e.field();
  if (field == "symmetry")
    return tr("%1; symmetric photography needs reciprocity. Tick \"Symmetrize\" to measure "
              "(T + T^T) / 2 instead.")
        .arg(what);
  if (field == "npy")
    return tr("%1. Check the file and the ray image size (W x H must be the matrix's side).")
        .arg(what);
  if (field == "scene" || field == "calibration") {
    QString s = what;
    if (!s.isEmpty()) s[0] = s[0].toUpper();
    return s + QLatin1Char('.');
  }
  return tr("The acquisition settings are incomplete: %1.").arg(what);
}

}  // namespace sp::ui
