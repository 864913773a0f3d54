#include "ui/acquisition/method_form.h"

#include <QComboBox>
#include <QDoubleSpinBox>
#include <QFormLayout>
#include <QSpinBox>
#include <algorithm>
#include <cmath>

namespace sp::ui {

MethodForm::MethodForm(QWidget* parent) : QGroupBox(tr("Method"), parent) {
  auto* mf = new QFormLayout(this);
  form_ = mf;
  mf->setFieldGrowthPolicy(QFormLayout::AllNonFixedFieldsGrow);
  method_combo_ = new QComboBox(this);
  method_combo_->addItem(tr("Symmetric photography"), int(core::Method::kSymmetric));
  method_combo_->addItem(tr("Dual photography"), int(core::Method::kDual));
  method_combo_->addItem(tr("Brute force"), int(core::Method::kBrute));
  method_combo_->addItem(tr("Lanczos (Krylov)"), int(core::Method::kLanczos));
  mf->addRow(tr("Method"), method_combo_);
  test_combo_ = new QComboBox(this);
  test_combo_->addItem(tr("Noise-aware"), int(core::Rank1TestKind::kNoiseAware));
  test_combo_->addItem(tr("RMS threshold (paper)"), int(core::Rank1TestKind::kRms));
  mf->addRow(tr("Rank-1 test"), test_combo_);
  tolerance_spin_ = new QDoubleSpinBox(this);
  tolerance_spin_->setDecimals(3);
  tolerance_spin_->setRange(0.001, 1);
  tolerance_spin_->setSingleStep(0.01);
  tolerance_spin_->setValue(core::Rank1TestOptions{}.tolerance);
  tolerance_spin_->setToolTip(
      tr("Accepted misfit relative to the measured signal (dimensionless)"));
  mf->addRow(tr("Tolerance"), tolerance_spin_);
  rms_spin_ = new QDoubleSpinBox(this);
  rms_spin_->setDecimals(6);
  rms_spin_->setRange(0, 10);
  rms_spin_->setSingleStep(1e-4);
  rms_spin_->setToolTip(tr("RMS test: accepted RMS misfit per pixel and channel, units of T"));
  mf->addRow(tr("RMS threshold"), rms_spin_);
  max_levels_spin_ = new QSpinBox(this);
  max_levels_spin_->setRange(-1, 64);
  max_levels_spin_->setValue(-1);
  max_levels_spin_->setSpecialValueText(tr("until resolved"));
  mf->addRow(tr("Levels"), max_levels_spin_);
  guard_combo_ = new QComboBox(this);
  guard_combo_->addItem(tr("Measure further"), int(core::GuardAction::kTighten));
  guard_combo_->addItem(tr("Report only"), int(core::GuardAction::kReport));
  guard_combo_->addItem(tr("Stop"), int(core::GuardAction::kStop));
  guard_combo_->setToolTip(
      tr("When the floodlit image varies from pixel to pixel less than its claimed noise would, "
         "or a diagonal block of 64 rays or more passes as rank 1 or empty within that noise "
         "although the floodlit image over it has real structure, the noise is overstated: the "
         "tensor is marked suspect, and the variances are scaled down to what the floodlit image "
         "allows and such blocks measured further, or it is only reported, or the run stops "
         "after the level."));
  mf->addRow(tr("Guard"), guard_combo_);
  unlit_combo_ = new QComboBox(this);
  unlit_combo_->setObjectName(QStringLiteral("unlitChildCombo"));
  unlit_combo_->addItem(tr("All lit"), int(core::UnlitChild::kNever));
  unlit_combo_->addItem(tr("One unlit where needed"), int(core::UnlitChild::kWhenNeeded));
  unlit_combo_->addItem(tr("One unlit at every level"), int(core::UnlitChild::kAlways));
  unlit_combo_->setToolTip(
      tr("Which levels leave one child of every block they measure unlit: its image is the "
         "block's image less its lit siblings', with the noise of all of them. All lit, as the "
         "paper; one unlit only at a level that would otherwise cost more patterns than it can "
         "save, so that no acquisition takes more patterns than brute force; or one unlit at "
         "every level, for the fewest patterns where the extra noise is affordable."));
  mf->addRow(tr("Children"), unlit_combo_);
  budget_spin_ = new QSpinBox(this);
  budget_spin_->setRange(2, 1000000);
  budget_spin_->setValue(int(core::LanczosOptions{}.pattern_budget));
  budget_spin_->setToolTip(tr("Lanczos: captures allowed"));
  mf->addRow(tr("Budget"), budget_spin_);
  validation_spin_ = new QSpinBox(this);
  validation_spin_->setRange(0, 1024);
  validation_spin_->setValue(core::ValidationOptions{}.captures);
  validation_spin_->setSpecialValueText(tr("none"));
  validation_spin_->setToolTip(
      tr("After the run, capture this many patterns it never used (points, lines, edges, block "
         "mosaics, smooth light), predict them from the result and estimate its error with an "
         "interval and the noise floor; works on a rig too. Not for brute force."));
  mf->addRow(tr("Validation captures"), validation_spin_);
  pace_combo_ = new QComboBox(this);
  pace_combo_->addItem(tr("As fast as simulated"), 0.0);
  pace_combo_->addItem(tr("1% of the real rig"), 0.01);
  pace_combo_->addItem(tr("10% of the real rig"), 0.1);
  pace_combo_->addItem(tr("Real rig (2 s per HDR image)"), 1.0);
  pace_combo_->setToolTip(
      tr("Wait after each capture for a share of its simulated time, to watch the run"));
  mf->addRow(tr("Pace"), pace_combo_);

  connect(method_combo_, &QComboBox::currentIndexChanged, this, &MethodForm::updateRows);
  connect(test_combo_, &QComboBox::currentIndexChanged, this, &MethodForm::updateRows);
  updateRows();
}

core::RunOptions MethodForm::runOptions() const {
  core::RunOptions o;
  o.method.method = static_cast<core::Method>(method_combo_->currentData().toInt());
  o.method.hierarchical.test.kind =
      static_cast<core::Rank1TestKind>(test_combo_->currentData().toInt());
  o.method.hierarchical.test.tolerance = tolerance_spin_->value();
  o.method.hierarchical.test.rms_threshold = rms_spin_->value();
  o.method.hierarchical.max_levels = max_levels_spin_->value();
  o.method.hierarchical.guard = static_cast<core::GuardAction>(guard_combo_->currentData().toInt());
  o.method.hierarchical.unlit_child =
      static_cast<core::UnlitChild>(unlit_combo_->currentData().toInt());
  o.method.lanczos.pattern_budget = budget_spin_->value();
  o.validation.captures = validation_spin_->value();
  o.pace = pace_combo_->currentData().toDouble();
  return o;
}

void MethodForm::setMethod(core::Method method) {
  method_combo_->setCurrentIndex(std::max(0, method_combo_->findData(int(method))));
}

void MethodForm::setTolerance(double tolerance) { tolerance_spin_->setValue(tolerance); }

void MethodForm::setRmsTest(bool rms, double threshold) {
  test_combo_->setCurrentIndex(
      std::max(0, test_combo_->findData(
                      int(rms ? core::Rank1TestKind::kRms : core::Rank1TestKind::kNoiseAware))));
  rms_spin_->setValue(threshold);
}

void MethodForm::setMaxLevels(int levels) { max_levels_spin_->setValue(std::max(-1, levels)); }

void MethodForm::setBudget(int captures) { budget_spin_->setValue(captures); }

void MethodForm::setValidationCaptures(int captures) {
  validation_spin_->setValue(std::max(0, captures));
}

void MethodForm::setPace(double pace) {
  int best = 0;
  for (int i = 0; i < pace_combo_->count(); ++i)
    if (std::abs(pace_combo_->itemData(i).toDouble() - pace) <
        std::abs(pace_combo_->itemData(best).toDouble() - pace))
      best = i;
  pace_combo_->setCurrentIndex(best);
}

void MethodForm::updateRows() {
  const auto m = static_cast<core::Method>(method_combo_->currentData().toInt());
  const bool hier = core::Hierarchical(m);
  const bool rms = test_combo_->currentData().toInt() == int(core::Rank1TestKind::kRms);
  form_->setRowVisible(test_combo_, m == core::Method::kSymmetric);
  form_->setRowVisible(tolerance_spin_, m == core::Method::kSymmetric && !rms);
  form_->setRowVisible(rms_spin_, m == core::Method::kSymmetric && rms);
  form_->setRowVisible(max_levels_spin_, hier);
  form_->setRowVisible(guard_combo_, hier);
  form_->setRowVisible(unlit_combo_, hier);
  form_->setRowVisible(budget_spin_, m == core::Method::kLanczos);
  form_->setRowVisible(validation_spin_, m != core::Method::kBrute);
}

}  // namespace sp::ui
