#include "ui/validation/validation_view.h"

#include <QComboBox>
#include <QGridLayout>
#include <QHBoxLayout>
#include <QLabel>
#include <QPushButton>
#include <QSplitter>
#include <QVBoxLayout>
#include <algorithm>
#include <cmath>
#include <exception>

#include "core/engine/relit_error.h"
#include "ui/devices/rig_measurement.h"
#include "ui/image/image_view.h"
#include "ui/image/tone_map.h"
#include "ui/validation/run_validation_panel.h"
#include "ui/validation/validation_text.h"

namespace sp::ui {

namespace {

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
  run_panel_ = new RunValidationPanel(body);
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
  connect(run_panel_, &RunValidationPanel::sampleChosen, this, [this](int row) {
    if (row != sample_) selectSample(row);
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
    run_panel_->setRun(nullptr, sample_);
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
  run_panel_->setRun(run_.get(), sample_);
  if (sampleCount() > 0) setPatternChoice(kRunCaptures);
  if (choice_ == kRunCaptures) showSample();
}

QTableWidget* ValidationView::classTable() const { return run_panel_->classTable(); }

QTableWidget* ValidationView::sampleTable() const { return run_panel_->sampleTable(); }

int ValidationView::sampleCount() const {
  return run_ ? int(run_->validation_samples.size()) : 0;
}

void ValidationView::selectSample(int index) {
  if (index < 0 || index >= sampleCount()) return;
  sample_ = index;
  if (choice_ != kRunCaptures) setPatternChoice(kRunCaptures);
  showSample();
}

void ValidationView::showSample() {
  worker_.Submit([](uint64_t) {});  // a capture still on its way must not replace this
  if (sample_ < 0 || sample_ >= sampleCount()) {
    result_.reset();
    redraw();
    metrics_->setText(run_ ? run_panel_->summaryText()
                           : tr("No validation captures yet: run an acquisition with Validation "
                                "captures above none (Acquisition dock); they are listed here "
                                "without taking new ones."));
    return;
  }
  run_panel_->setCurrentSample(sample_);
  showResult(std::make_shared<ValidationResult>(
      RunSampleResult(*run_, sample_, run_panel_->score(sample_))));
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
      *r = CaptureOnLab(*source, *lab, *tensor, pattern);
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
      *r = CaptureOnRig(*rig, *tensor, pattern);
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
  const SampleScore& sc = run_panel_->score(r.run_sample);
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
