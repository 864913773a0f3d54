#include "ui/validation/validation_view.h"

#include <QComboBox>
#include <QGridLayout>
#include <QHBoxLayout>
#include <QLabel>
#include <QPushButton>
#include <QVBoxLayout>
#include <algorithm>
#include <cmath>
#include <exception>

#include "core/eval/relit_error.h"
#include "ui/devices/rig_measurement.h"
#include "ui/image/image_view.h"
#include "ui/image/tone_map.h"

namespace sp::ui {

namespace {

// The prediction's error against the truth: relative RMS and RMS in units of T.
void Score(ValidationResult& r) {
  const double truth2 = r.truth.squaredNorm(), err2 = (r.prediction - r.truth).squaredNorm();
  r.relative_rms = truth2 > 0 ? std::sqrt(err2 / truth2) : 0;
  r.rms = std::sqrt(err2 / double(std::max<int64_t>(1, r.truth.size())));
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
  auto* grid = new QGridLayout;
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
  root->addLayout(grid, 1);
  view_combo_->addItem(tr("The camera view"), -1);
  view_combo_->setEnabled(false);

  connect(pattern_combo_, &QComboBox::activated, this, [this](int i) {
    choice_ = static_cast<PatternChoice>(pattern_combo_->itemData(i).toInt());
    validate();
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
  view_combo_->clear();
  view_combo_->addItem(layout_.tiled() ? tr("All 9 views") : tr("The camera view"), -1);
  for (int k = 0; layout_.tiled() && k < layout_.views(); ++k)
    view_combo_->addItem(tr("View %1").arg(k + 1), k);
  view_combo_->setEnabled(layout_.tiled());
  result_.reset();
  redraw();
}

void ValidationView::setPaintedPattern(std::shared_ptr<const core::Image> pattern) {
  painted_ = std::move(pattern);
  if (choice_ == kPainted && result_) validate();
}

void ValidationView::setPatternChoice(PatternChoice choice) {
  choice_ = choice;
  pattern_combo_->setCurrentIndex(pattern_combo_->findData(int(choice)));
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
  const core::Block view =
      view_tile_ >= 0 ? layout_.tiles[size_t(view_tile_)] : core::Block{0, 0, r.width, r.height};
  ToneMapping tm;
  tm.white = WhiteReference(CropImage(r.truth, r.width, view));
  tm.curve = ToneCurve::kReinhard;
  truth_view_->setImage(ToQImage(r.truth, r.width, r.height, tm, view));
  capture_view_->setImage(ToQImage(r.capture, r.width, r.height, tm, view));
  prediction_view_->setImage(ToQImage(r.prediction, r.width, r.height, tm, view));
  // The difference at four times its RMS over the view, so its structure shows whatever its size.
  const core::Image diff = CropImage(r.prediction - r.truth, r.width, view);
  const double diff_rms = std::sqrt(diff.squaredNorm() / double(std::max<int64_t>(1, diff.size())));
  const double scale = diff_rms > 0 ? 4 * diff_rms : std::max(1e-12, 0.01 * tm.white);
  difference_view_->setImage(SignedToQImage(diff, view.w, view.h, scale));
  difference_view_->setCaption(
      tr("Difference: prediction \u2212 %1 (\u00b1%2 = %3 % of white; red above, blue below)")
          .arg(r.through_rig ? tr("capture") : tr("truth"))
          .arg(scale, 0, 'g', 3)
          .arg(100 * scale / tm.white, 0, 'g', 2));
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

}  // namespace sp::ui
