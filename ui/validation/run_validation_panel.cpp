#include "ui/validation/run_validation_panel.h"

#include <QHeaderView>
#include <QLabel>
#include <QSignalBlocker>
#include <QTableWidget>
#include <QVBoxLayout>

#include "ui/validation/validation_text.h"

namespace sp::ui {

namespace {

// A read-only table of a few narrow columns, one row selected at a time.
QTableWidget* NewTable(QWidget* parent, const QStringList& headers, const QStringList& tips) {
  auto* t = new QTableWidget(0, int(headers.size()), parent);
  t->setHorizontalHeaderLabels(headers);
  for (int c = 0; c < headers.size() && c < tips.size(); ++c)
    t->horizontalHeaderItem(c)->setToolTip(tips[c]);
  t->setEditTriggers(QAbstractItemView::NoEditTriggers);
  t->setSelectionBehavior(QAbstractItemView::SelectRows);
  t->setSelectionMode(QAbstractItemView::SingleSelection);
  t->setAlternatingRowColors(true);
  t->setWordWrap(false);
  t->verticalHeader()->setVisible(false);
  t->verticalHeader()->setDefaultSectionSize(t->fontMetrics().height() + 6);
  t->horizontalHeader()->setStretchLastSection(true);
  return t;
}

// A cell with its text and, in Qt::UserRole, the raw figure.
QTableWidgetItem* Cell(const QString& text, const QVariant& raw = {}, bool right = true) {
  auto* item = new QTableWidgetItem(text);
  if (raw.isValid()) item->setData(Qt::UserRole, raw);
  item->setTextAlignment(right ? Qt::AlignRight | Qt::AlignVCenter
                               : Qt::AlignLeft | Qt::AlignVCenter);
  return item;
}

}  // namespace

RunValidationPanel::RunValidationPanel(QWidget* parent) : QWidget(parent) {
  auto* rp = new QVBoxLayout(this);
  rp->setContentsMargins(0, 0, 0, 0);
  summary_ = new QLabel(this);
  summary_->setWordWrap(true);
  summary_->setTextInteractionFlags(Qt::TextSelectableByMouse);
  rp->addWidget(summary_);
  class_table_ = NewTable(
      this,
      {tr("Light"), tr("n"), tr("Estimate"), tr("90%"), tr("Floor"), tr("True")},
      {tr("The class of light of the validation patterns"),
       tr("Captures of the class with light above the noise"),
       tr("Estimated relative RMS error of the result under this light, its noise removed"),
       tr("Interval of the estimate, in %: 5% to 95% of a bootstrap over the captures"),
       tr("Noise floor: what a perfect result would show on these noisy captures"),
       tr("The true error from ground truth (virtual lab), where the scene has it")});
  class_table_->setSelectionMode(QAbstractItemView::NoSelection);
  class_table_->setHorizontalScrollBarPolicy(Qt::ScrollBarAlwaysOff);
  class_table_->setVerticalScrollBarPolicy(Qt::ScrollBarAlwaysOff);
  class_table_->horizontalHeader()->setStretchLastSection(false);
  class_table_->horizontalHeader()->setSectionResizeMode(QHeaderView::ResizeToContents);
  rp->addWidget(class_table_);
  auto* captures_title = new QLabel(tr("<b>Captures</b> (choose one to see it)"), this);
  rp->addWidget(captures_title);
  sample_table_ = NewTable(
      this, {tr("#"), tr("Light"), tr("Error"), tr("Floor")},
      {tr("The capture's place in the validation, after the acquisition's own captures"),
       tr("The class of light of the pattern"),
       tr("Relative error of the prediction against this capture, its noise removed (\u2013: "
          "no light above the noise, left out of the estimate)"),
       tr("This capture's noise floor")});
  sample_table_->horizontalHeader()->setStretchLastSection(false);
  sample_table_->horizontalHeader()->setSectionResizeMode(1, QHeaderView::Stretch);
  rp->addWidget(sample_table_, 1);
  connect(sample_table_, &QTableWidget::currentCellChanged, this, [this](int row, int, int, int) {
    if (row >= 0) emit sampleChosen(row);
  });
}

void RunValidationPanel::setRun(const core::RunOutcome* run, int sample) {
  scores_.clear();
  const QSignalBlocker block(sample_table_);
  class_table_->setRowCount(0);
  sample_table_->setRowCount(0);
  if (!run) {
    summary_->setText(tr("No run has been validated yet."));
    return;
  }
  QString summary = ValidationSummary(*run);
  if (summary.isEmpty())
    summary = run->cancelled ? tr("The last run was cancelled: it has no validation.")
              : !run->error.empty() ? tr("The last run failed: it has no validation.")
              : run->run.method == core::Method::kBrute
                  ? tr("Brute force measures T whole: it has no validation.")
                  : tr("The last run took no validation captures (Validation captures: none).");
  if (run->validation_samples_dropped > 0)
    summary += QLatin1Char(' ') + tr("The last %1 captures are not listed (memory).")
                                      .arg(run->validation_samples_dropped);
  summary_->setText(summary);
  const core::ValidationReport& v = run->validation;
  class_table_->setRowCount(int(v.classes.size()));
  for (int row = 0; row < int(v.classes.size()); ++row) {
    const core::ClassEstimate& c = v.classes[size_t(row)];
    class_table_->setItem(row, 0, Cell(LightClassLabel(c.cls), int(c.cls), false));
    QTableWidgetItem* scored = Cell(c.below_noise > 0 ? tr("%1 (+%2 below noise)").arg(c.captures).arg(c.below_noise)
                                                      : QString::number(c.captures),
                                    qlonglong(c.captures));
    if (c.below_noise > 0)
      scored->setToolTip(tr("%1 captures of this class were within 3 sigma of the capture noise. They stand for "
                            "%2 % of the class, which the estimate does not cover.")
                             .arg(c.below_noise)
                             .arg(100 * c.unscored_share, 0, 'f', 1));
    class_table_->setItem(row, 1, scored);
    class_table_->setItem(row, 2, Cell(PercentText(c.estimate), c.estimate));
    class_table_->setItem(
        row, 3,
        Cell(c.estimate >= 0 ? QStringLiteral("%1\u2013%2")
                                   .arg(QString::number(100 * c.low, 'f', 2),
                                        QString::number(100 * c.high, 'f', 2))
                             : QStringLiteral("\u2013"),
             QVariant::fromValue(QPointF(c.low, c.high))));
    class_table_->setItem(row, 4, Cell(PercentText(c.noise_floor), c.noise_floor));
    class_table_->setItem(row, 5, Cell(PercentText(c.truth), c.truth));
  }
  // Tall enough for every class, no more.
  int h = class_table_->horizontalHeader()->height() + 2 * class_table_->frameWidth();
  for (int row = 0; row < class_table_->rowCount(); ++row) h += class_table_->rowHeight(row);
  class_table_->setFixedHeight(h);
  class_table_->setVisible(!v.classes.empty());
  const auto& samples = run->validation_samples;
  scores_.reserve(samples.size());
  sample_table_->setRowCount(int(samples.size()));
  for (int row = 0; row < int(samples.size()); ++row) {
    const SampleScore sc = ScoreValidationSample(samples[size_t(row)]);
    scores_.push_back(sc);
    sample_table_->setItem(row, 0, Cell(QString::number(row + 1), row + 1));
    sample_table_->setItem(
        row, 1, Cell(LightClassLabel(samples[size_t(row)].probe.cls),
                     int(samples[size_t(row)].probe.cls), false));
    sample_table_->setItem(row, 2, Cell(PercentText(sc.error), sc.error));
    sample_table_->setItem(row, 3, Cell(PercentText(sc.noise_floor), sc.noise_floor));
  }
  sample_table_->resizeColumnsToContents();
  setMinimumWidth(class_table_->horizontalHeader()->length() + 2 * class_table_->frameWidth());
  if (sample >= 0) sample_table_->setCurrentCell(sample, 0);
}

QString RunValidationPanel::summaryText() const { return summary_->text(); }

void RunValidationPanel::setCurrentSample(int k) {
  const QSignalBlocker block(sample_table_);
  sample_table_->setCurrentCell(k, 0);
}

}  // namespace sp::ui
