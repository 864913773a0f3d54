#include "ui/preview/preview_panel.h"

#include <QCheckBox>
#include <QComboBox>
#include <QGridLayout>
#include <QLabel>
#include <QPushButton>
#include <QSettings>
#include <QSlider>
#include <QVBoxLayout>
#include <algorithm>
#include <cmath>

#include "core/engine/relit_error.h"
#include "ui/image/image_view.h"
#include "ui/image/palette.h"
#include "ui/image/tone_map.h"
#include "ui/preview/histogram_widget.h"

namespace sp::ui {

namespace {

// The exposure slider: 0..500 is 10 us .. 1 s on a log scale (100 steps a decade).
double SliderToExposure(int v) { return 10.0 * std::pow(10.0, v / 100.0); }
int ExposureToSlider(double us) {
  return std::clamp(static_cast<int>(std::lround(100 * std::log10(std::max(us, 10.0) / 10.0))), 0,
                    500);
}

QString FormatExposure(double us) {
  if (us < 1000) return QString::number(us, 'f', 0) + QStringLiteral(" \u00b5s");
  if (us < 1e6) return QString::number(us / 1000, 'g', 3) + QStringLiteral(" ms");
  return QString::number(us / 1e6, 'g', 3) + QStringLiteral(" s");
}

enum PatternChoice { kFloodlit, kBar, kBlocks, kChecker, kPainted };

core::Image Checkerboard(int w, int h) {
  const int cell = std::max(1, std::min(w, h) / 8);
  core::Image p(int64_t(w) * h, 1);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) p(int64_t(y) * w + x, 0) = ((x / cell + y / cell) % 2) ? 1.0 : 0.0;
  return p;
}

}  // namespace

PreviewPanel::PreviewPanel(QWidget* parent) : QWidget(parent) {
  RegisterMetaTypes();
  buildUi();
  controller_ = std::make_unique<PreviewController>([this](std::shared_ptr<const PreviewFrame> f) {
    if (live_slot_.Put(std::move(f))) PostTo(this, [this] { deliverLive(); });
  });
  applySettings();
  controller_->SetLive(true);
}

PreviewPanel::~PreviewPanel() { controller_.reset(); }

