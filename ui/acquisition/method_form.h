#pragma once

#include <QGroupBox>

#include "core/run/run_controller.h"

QT_BEGIN_NAMESPACE
class QComboBox;
class QDoubleSpinBox;
class QFormLayout;
class QSpinBox;
QT_END_NAMESPACE

namespace sp::ui {

// The acquisition form's "Method" box: the method, and the settings of the chosen one (the
// rank-1 test and its tolerance or RMS threshold, the level limit, the guard, the unlit child,
// Lanczos' budget), the validation captures after the run and the rig's pace. Only the rows
// that apply to the chosen method and test are shown.
//
//   MethodForm form;
//   form.setMethod(core::Method::kDual);
//   core::RunOptions o = form.runOptions();
//
// GUI thread only.
class MethodForm : public QGroupBox {
  Q_OBJECT

 public:
  explicit MethodForm(QWidget* parent = nullptr);

  core::RunOptions runOptions() const;
  void setMethod(core::Method method);
  void setTolerance(double tolerance);
  // The paper's RMS test (with its threshold, units of T) instead of the noise-aware one.
  void setRmsTest(bool rms, double threshold);
  // Levels below level 0 to acquire (-1: until resolved).
  void setMaxLevels(int levels);
  void setBudget(int captures);
  // Validation patterns captured after a run (0: none).
  void setValidationCaptures(int captures);
  // The pace nearest to `pace` among the offered ones.
  void setPace(double pace);
 private:
  void updateRows();

  QFormLayout* form_ = nullptr;
  QComboBox* method_combo_ = nullptr;
  QComboBox* test_combo_ = nullptr;
  QComboBox* guard_combo_ = nullptr;
  QComboBox* unlit_combo_ = nullptr;
  QDoubleSpinBox* tolerance_spin_ = nullptr;
  QDoubleSpinBox* rms_spin_ = nullptr;
  QSpinBox* max_levels_spin_ = nullptr;
  QSpinBox* budget_spin_ = nullptr;
  QSpinBox* validation_spin_ = nullptr;
  QComboBox* pace_combo_ = nullptr;
};

}  // namespace sp::ui
