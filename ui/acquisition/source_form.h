#pragma once

#include <QGroupBox>

#include "ui/session/acquisition_source.h"

QT_BEGIN_NAMESPACE
class QCheckBox;
class QComboBox;
class QDoubleSpinBox;
class QFormLayout;
class QHBoxLayout;
class QLabel;
class QLineEdit;
class QSpinBox;
class QToolButton;
QT_END_NAMESPACE

namespace sp::ui {

// The acquisition form's "Scene" box: what to measure, a built-in virtual-lab scene or a .npy
// transport (its file, noise and symmetrization), the ray image's size (with presets), the
// channels and the noise seed, and a line below them about the source (setStatus). Only the
// rows of the chosen kind are shown.
//
//   SourceForm form;
//   form.setSpec(spec);             // no changed() for this
//   connect(&form, &SourceForm::changed, ...);
//
// GUI thread only.
class SourceForm : public QGroupBox {
  Q_OBJECT

 public:
  // Why the source of the form cannot be built, as a sentence saying what to change in it.
  static QString failureText(const core::SourceError& error);
  explicit SourceForm(QWidget* parent = nullptr);

  // The spec of the form (its calibration left empty: the devices choose that).
  SourceSpec spec() const;
  void setSpec(const SourceSpec& spec);
  // The line below the form: the source's description, or why it cannot be built.
  void setStatus(const QString& text);
  QString status() const;
 signals:
  // The user changed what to measure.
  void changed();

 private:
  void updateRows();
  void browseNpy();

  QFormLayout* form_ = nullptr;
  QHBoxLayout* npy_row_ = nullptr;
  QComboBox* kind_combo_ = nullptr;
  QComboBox* scene_combo_ = nullptr;
  QLineEdit* npy_edit_ = nullptr;
  QToolButton* npy_browse_ = nullptr;
  QDoubleSpinBox* npy_noise_ = nullptr;
  QCheckBox* npy_symmetrize_ = nullptr;
  QSpinBox* width_spin_ = nullptr;
  QSpinBox* height_spin_ = nullptr;
  QComboBox* size_presets_ = nullptr;
  QComboBox* channels_combo_ = nullptr;
  QSpinBox* seed_spin_ = nullptr;
  QLabel* status_ = nullptr;
};

}  // namespace sp::ui