void PreviewPanel::buildUi() {
  setMinimumWidth(340);
  auto* root = new QVBoxLayout(this);
  root->setContentsMargins(6, 6, 6, 6);
  root->setSpacing(6);
  status_ = new QLabel(tr("No scene yet"), this);
  status_->setWordWrap(true);
  root->addWidget(status_);
  camera_view_ = new ImageView(this);
  camera_view_->setCaption(tr("Camera"));
  camera_view_->setPlaceholder(tr("Waiting for the scene\u2026"));
  camera_view_->setMinimumHeight(140);
  root->addWidget(camera_view_, 3);
  histogram_ = new HistogramWidget(this);
  root->addWidget(histogram_);
  pattern_view_ = new ImageView(this);
  pattern_view_->setCaption(tr("Projector pattern"));
  pattern_view_->setMinimumHeight(70);
  root->addWidget(pattern_view_, 1);

  auto* grid = new QGridLayout;
  grid->setHorizontalSpacing(6);
  grid->setVerticalSpacing(4);
  grid->addWidget(new QLabel(tr("Exposure"), this), 0, 0);
  exposure_slider_ = new QSlider(Qt::Horizontal, this);
  exposure_slider_->setRange(0, 500);
  exposure_slider_->setValue(ExposureToSlider(10000));
  exposure_slider_->setToolTip(tr("Exposure time, 10 \u00b5s to 1 s (logarithmic)"));
  grid->addWidget(exposure_slider_, 0, 1);
  exposure_label_ = new QLabel(this);
  exposure_label_->setMinimumWidth(64);
  grid->addWidget(exposure_label_, 0, 2);
  grid->addWidget(new QLabel(tr("Gain"), this), 1, 0);
  gain_slider_ = new QSlider(Qt::Horizontal, this);
  gain_slider_->setRange(0, 24);
  gain_slider_->setToolTip(tr("Analog gain, 0 to 24 dB"));
  grid->addWidget(gain_slider_, 1, 1);
  gain_label_ = new QLabel(this);
  grid->addWidget(gain_label_, 1, 2);
  grid->addWidget(new QLabel(tr("Pattern"), this), 2, 0);
  pattern_combo_ = new QComboBox(this);
  pattern_combo_->addItem(tr("Floodlit"), kFloodlit);
  pattern_combo_->addItem(tr("Vertical bar"), kBar);
  pattern_combo_->addItem(tr("Random blocks"), kBlocks);
  pattern_combo_->addItem(tr("Checkerboard"), kChecker);
  pattern_combo_->addItem(tr("Painted (relighting view)"), kPainted);
  pattern_combo_->setToolTip(tr("What the projector shows while the camera runs live"));
  grid->addWidget(pattern_combo_, 2, 1, 1, 2);
  auto* checks = new QHBoxLayout;
  live_check_ = new QCheckBox(tr("Live"), this);
  live_check_->setChecked(true);
  saturation_check_ = new QCheckBox(tr("Saturation"), this);
  saturation_check_->setChecked(true);
  saturation_check_->setToolTip(tr("Mark saturated pixels in red"));
  hdr_check_ = new QCheckBox(tr("HDR"), this);
  hdr_check_->setChecked(true);
  hdr_check_->setToolTip(
      tr("HDR captures of the virtual lab, tone-mapped (off: single exposures at the chosen "
         "exposure and gain, as the sensor records them)"));
  auto_button_ = new QPushButton(tr("Auto"), this);
  auto_button_->setToolTip(
      tr("Set the exposure so the brightest pixels reach about 70% of the range"));
  checks->addWidget(live_check_);
  checks->addWidget(saturation_check_);
  checks->addWidget(hdr_check_);
  checks->addStretch(1);
  checks->addWidget(auto_button_);
  grid->addLayout(checks, 3, 0, 1, 3);
  grid->setColumnStretch(1, 1);
  root->addLayout(grid);

  connect(exposure_slider_, &QSlider::valueChanged, this, [this] { applySettings(); });
  connect(gain_slider_, &QSlider::valueChanged, this, [this] { applySettings(); });
  connect(pattern_combo_, &QComboBox::activated, this, [this] { choosePattern(); });
  connect(live_check_, &QCheckBox::toggled, this, [this](bool on) { setLive(on); });
  connect(hdr_check_, &QCheckBox::toggled, this, [this] { applySettings(); });
  connect(auto_button_, &QPushButton::clicked, this, &PreviewPanel::autoExposure);
  updateLabels();
}

void PreviewPanel::setSource(std::shared_ptr<const AcquisitionSource> source) {
  source_ = std::move(source);
  controller_->SetSource(source_);
  choosePattern();
  if (source_)
    status_->setText(tr("Live camera \u00b7 virtual lab \u00b7 %1")
                         .arg(QString::fromStdString(source_->spec().Label())));
}

void PreviewPanel::setPaintedPattern(std::shared_ptr<const core::Image> pattern) {
  painted_ = std::move(pattern);
  if (pattern_combo_->currentData().toInt() == kPainted) choosePattern();
}

void PreviewPanel::choosePattern() {
  if (!source_) return;
  const int w = source_->width(), h = source_->height();
  core::Image p;
  switch (pattern_combo_->currentData().toInt()) {
    case kBar:
      p = core::RelitTestPatterns(w, h)[1];
      break;
    case kBlocks:
      p = core::RelitTestPatterns(w, h)[2];
      break;
    case kChecker:
      p = Checkerboard(w, h);
      break;
    case kPainted:
      if (painted_ && painted_->rows() == source_->rays()) p = *painted_;
      break;
    default:
      break;
  }
  if (p.rows() != source_->rays()) p = core::Image::Ones(source_->rays(), 1);
  if (!engine_mode_) showPattern(p, w, h);
  controller_->SetPattern(std::move(p));
}

void PreviewPanel::setEngineMode(bool engine) {
  engine_mode_ = engine;
  controller_->SetLive(!engine && live_check_->isChecked());
  live_slot_.Clear();
  if (!engine) {
    choosePattern();
    if (source_)
      status_->setText(tr("Live camera \u00b7 virtual lab \u00b7 %1")
                           .arg(QString::fromStdString(source_->spec().Label())));
  } else {
    status_->setText(tr("Acquisition: showing the engine's captures"));
  }
}

void PreviewPanel::setLive(bool live) {
  {
    const QSignalBlocker block(live_check_);
    live_check_->setChecked(live);
  }
  controller_->SetLive(live && !engine_mode_);
}

void PreviewPanel::setHdr(bool hdr) { hdr_check_->setChecked(hdr); }

