#include "ui/validation/validation_view.h"

#include <QComboBox>
#include <QGridLayout>
#include <QHBoxLayout>
#include <QHeaderView>
#include <QLabel>
#include <QPushButton>
#include <QSplitter>
#include <QTableWidget>
#include <QVBoxLayout>
#include <algorithm>
#include <cmath>
#include <exception>

#include "core/engine/relit_error.h"
#include "ui/devices/rig_measurement.h"
#include "ui/image/image_view.h"
#include "ui/image/tone_map.h"
#include "ui/validation/validation_text.h"

namespace sp::ui {

namespace {

// The prediction's error against the truth: relative RMS and RMS in units of T.
void Score(ValidationResult& r) {
  const double truth2 = r.truth.squaredNorm(), err2 = (r.prediction - r.truth).squaredNorm();
  r.relative_rms = truth2 > 0 ? std::sqrt(err2 / truth2) : 0;
  r.rms = std::sqrt(err2 / double(std::max<int64_t>(1, r.truth.size())));
}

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

// Shows `difference` (over the whole ray space, `width` wide) inside `view` at four times its
// RMS there, so that its structure shows whatever its size; returns that scale.
double ShowDifference(ImageView& out, const core::Image& difference, int width, const core::Block& view,
                      double white) {
  const core::Image diff = CropImage(difference, width, view);
  const double diff_rms = std::sqrt(diff.squaredNorm() / double(std::max<int64_t>(1, diff.size())));
  const double scale = diff_rms > 0 ? 4 * diff_rms : std::max(1e-12, 0.01 * white);
  out.setImage(SignedToQImage(diff, view.w, view.h, scale));
  return scale;
}

}  // namespace

SampleScore ScoreValidationSample(const core::ValidationSample& s) {
  SampleScore score;
  const core::Image& m = s.capture.value;
  const core::Image& var = s.capture.variance;
  if (m.size() == 0 || m.rows() != s.prediction.rows() || m.cols() != s.prediction.cols() ||
      var.rows() != m.rows() || var.cols() != m.cols())
    return score;
  const double noise = var.sum();
  const double raw = (s.prediction - m).squaredNorm();
  const double energy = m.squaredNorm();
  score.raw = energy > 0 ? std::sqrt(raw / energy) : 0;
  const double signal = energy - noise;
  // The same test as core::SelfValidate: the light must stand 3 sigma of the energy clear.
  const double sigma_energy =
      std::sqrt(2 * var.array().square().sum() + 4 * (m.array().square() * var.array()).sum());
  if (!(signal > 3 * sigma_energy && signal > 0)) return score;
  score.scored = true;
  score.error = std::sqrt(std::max(0.0, raw - noise) / signal);
  score.noise_floor = std::sqrt(noise / signal);
  return score;
}

ValidationView::ValidationView(QWidget* parent) : QWidget(parent) {
  RegisterMetaTypes();
  buildUi();
}

ValidationView::~ValidationView() = default;

void ValidationView::buildUi() {
  auto* root = new QVBoxLayout(this);
  root->setContentsMargins(6, 6, 6, 6);
  auto* bar = new QHBoxLayout;
  bar->addWidget(new QLabel(tr("<b>Pattern</b>"), this));
  pattern_combo_ = new QComboBox(this);
  pattern_combo_->addItem(tr("Painted (relighting view)"), kPainted);
  pattern_combo_->addItem(tr("Floodlit"), kFloodlit);
  pattern_combo_->addItem(tr("Vertical bar"), kBar);
  pattern_combo_->addItem(tr("Random blocks"), kBlocks);
  pattern_combo_->addItem(tr("Per-pixel random"), kRandom);
  pattern_combo_->addItem(tr("Acquisition's validation captures"), kRunCaptures);
  pattern_combo_->setItemData(
      pattern_combo_->count() - 1,
      tr("The patterns the last run captured after its acquisition to estimate its error: listed "
         "with each one's error, shown without taking new captures"),
      Qt::ToolTipRole);
  bar->addWidget(pattern_combo_);
  bar->addSpacing(10);
  bar->addWidget(new QLabel(tr("<b>View</b>"), this));
  view_combo_ = new QComboBox(this);
  bar->addWidget(view_combo_);
  run_button_ = new QPushButton(tr("Validate"), this);
  run_button_->setToolTip(
      tr("Capture the pattern through the virtual lab (or the chosen devices) and compare with the "
         "relit prediction"));
  bar->addWidget(run_button_);
  bar->addStretch(1);
  root->addLayout(bar);
  metrics_ = new QLabel(
      tr("Validation needs a tensor and the virtual-lab scene it was measured from."), this);
  metrics_->setWordWrap(true);
  QFont f = metrics_->font();
  f.setPointSizeF(f.pointSizeF() * 1.1);
  metrics_->setFont(f);
  root->addWidget(metrics_);
  auto* body = new QSplitter(Qt::Horizontal, this);
  body->setChildrenCollapsible(false);
  run_panel_ = new QWidget(body);
  auto* rp = new QVBoxLayout(run_panel_);
  rp->setContentsMargins(0, 0, 0, 0);
  run_summary_ = new QLabel(run_panel_);
  run_summary_->setWordWrap(true);
  run_summary_->setTextInteractionFlags(Qt::TextSelectableByMouse);
  rp->addWidget(run_summary_);
  class_table_ = NewTable(
      run_panel_,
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
  auto* captures_title = new QLabel(tr("<b>Captures</b> (choose one to see it)"), run_panel_);
  rp->addWidget(captures_title);
  sample_table_ = NewTable(
      run_panel_, {tr("#"), tr("Light"), tr("Error"), tr("Floor")},
      {tr("The capture's place in the validation, after the acquisition's own captures"),
       tr("The class of light of the pattern"),
       tr("Relative error of the prediction against this capture, its noise removed (\u2013: "
          "no light above the noise, left out of the estimate)"),
       tr("This capture's noise floor")});
  sample_table_->horizontalHeader()->setStretchLastSection(false);
  sample_table_->horizontalHeader()->setSectionResizeMode(1, QHeaderView::Stretch);
  rp->addWidget(sample_table_, 1);
  body->addWidget(run_panel_);
  auto* images = new QWidget(body);
  auto* grid = new QGridLayout(images);
  grid->setContentsMargins(0, 0, 0, 0);
  grid->setSpacing(6);
  truth_view_ = new ImageView(this);
  truth_view_->setCaption(tr("Ground truth T p (virtual lab, exact)"));
  capture_view_ = new ImageView(this);
  capture_view_->setCaption(tr("Capture (virtual lab camera, HDR, noisy)"));
  prediction_view_ = new ImageView(this);
  prediction_view_->setCaption(tr("Relit prediction from the tensor"));
  difference_view_ = new ImageView(this);
  difference_view_->setCaption(tr("Difference: prediction \u2212 truth"));
  grid->addWidget(truth_view_, 0, 0);
  grid->addWidget(capture_view_, 0, 1);
  grid->addWidget(prediction_view_, 1, 0);
  grid->addWidget(difference_view_, 1, 1);
  body->addWidget(images);
  body->setStretchFactor(0, 0);
  body->setStretchFactor(1, 1);
  body->setSizes({380, 600});
  root->addWidget(body, 1);
  run_panel_->hide();
  view_combo_->addItem(tr("The camera view"), -1);
  view_combo_->setEnabled(false);

  connect(pattern_combo_, &QComboBox::activated, this, [this](int i) {
    choice_ = static_cast<PatternChoice>(pattern_combo_->itemData(i).toInt());
    updateRunPanel();
    validate();
  });
  connect(sample_table_, &QTableWidget::currentCellChanged, this,
          [this](int row, int, int, int) {
            if (row >= 0 && row != sample_) selectSample(row);
          });
  connect(view_combo_, &QComboBox::activated, this,
          [this](int i) { setViewTile(view_combo_->itemData(i).toInt()); });
  connect(run_button_, &QPushButton::clicked, this, &ValidationView::validate);
}

void ValidationView::setSource(std::shared_ptr<const AcquisitionSource> source) {
  source_ = std::move(source);
  // A lab of its own, seeded apart from the acquisition's: only validation jobs use it.
  lab_ =
      source_
          ? std::shared_ptr<core::Measurement>(source_->NewMeasurement(source_->spec().seed + 7919))
          : nullptr;
}

void ValidationView::setTensor(std::shared_ptr<const core::HierarchicalTensor> tensor,
                               const ViewLayout& layout) {
  tensor_ = std::move(tensor);
  layout_ = layout;
  view_tile_ = -1;
  // The run's captures belong to its own result.
  if (run_ && tensor_ != run_->run.result.tensor) {
    run_.reset();
    sample_ = -1;
    fillRunTables();
  }
  view_combo_->clear();
  view_combo_->addItem(layout_.tiled() ? tr("All 9 views") : tr("The camera view"), -1);
  for (int k = 0; layout_.tiled() && k < layout_.views(); ++k)
    view_combo_->addItem(tr("View %1").arg(k + 1), k);
  view_combo_->setEnabled(layout_.tiled());
  result_.reset();
  redraw();
  if (choice_ == kRunCaptures) showSample();
}

void ValidationView::setPaintedPattern(std::shared_ptr<const core::Image> pattern) {
  painted_ = std::move(pattern);
  if (choice_ == kPainted && result_) validate();
}

void ValidationView::setPatternChoice(PatternChoice choice) {
  choice_ = choice;
  pattern_combo_->setCurrentIndex(pattern_combo_->findData(int(choice)));
  updateRunPanel();
}

void ValidationView::updateRunPanel() {
  const bool run = choice_ == kRunCaptures;
  run_panel_->setVisible(run);
  run_button_->setEnabled(!run);
  run_button_->setToolTip(
      run ? tr("The run's own captures are shown; choose another pattern to capture a new one")
          : tr("Capture the pattern through the virtual lab (or the chosen devices) and compare "
               "with the relit prediction"));
}

void ValidationView::setRunValidation(std::shared_ptr<const core::RunOutcome> outcome) {
  run_ = std::move(outcome);
  sample_ = sampleCount() > 0 ? 0 : -1;
  fillRunTables();
  if (sampleCount() > 0) setPatternChoice(kRunCaptures);
  if (choice_ == kRunCaptures) showSample();
}

int ValidationView::sampleCount() const {
  return run_ ? int(run_->validation_samples.size()) : 0;
}

void ValidationView::selectSample(int index) {
  if (index < 0 || index >= sampleCount()) return;
  sample_ = index;
  if (choice_ != kRunCaptures) setPatternChoice(kRunCaptures);
  showSample();
}

void ValidationView::fillRunTables() {
  scores_.clear();
  const QSignalBlocker block(sample_table_);
  class_table_->setRowCount(0);
  sample_table_->setRowCount(0);
  if (!run_) {
    run_summary_->setText(tr("No run has been validated yet."));
    return;
  }
  QString summary = ValidationSummary(*run_);
  if (summary.isEmpty())
    summary = run_->cancelled ? tr("The last run was cancelled: it has no validation.")
              : !run_->error.empty() ? tr("The last run failed: it has no validation.")
              : run_->run.method == core::Method::kBrute
                  ? tr("Brute force measures T whole: it has no validation.")
                  : tr("The last run took no validation captures (Validation captures: none).");
  if (run_->validation_samples_dropped > 0)
    summary += QLatin1Char(' ') + tr("The last %1 captures are not listed (memory).")
                                      .arg(run_->validation_samples_dropped);
  run_summary_->setText(summary);
  const core::ValidationReport& v = run_->validation;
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
  const auto& samples = run_->validation_samples;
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
  run_panel_->setMinimumWidth(class_table_->horizontalHeader()->length() +
                              2 * class_table_->frameWidth());
  if (sample_ >= 0) sample_table_->setCurrentCell(sample_, 0);
}

void ValidationView::showSample() {
  worker_.Submit([](uint64_t) {});  // a capture still on its way must not replace this
  if (sample_ < 0 || sample_ >= sampleCount()) {
    result_.reset();
    redraw();
    metrics_->setText(run_ ? run_summary_->text()
                           : tr("No validation captures yet: run an acquisition with Validation "
                                "captures above none (Acquisition dock); they are listed here "
                                "without taking new ones."));
    return;
  }
  {
    const QSignalBlocker block(sample_table_);
    sample_table_->setCurrentCell(sample_, 0);
  }
  const core::ValidationSample& s = run_->validation_samples[size_t(sample_)];
  auto r = std::make_shared<ValidationResult>();
  r->width = run_->width;
  r->height = run_->height;
  r->pattern = s.probe.Rasterize(r->width, r->height);
  r->truth = s.capture.value;
  r->capture = s.capture.value;
  r->prediction = s.prediction;
  r->capture_s = s.capture.simulated_s;
  r->run_sample = sample_;
  r->relative_rms = scores_[size_t(sample_)].error;
  r->rms = std::sqrt((r->prediction - r->capture).squaredNorm() /
                     double(std::max<Eigen::Index>(1, r->capture.size())));
  showResult(r);
}

void ValidationView::setViewTile(int tile) {
  view_tile_ = layout_.tiled() && tile >= 0 && tile < layout_.views() ? tile : -1;
  view_combo_->setCurrentIndex(view_combo_->findData(view_tile_));
  redraw();
}

core::Image ValidationView::currentPattern() const {
  const int w = tensor_->width(), h = tensor_->height();
  switch (choice_) {
    case kPainted:
      if (painted_ && painted_->rows() == tensor_->rays()) return *painted_;
      return core::Image::Ones(tensor_->rays(), 1);
    case kBar:
      return core::RelitTestPatterns(w, h)[1];
    case kBlocks:
      return core::RelitTestPatterns(w, h)[2];
    case kRandom:
      return core::RelitTestPatterns(w, h)[3];
    default:
      return core::Image::Ones(tensor_->rays(), 1);
  }
}

void ValidationView::validate() {
  if (choice_ == kRunCaptures) {
    if (sample_ < 0 && sampleCount() > 0) sample_ = 0;
    showSample();
    return;
  }
  if (!tensor_) {
    metrics_->setText(tr("No tensor yet: run an acquisition or open a tensor file."));
    return;
  }
  if (!devices_.virtual_lab()) {
    validateOnRig();
    return;
  }
  if (!source_ || !source_->virtual_lab() || source_->width() != tensor_->width() ||
      source_->height() != tensor_->height() || source_->channels() != tensor_->channels()) {
    const QString msg =
        source_ ? tr("The tensor (%1x%2, %3 channel(s)) was not measured from the current scene "
                     "(%4, %5x%6, %7 channel(s)): choose that scene, size and channels "
                     "in the acquisition panel to validate against it.")
                      .arg(tensor_->width())
                      .arg(tensor_->height())
                      .arg(tensor_->channels())
                      .arg(QString::fromStdString(source_->spec().scene))
                      .arg(source_->width())
                      .arg(source_->height())
                      .arg(source_->channels())
                : tr("Validation needs the virtual-lab scene the tensor was measured from.");
    fail(msg);
    return;
  }
  metrics_->setText(tr("Capturing the pattern through the virtual lab\u2026"));
  auto source = source_;
  auto lab = lab_;
  auto tensor = tensor_;
  core::Image pattern = currentPattern();
  if (source->channels() == 1 && pattern.cols() == 3) pattern = pattern.rowwise().mean();
  worker_.Submit([this, source, lab, tensor, pattern](uint64_t gen) {
    auto r = std::make_shared<ValidationResult>();
    QString error;
    try {
      r->width = tensor->width();
      r->height = tensor->height();
      r->pattern = pattern;
      r->truth = source->Exact(pattern);
      r->prediction = tensor->Render(pattern);
      core::Pattern p = core::Pattern::Full(pattern);
      if (lab->wants_prediction()) p.predicted = r->prediction;
      const core::Capture c = lab->Acquire(p);
      r->capture = c.value;
      r->capture_s = c.simulated_s;
      Score(*r);
      const double truth2 = r->truth.squaredNorm();
      r->capture_relative_rms =
          truth2 > 0 ? std::sqrt((r->capture - r->truth).squaredNorm() / truth2) : 0;
    } catch (const std::exception& e) {
      error = QString::fromStdString(e.what());
    }
    PostTo(this, [this, gen, r, error, tensor] { finish(gen, r, error, tensor); });
  });
}

void ValidationView::validateOnRig() {
  // The devices are opened here, on the GUI thread (a projector's window lives on it), used on
  // the worker and handed back to this thread to be closed.
  if (devices_in_use_) {
    const QString msg = tr("The devices are acquiring: validate when the run has ended.");
    fail(msg);
    return;
  }
  std::shared_ptr<core::Measurement> rig;
  try {
    std::string label;
    rig = std::shared_ptr<core::Measurement>(
        OpenRigMeasurement(devices_, tensor_->width(), tensor_->height(), &label));
  } catch (const std::exception& e) {
    const QString msg =
        tr("Cannot validate on the devices: %1").arg(QString::fromStdString(e.what()));
    fail(msg);
    return;
  }
  if (rig->channels() != tensor_->channels()) {
    const QString msg = tr("The tensor has %1 channel(s), the rig's camera %2: validate the tensor "
                           "on the devices it was measured with.")
                            .arg(tensor_->channels())
                            .arg(rig->channels());
    fail(msg);
    return;
  }
  metrics_->setText(tr("Capturing the pattern through the rig\u2026"));
  auto tensor = tensor_;
  core::Image pattern = currentPattern();
  if (tensor->channels() == 1 && pattern.cols() == 3) pattern = pattern.rowwise().mean();
  worker_.Submit([this, rig, tensor, pattern](uint64_t gen) mutable {
    auto r = std::make_shared<ValidationResult>();
    QString error;
    try {
      r->width = tensor->width();
      r->height = tensor->height();
      r->pattern = pattern;
      r->through_rig = true;
      r->prediction = tensor->Render(pattern);
      core::Pattern p = core::Pattern::Full(pattern);
      if (rig->wants_prediction()) p.predicted = r->prediction;
      const core::Capture c = rig->Acquire(p);
      r->truth = c.value;
      r->capture = c.value;
      r->capture_s = c.simulated_s;
      Score(*r);
    } catch (const std::exception& e) {
      error = QString::fromStdString(e.what());
    }
    PostTo(this, [this, gen, r, error, tensor, devices = std::move(rig)]() mutable {
      devices.reset();  // closed on the GUI thread
      finish(gen, r, error, tensor);
    });
  });
}

void ValidationView::fail(const QString& msg) {
  metrics_->setText(msg);
  emit validationFailed(msg);
}

void ValidationView::finish(uint64_t gen, std::shared_ptr<ValidationResult> r, const QString& error,
                            std::shared_ptr<const core::HierarchicalTensor> tensor) {
  if (worker_.IsStale(gen) || tensor != tensor_) return;
  if (!error.isEmpty()) {
    metrics_->setText(tr("Validation failed: %1").arg(error));
    emit validationFailed(error);
    return;
  }
  showResult(r);
}

void ValidationView::showResult(std::shared_ptr<const ValidationResult> r) {
  result_ = std::move(r);
  redraw();
  emit validated(result_->relative_rms);
}

void ValidationView::redraw() {
  if (!result_) {
    for (ImageView* v : {truth_view_, capture_view_, prediction_view_, difference_view_})
      v->setImage(QImage());
    return;
  }
  const ValidationResult& r = *result_;
  // A view tile of the layout, when the layout is that of these images.
  const bool tile =
      view_tile_ >= 0 && layout_.width == r.width && layout_.height == r.height;
  const core::Block view =
      tile ? layout_.tiles[size_t(view_tile_)] : core::Block{0, 0, r.width, r.height};
  if (r.run_sample >= 0) {
    drawRunSample(r, view);
    return;
  }
  ToneMapping tm;
  tm.white = WhiteReference(CropImage(r.truth, r.width, view));
  tm.curve = ToneCurve::kReinhard;
  truth_view_->setImage(ToQImage(r.truth, r.width, r.height, tm, view));
  capture_view_->setImage(ToQImage(r.capture, r.width, r.height, tm, view));
  prediction_view_->setImage(ToQImage(r.prediction, r.width, r.height, tm, view));
  const double scale = ShowDifference(*difference_view_, r.prediction - r.truth, r.width, view, tm.white);
  difference_view_->setCaption(
      tr("Difference: prediction \u2212 %1 (\u00b1%2 = %3 % of white; red above, blue below)")
          .arg(r.through_rig ? tr("capture") : tr("truth"))
          .arg(scale, 0, 'g', 3)
          .arg(100 * scale / tm.white, 0, 'g', 2));
  prediction_view_->setCaption(tr("Relit prediction from the tensor"));
  difference_view_->setToolTip(QString());
  truth_view_->setCaption(r.through_rig ? tr("Through the rig: the camera's HDR capture")
                                        : tr("Ground truth T p (virtual lab, exact)"));
  capture_view_->setCaption(r.through_rig ? tr("Through the rig (no exact image of a real scene)")
                                          : tr("Capture (virtual lab camera, HDR, noisy)"));
  if (r.through_rig) {
    metrics_->setText(tr("<b>RMS error of the prediction: %1 %</b> of the rig's capture (%2 in "
                         "units of T per pixel) \u00b7 capture %3 s on the devices")
                          .arg(100 * r.relative_rms, 0, 'f', 2)
                          .arg(r.rms, 0, 'g', 3)
                          .arg(r.capture_s, 0, 'f', 1));
    return;
  }
  metrics_->setText(
      tr("<b>RMS error of the prediction: %1 %</b> of the true image (%2 in units of T per pixel) "
         "\u00b7 the camera's own noise on this capture: %3 % \u00b7 capture %4 s on the simulated "
         "rig")
          .arg(100 * r.relative_rms, 0, 'f', 2)
          .arg(r.rms, 0, 'g', 3)
          .arg(100 * r.capture_relative_rms, 0, 'f', 2)
          .arg(r.capture_s, 0, 'f', 1));
}

void ValidationView::drawRunSample(const ValidationResult& r, const core::Block& view) {
  const core::ValidationSample& s = run_->validation_samples[size_t(r.run_sample)];
  const SampleScore& sc = scores_[size_t(r.run_sample)];
  // The pattern as the projector showed it (drive levels in [0, 1]).
  ToneMapping drive;
  drive.white = 1;
  drive.srgb = false;
  truth_view_->setImage(ToQImage(r.pattern, r.width, r.height, drive, view));
  ToneMapping tm;
  tm.white = WhiteReference(CropImage(r.capture, r.width, view));
  tm.curve = ToneCurve::kReinhard;
  capture_view_->setImage(ToQImage(r.capture, r.width, r.height, tm, view));
  prediction_view_->setImage(ToQImage(r.prediction, r.width, r.height, tm, view));
  const double scale = ShowDifference(*difference_view_, r.prediction - r.capture, r.width, view, tm.white);
  truth_view_->setCaption(tr("Validation pattern %1 of %2: %3 light")
                              .arg(r.run_sample + 1)
                              .arg(sampleCount())
                              .arg(LightClassLabel(s.probe.cls)));
  capture_view_->setCaption(tr("The run's capture of it (HDR, with the camera's noise)"));
  prediction_view_->setCaption(tr("Predicted from the run's result"));
  difference_view_->setCaption(tr("Prediction \u2212 capture (\u00b1%1 % of white; red above)")
                                   .arg(100 * scale / tm.white, 0, 'g', 2));
  difference_view_->setToolTip(tr("The prediction minus the capture, \u00b1%1 in units of T at "
                                  "full colour (red: the prediction is above, blue: below)")
                                   .arg(scale, 0, 'g', 3));
  if (!sc.scored) {
    metrics_->setText(tr("<b>Capture %1: no light above the noise</b> (the difference is %2 of "
                         "it): the estimate leaves it out \u00b7 taken by the run, no new "
                         "capture")
                          .arg(r.run_sample + 1)
                          .arg(PercentText(sc.raw)));
    return;
  }
  metrics_->setText(
      tr("<b>Error of the prediction: %1</b> of the capture, its noise removed (%2 with it) "
         "\u00b7 noise floor %3 \u00b7 captured by the run in %4 s, no new capture")
          .arg(PercentText(sc.error), PercentText(sc.raw), PercentText(sc.noise_floor))
          .arg(r.capture_s, 0, 'f', 1));
}

}  // namespace sp::ui
