#pragma once

#include <QWidget>
#include <vector>

#include "core/run/run_controller.h"
#include "ui/validation/validation_result.h"

QT_BEGIN_NAMESPACE
class QLabel;
class QTableWidget;
QT_END_NAMESPACE

namespace sp::ui {

// The validation view's panel of the last run's own validation (ValidationView::kRunCaptures):
// a line on what it found (or why there is none), the report's estimate per class of light
// (with its interval, noise floor and true error where known), and the list of the run's
// captures with each one's error and noise floor, one of which is chosen (sampleChosen). Qt::
// UserRole of the cells holds the raw figures.
//
//   RunValidationPanel panel;
//   panel.setRun(outcome.get(), 0);        // lists the captures, the first current
//   double e = panel.score(0).error;
//
// GUI thread only.
class RunValidationPanel : public QWidget {
  Q_OBJECT

 public:
  explicit RunValidationPanel(QWidget* parent = nullptr);

  // Fills the line and the tables from `run` (null: none yet), scoring its captures, with
  // capture `sample` current (-1: none); no sampleChosen for this.
  void setRun(const core::RunOutcome* run, int sample);
  // The line on what the run's validation found.
  QString summaryText() const;
  // The score of capture `k` of the run (0 <= k < its captures).
  const SampleScore& score(int k) const { return scores_[size_t(k)]; }
  // Capture `k` current in the list, without sampleChosen.
  void setCurrentSample(int k);
  QTableWidget* classTable() const { return class_table_; }
  QTableWidget* sampleTable() const { return sample_table_; }

 signals:
  // Capture `k` became current in the list (a click, or QTableWidget::setCurrentCell).
  void sampleChosen(int k);

 private:
  QLabel* summary_ = nullptr;
  QTableWidget* class_table_ = nullptr;
  QTableWidget* sample_table_ = nullptr;
  std::vector<SampleScore> scores_;  // per capture of the run shown
};

}  // namespace sp::ui