void PreviewPanel::setExposure(double exposure_us) {
  exposure_slider_->setValue(ExposureToSlider(exposure_us));
}
double PreviewPanel::exposure() const { return SliderToExposure(exposure_slider_->value()); }
void PreviewPanel::setGain(double gain) {
  gain_slider_->setValue(static_cast<int>(std::lround(20 * std::log10(std::max(1.0, gain)))));
}
double PreviewPanel::gain() const { return std::pow(10.0, gain_slider_->value() / 20.0); }

void PreviewPanel::applySettings() {
  PreviewSettings s;
  s.exposure_us = exposure();
  s.gain = gain();
  s.hdr = hdr_check_->isChecked();
  controller_->SetSettings(s);
  updateLabels();
}

void PreviewPanel::updateLabels() {
  exposure_label_->setText(FormatExposure(exposure()));
  gain_label_->setText(tr("%1 dB").arg(gain_slider_->value()));
}

void PreviewPanel::autoExposure() {
  if (last_high_fraction_ <= 0) {
    setExposure(exposure() * 4);
    return;
  }
  const double target = 0.7;
  const double factor = last_high_fraction_ >= 0.999 ? 0.25 : target / last_high_fraction_;
  setExposure(exposure() * std::clamp(factor, 1 / 64.0, 64.0));
}

void PreviewPanel::deliverLive() {
  std::optional<std::shared_ptr<const PreviewFrame>> f = live_slot_.Take();
  if (!f || engine_mode_) return;
  const PreviewFrame& frame = **f;
  if (frame.hdr.size() > 0) {
    // Tone-mapped so that what would fill the sensor at this exposure and gain is white.
    const core::CameraModelOptions o = source_ ? source_->camera() : core::CameraModelOptions{};
    const double white =
        o.usable_e() / (o.sensitivity_e_per_unit_us * frame.exposure_us * frame.gain);
    showHdr(frame.hdr, frame.width, frame.height, white, tr("HDR radiance, linear"));
    camera_view_->setCaption(tr("Camera \u00b7 live HDR \u00b7 frame %1").arg(frame.index));
    ++frames_shown_;
    emit frameShown();
    return;
  }
  const core::Image dn = frame.dn.cast<double>().matrix();
  const double pct = dn.size() ? 100.0 * double(frame.saturated) / double(dn.size()) : 0;
  showDn(dn, frame.width, frame.height, int(dn.cols()), frame.dark_dn, frame.max_dn,
         frame.saturation_dn,
         frame.saturated > 0 ? tr("%1 % saturated").arg(pct, 0, 'f', 2) : tr("no saturation"));
  camera_view_->setCaption(tr("Camera \u00b7 %1 \u00b7 %2 dB \u00b7 frame %3")
                               .arg(FormatExposure(frame.exposure_us))
                               .arg(gain_slider_->value())
                               .arg(frame.index));
  ++frames_shown_;
  emit frameShown();
}

void PreviewPanel::showDn(const core::Image& dn, int width, int height, int channels, double dark,
                          double max_dn, double saturation_dn, const QString& note) {
  // Sensor values above the dark level, as a fraction of the range, gamma-encoded for display.
  const core::Image level = ((dn.array() - dark) / (max_dn - dark)).max(0.0).matrix();
  ToneMapping tm;
  tm.curve = ToneCurve::kLinear;
  QImage img = ToQImage(level, width, height, tm);
  if (saturation_check_->isChecked()) {
    const QRgb red = SaturationColour().rgb();
    for (int y = 0; y < height; ++y) {
      auto* line = reinterpret_cast<QRgb*>(img.scanLine(y));
      for (int x = 0; x < width; ++x)
        if (dn.row(int64_t(y) * width + x).maxCoeff() >= saturation_dn) line[x] = red;
    }
  }
  camera_view_->setImage(img);
  std::vector<std::vector<int>> bins;
  for (int c = 0; c < channels; ++c)
    bins.push_back(Histogram(dn.data() + int64_t(c) * dn.rows(), dn.rows(), 1, max_dn, 128));
  histogram_->setHistogram(std::move(bins), max_dn, saturation_dn, note);
  // The 99.5% quantile of the brightest channel, for auto exposure.
  std::vector<double> peak(size_t(dn.rows()));
  for (int64_t r = 0; r < dn.rows(); ++r) peak[size_t(r)] = dn.row(r).maxCoeff();
  if (!peak.empty()) {
    const size_t k = size_t(0.995 * double(peak.size() - 1));
    std::nth_element(peak.begin(), peak.begin() + std::ptrdiff_t(k), peak.end());
    last_high_fraction_ = std::max(0.0, (peak[k] - dark) / (max_dn - dark));
  }
}

void PreviewPanel::showPattern(const core::Image& pattern, int width, int height) {
  ToneMapping drive;
  drive.curve = ToneCurve::kLinear;
  drive.srgb = false;
  pattern_view_->setImage(ToQImage(pattern, width, height, drive));
}

void PreviewPanel::showHdr(const core::Image& value, int width, int height, double white,
                           const QString& note) {
  ToneMapping tm;
  tm.curve = ToneCurve::kReinhard;
  tm.white = white;
  QImage img = ToQImage(value, width, height, tm);
  // Over the white level: what a single exposure at this setting would clip.
  if (saturation_check_->isChecked()) {
    const QRgb red = SaturationColour().rgb();
    for (int y = 0; y < height; ++y) {
      auto* line = reinterpret_cast<QRgb*>(img.scanLine(y));
      for (int x = 0; x < width; ++x)
        if (value.row(int64_t(y) * width + x).maxCoeff() >= white) line[x] = red;
    }
  }
  camera_view_->setImage(img);
  std::vector<std::vector<int>> bins;
  const double top = std::max(white, value.maxCoeff() > 0 ? value.maxCoeff() : 1e-300);
  for (int c = 0; c < value.cols(); ++c)
    bins.push_back(Histogram(value.data() + int64_t(c) * value.rows(), value.rows(), 1, top, 128));
  histogram_->setHistogram(std::move(bins), top, white, note);
  // For auto exposure: the 99.5% quantile against the white level.
  last_high_fraction_ = WhiteReference(value) / white;
}

void PreviewPanel::showCapture(std::shared_ptr<const core::CaptureFrame> frame) {
  if (!frame || !engine_mode_) return;
  const int w = frame->width, h = frame->height;
  showPattern(frame->pattern, w, h);
  const core::CameraModelOptions o = source_ ? source_->camera() : core::CameraModelOptions{};
  if (hdr_check_->isChecked()) {
    // Engine patterns range from floodlight to single rays: each is shown at its own white.
    showHdr(frame->value, w, h, WhiteReference(frame->value), tr("HDR radiance, linear"));
  } else {
    // What the camera would record at the preview exposure and gain (noise-free).
    const double e_per_dn = o.gain_e_per_dn / gain();
    const core::Image dn =
        (frame->value.array().max(0.0) * (o.sensitivity_e_per_unit_us * exposure() / e_per_dn) +
         o.dark_level_dn)
            .min(double(o.max_dn()))
            .matrix();
    showDn(dn, w, h, int(dn.cols()), o.dark_level_dn, o.max_dn(), o.saturation_dn(),
           tr("as recorded at the preview exposure"));
  }
  camera_view_->setCaption(tr("Camera \u00b7 engine capture %1 \u00b7 HDR").arg(frame->index + 1));
  ++frames_shown_;
  emit frameShown();
}

void PreviewPanel::loadSettings(QSettings& s) {
  setExposure(s.value(QStringLiteral("preview/exposure_us"), 10000.0).toDouble());
  setGain(s.value(QStringLiteral("preview/gain"), 1.0).toDouble());
  const int p =
      pattern_combo_->findData(s.value(QStringLiteral("preview/pattern"), int(kFloodlit)).toInt());
  if (p >= 0) pattern_combo_->setCurrentIndex(p);
  saturation_check_->setChecked(s.value(QStringLiteral("preview/saturation"), true).toBool());
  hdr_check_->setChecked(s.value(QStringLiteral("preview/hdr"), true).toBool());
  choosePattern();
}

void PreviewPanel::saveSettings(QSettings& s) const {
  s.setValue(QStringLiteral("preview/exposure_us"), exposure());
  s.setValue(QStringLiteral("preview/gain"), gain());
  s.setValue(QStringLiteral("preview/pattern"), pattern_combo_->currentData());
  s.setValue(QStringLiteral("preview/saturation"), saturation_check_->isChecked());
  s.setValue(QStringLiteral("preview/hdr"), hdr_check_->isChecked());
}

}  // namespace sp::ui
