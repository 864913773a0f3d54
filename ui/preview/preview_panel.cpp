#include "ui/preview/preview_panel.h"

#include <QCheckBox>
#include <QComboBox>
#include <QDoubleSpinBox>
#include <QGridLayout>
#include <QLabel>
#include <QPushButton>
#include <QSettings>
#include <QSlider>
#include <QSpinBox>
#include <QVBoxLayout>
#include <algorithm>
#include <chrono>
#include <cmath>

#include "core/engine/relit_error.h"
#include "ui/image/image_view.h"
#include "ui/image/palette.h"
#include "ui/image/tone_map.h"
#include "ui/preview/histogram_widget.h"

#if defined(SP_UI_HAVE_HW)
#include "ui/devices/device_lease.h"
#include "ui/preview/device_preview.h"
#include "ui/preview/preview_projector.h"
#endif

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

// The gain slider: the lab camera's 0 .. 24 dB in steps of 1, a hardware camera's range in 100
// steps.
constexpr int kDeviceGainSteps = 100;

double SteadySeconds() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

}  // namespace

PreviewPanel::PreviewPanel(QWidget* parent) : QWidget(parent) {
  RegisterMetaTypes();
  buildUi();
  controller_ = std::make_unique<PreviewController>([this](std::shared_ptr<const PreviewFrame> f) {
    if (live_slot_.Put(std::move(f))) PostTo(this, [this] { deliverLive(); });
  });
#if defined(SP_UI_HAVE_HW)
  projector_ = new PreviewProjector(this);
  connect(projector_, &PreviewProjector::statusChanged, this, [this] { updateLabels(); });
  device_ = std::make_unique<DeviceCameraPreview>(
      [this](std::shared_ptr<const DevicePreviewFrame> f) {
        if (device_slot_.Put(std::move(f))) PostTo(this, [this] { deliverDevice(); });
        else ++gui_replaced_;  // counted on the camera's thread, read on the GUI's: a statistic
      },
      [this](const DevicePreviewStatus& st) {
        PostTo(this, [this, st] { onDeviceStatus(st); });
      });
  // While an acquisition, a calibration, a validation or the checklist holds the devices, the
  // preview lets go of them; it takes them back after.
  lease_holder_ =
      DeviceLease::AddHolder([this] { releaseDevices(); }, [this] { resumeDevices(); });
#endif
  applySettings();
  controller_->SetLive(true);
}

PreviewPanel::~PreviewPanel() {
#if defined(SP_UI_HAVE_HW)
  DeviceLease::RemoveHolder(lease_holder_);
#endif
  device_.reset();
  controller_.reset();
}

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
  for (PreviewPatternKind k : PreviewPatternKinds())
    pattern_combo_->addItem(PreviewPatternName(k), int(k));
  pattern_combo_->setToolTip(tr("What the projector shows while the camera runs live"));
  gray_bit_ = new QSpinBox(this);
  gray_bit_->setRange(1, 16);
  gray_bit_->setPrefix(tr("bit "));
  gray_bit_->setToolTip(tr("The Gray code's bit: 1 is the coarsest (one stripe per half)"));
  gray_bit_->setVisible(false);
  auto* pattern_row = new QHBoxLayout;
  pattern_row->addWidget(pattern_combo_, 1);
  pattern_row->addWidget(gray_bit_);
  grid->addLayout(pattern_row, 2, 1, 1, 2);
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
  buildDeviceControls(grid, 4);
  grid->setColumnStretch(1, 1);
  root->addLayout(grid);

  connect(exposure_slider_, &QSlider::valueChanged, this, [this] { applySettings(); });
  connect(gain_slider_, &QSlider::valueChanged, this, [this] { applySettings(); });
  connect(pattern_combo_, &QComboBox::activated, this, [this] { choosePattern(); });
  connect(gray_bit_, &QSpinBox::valueChanged, this, [this] { choosePattern(); });
  connect(live_check_, &QCheckBox::toggled, this, [this](bool on) { setLive(on); });
  connect(hdr_check_, &QCheckBox::toggled, this, [this] { applySettings(); });
  connect(auto_button_, &QPushButton::clicked, this, &PreviewPanel::autoExposure);
  updateLabels();
}

void PreviewPanel::setSource(std::shared_ptr<const AcquisitionSource> source) {
  source_ = std::move(source);
  controller_->SetSource(source_);
  choosePattern();
  if (source_ && !device_mode_ && !engine_mode_)
    status_->setText(tr("Live camera \u00b7 virtual lab \u00b7 %1")
                         .arg(QString::fromStdString(source_->spec().Label())));
}

void PreviewPanel::setPaintedPattern(std::shared_ptr<const core::Image> painted) {
  painted_ = std::move(painted);
  if (pattern().kind == PreviewPatternKind::kPainted) choosePattern();
}

PreviewPatternChoice PreviewPanel::pattern() const {
  PreviewPatternChoice c;
  c.kind = PreviewPatternKind(pattern_combo_->currentData().toInt());
  c.gray_bit = gray_bit_->value() - 1;
  return c;
}

void PreviewPanel::setPattern(PreviewPatternKind kind, int gray_bit) {
  const int i = pattern_combo_->findData(int(kind));
  if (i < 0) return;
  {
    const QSignalBlocker block(gray_bit_);
    gray_bit_->setValue(gray_bit + 1);
  }
  pattern_combo_->setCurrentIndex(i);
  choosePattern();
}

void PreviewPanel::choosePattern() {
  const PreviewPatternChoice choice = pattern();
  gray_bit_->setVisible(choice.kind == PreviewPatternKind::kGrayCode);
  if (device_mode_) {
    updateProjector();
    return;
  }
  if (!source_) return;
  const int w = source_->width(), h = source_->height();
  gray_bit_->setMaximum(std::max(1, GrayCodeBits(w)));
  core::Image p = PreviewPattern(choice, w, h, painted_.get(), w, h);
  if (!engine_mode_) showPattern(p, w, h);
  controller_->SetPattern(std::move(p));
}

void PreviewPanel::setEngineMode(bool engine) {
  engine_mode_ = engine;
  controller_->SetLive(!engine && !device_mode_ && live_check_->isChecked());
  live_slot_.Clear();
  device_slot_.Clear();
  if (device_mode_) {
    applyDeviceState();
    if (engine) status_->setText(tr("Acquisition: showing the engine's captures"));
    return;
  }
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
  controller_->SetLive(live && !engine_mode_ && !device_mode_);
  if (device_mode_) applyDeviceState();
}

void PreviewPanel::setHdr(bool hdr) { hdr_check_->setChecked(hdr); }

void PreviewPanel::setExposure(double exposure_us) {
  exposure_slider_->setValue(ExposureToSlider(exposure_us));
}
double PreviewPanel::exposure() const { return SliderToExposure(exposure_slider_->value()); }

void PreviewPanel::setGain(double gain) {
  if (device_mode_) {
    const double span = gain_max_ - gain_min_;
    gain_slider_->setValue(span > 0 ? int(std::lround((gain - gain_min_) / span * kDeviceGainSteps))
                                    : 0);
    return;
  }
  gain_slider_->setValue(static_cast<int>(std::lround(20 * std::log10(std::max(1.0, gain)))));
}

double PreviewPanel::gain() const {
  if (device_mode_)
    return gain_min_ + (gain_max_ - gain_min_) * gain_slider_->value() / kDeviceGainSteps;
  return std::pow(10.0, gain_slider_->value() / 20.0);
}

void PreviewPanel::applySettings() {
  PreviewSettings s;
  s.exposure_us = exposure();
  s.gain = device_mode_ ? 1 : gain();
  s.hdr = hdr_check_->isChecked();
  controller_->SetSettings(s);
  if (device_mode_) {
    applyDeviceState();
    emit exposureChosen(exposure());
  }
  updateLabels();
}

void PreviewPanel::updateLabels() {
  exposure_label_->setText(FormatExposure(exposure()));
  if (device_mode_)
    gain_label_->setText(gain_max_ > gain_min_ ? QString::number(gain(), 'g', 3) : tr("none"));
  else
    gain_label_->setText(tr("%1 dB").arg(gain_slider_->value()));
  if (device_mode_ && !engine_mode_) {
    QString text = device_status_;
#if defined(SP_UI_HAVE_HW)
    if (!projector_->status().isEmpty())
      text += QStringLiteral("\n") + projector_->status();
#endif
    status_->setText(text);
  }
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

void PreviewPanel::buildDeviceControls(QGridLayout* grid, int row) {
  device_row_ = new QWidget(this);
  auto* line = new QHBoxLayout(device_row_);
  line->setContentsMargins(0, 0, 0, 0);
  format_combo_ = new QComboBox(device_row_);
  format_combo_->setToolTip(tr("The camera's pixel format (those it offers that symphoto reads)"));
  rate_spin_ = new QDoubleSpinBox(device_row_);
  rate_spin_->setSuffix(tr(" fps"));
  rate_spin_->setDecimals(1);
  rate_spin_->setToolTip(tr("The camera's frame rate while it streams"));
  raw_check_ = new QCheckBox(tr("Raw"), device_row_);
  raw_check_->setToolTip(tr("Show a colour camera's Bayer mosaic as it comes (not demosaiced)"));
  line->addWidget(format_combo_, 1);
  line->addWidget(rate_spin_);
  line->addWidget(raw_check_);
  grid->addWidget(device_row_, row, 0, 1, 3);
  stats_label_ = new QLabel(this);
  stats_label_->setWordWrap(true);
  stats_label_->setToolTip(
      tr("Frames the camera delivered; those it numbered but never delivered (lost by the camera "
         "or its link); those replaced by newer ones before they were shown (the newest frame "
         "wins); and the median delay from a frame's arrival to its display"));
  grid->addWidget(stats_label_, row + 1, 0, 1, 3);
  device_row_->setVisible(false);
  stats_label_->setVisible(false);
  connect(format_combo_, &QComboBox::activated, this, [this] { applyDeviceState(); });
  connect(rate_spin_, &QDoubleSpinBox::editingFinished, this, [this] { applyDeviceState(); });
  connect(raw_check_, &QCheckBox::toggled, this, [this] { applyDeviceState(); });
}

void PreviewPanel::setDevices(const DeviceChoice& devices) {
  // The preview's own exposure, come back through the devices panel (exposureChosen): the
  // camera has it already, and nothing else changed (no new pattern for the projector).
  DeviceChoice others = devices;
  others.exposure_us = devices_.exposure_us;
  if (device_mode_ && others == devices_) {
    devices_ = devices;
    return;
  }
  const bool was = device_mode_;
  devices_ = devices;
#if defined(SP_UI_HAVE_HW)
  device_mode_ = !devices.virtual_lab();
#else
  device_mode_ = false;
#endif
  device_row_->setVisible(device_mode_);
  stats_label_->setVisible(device_mode_);
  controller_->SetLive(!engine_mode_ && !device_mode_ && live_check_->isChecked());
  if (was != device_mode_) {
    if (device_mode_) {
      // A camera streams by default; its HDR (a bracket per frame) is asked for.
      const QSignalBlocker block(hdr_check_);
      hdr_check_->setChecked(false);
    }
    last_device_frame_.reset();
    latencies_ms_.clear();
    camera_view_->setImage(QImage());
    hdr_check_->setToolTip(
        device_mode_ ? tr("HDR captures through the rig's bracket and merge (a few a second)")
                     : tr("HDR captures of the virtual lab, tone-mapped (off: single exposures "
                          "at the chosen exposure and gain, as the sensor records them)"));
  }
  if (device_mode_) {
    gain_slider_->setRange(0, kDeviceGainSteps);
    applyDeviceState();
    updateProjector();
    emit exposureChosen(exposure());
  } else {
    gain_slider_->setRange(0, 24);
#if defined(SP_UI_HAVE_HW)
    device_->Close();
    projector_->release();
#endif
    device_status_.clear();
    setSource(source_);
  }
  updateLabels();
}

void PreviewPanel::applyDeviceState() {
#if defined(SP_UI_HAVE_HW)
  if (!device_mode_) return;
  const bool hold = engine_mode_ || devices_released_;
  if (hold) {
    releaseDevices();
    devices_released_ = DeviceLease::held() > 0;
    return;
  }
  DevicePreviewSettings s;
  s.exposure_us = exposure();
  s.gain = gain_max_ > gain_min_ ? gain() : -1;
  s.pixel_format = format_combo_->currentText().toStdString();
  s.frame_rate = rate_spin_->isEnabled() ? rate_spin_->value() : 0;
  s.demosaic = !raw_check_->isChecked();
  s.hdr = hdr_check_->isChecked();
  device_->SetSettings(s);
  device_->SetLive(live_check_->isChecked());
  device_->Open(devices_.camera.toStdString());
  updateProjector();
#endif
}

void PreviewPanel::releaseDevices() {
#if defined(SP_UI_HAVE_HW)
  devices_released_ = true;
  // Synchronously: whoever takes the lease opens the devices right after.
  device_->CloseAndWait(5.0);
  projector_->release();
  device_slot_.Clear();
  if (device_mode_) {
    device_status_ = tr("The devices are in use (an acquisition, a calibration or a check): "
                        "the preview resumes after.");
    updateLabels();
  }
#endif
}

void PreviewPanel::resumeDevices() {
  devices_released_ = false;
  // Queued: the lease is returned while its owner is being destroyed.
  QMetaObject::invokeMethod(this, [this] { applyDeviceState(); }, Qt::QueuedConnection);
}

void PreviewPanel::updateProjector() {
#if defined(SP_UI_HAVE_HW)
  if (!device_mode_ || devices_released_ || engine_mode_) return;
  projector_->setScreen(devices_.screen);
  const int rays_w = source_ ? source_->width() : 0, rays_h = source_ ? source_->height() : 0;
  projector_->setPattern(pattern(), painted_, rays_w, rays_h);
  gray_bit_->setMaximum(std::max(1, GrayCodeBits(std::max(1, projector_->width()))));
  projector_->setActive(live_check_->isChecked());
  const int w = projector_->width(), h = projector_->height();
  if (w > 0 && h > 0 && projector_->shown().rows() == int64_t(w) * h)
    showPattern(projector_->shown(), w, h);
  updateLabels();
#endif
}

void PreviewPanel::onDeviceStatus(const DevicePreviewStatus& st) {
#if defined(SP_UI_HAVE_HW)
  if (!device_mode_ || devices_released_) return;
  QString text;
  using State = DevicePreviewStatus::State;
  const QString message = QString::fromStdString(st.message);
  switch (st.state) {
    case State::kLive:
      text = tr("Live camera \u00b7 %1").arg(message);
      break;
    case State::kLost:
      text = tr("Preview paused: %1").arg(message);
      camera_view_->setCaption(tr("Camera \u00b7 paused"));
      break;
    default:
      text = message;
      break;
  }
  for (const std::string& n : st.notes) text += QStringLiteral("\n") + QString::fromStdString(n);
  device_status_ = text;
  if (st.state == State::kLive || st.state == State::kHeld) {
    // The camera's ranges and what it applied, without sending them back.
    const QSignalBlocker b1(format_combo_), b2(rate_spin_), b3(gain_slider_);
    const QString current = QString::fromStdString(st.pixel_format);
    format_combo_->clear();
    for (hw::PixelFormat f : st.caps.pixel_formats)
      format_combo_->addItem(QString::fromStdString(hw::PixelFormatName(f)));
    format_combo_->setCurrentIndex(std::max(0, format_combo_->findText(current)));
    rate_spin_->setEnabled(st.caps.has_frame_rate);
    if (st.caps.has_frame_rate) {
      rate_spin_->setRange(st.caps.frame_rate_min, st.caps.frame_rate_max);
      rate_spin_->setValue(st.frame_rate);
    }
    const bool gain_known = gain_max_ > gain_min_;
    gain_min_ = st.caps.has_gain ? st.caps.gain_min : 0;
    gain_max_ = st.caps.has_gain ? st.caps.gain_max : 0;
    gain_slider_->setEnabled(st.caps.has_gain);
    if (!gain_known && st.caps.has_gain) setGain(st.gain);
    exposure_slider_->setToolTip(
        tr("Exposure time, 10 \u00b5s to 1 s (logarithmic), within the camera's %1 .. %2; "
           "acquisitions on these devices take it as their bracket's base exposure")
            .arg(FormatExposure(st.caps.exposure_min_us), FormatExposure(st.caps.exposure_max_us)));
  }
  // The hardware layer's virtual camera brings its own projector.
  projector_->setSimulated(st.simulated_projector);
  updateProjector();
  updateLabels();
  emit deviceStatusChanged(device_status_);
#else
  (void)st;
#endif
}

void PreviewPanel::deliverDevice() {
#if defined(SP_UI_HAVE_HW)
  std::optional<std::shared_ptr<const DevicePreviewFrame>> f = device_slot_.Take();
  if (!f || !device_mode_ || engine_mode_ || devices_released_) return;
  const DevicePreviewFrame& frame = **f;
  last_device_frame_ = *f;
  QString what;
  if (frame.hdr.size() > 0) {
    showHdr(frame.hdr, frame.width, frame.height, frame.white, tr("HDR radiance, linear"));
    what = tr("HDR");
  } else if (frame.frame) {
    const hw::Frame& raw = *frame.frame;
    const int64_t n = int64_t(raw.width) * raw.height;
    const double full = raw.full_scale() > 0 ? raw.full_scale() : 1;
    core::Image dn(n, raw.channels);
    for (int64_t r = 0; r < n; ++r)
      for (int c = 0; c < raw.channels; ++c)
        dn(r, c) = std::round(double(raw.pixels[size_t(r) * size_t(raw.channels) + size_t(c)]) * full);
    const double pct = dn.size() ? 100.0 * double(frame.saturated) / double(dn.size()) : 0;
    showDn(dn, raw.width, raw.height, raw.channels, 0, full, full,
           frame.saturated > 0 ? tr("%1 % saturated").arg(pct, 0, 'f', 2) : tr("no saturation"));
    what = QString::fromStdString(hw::PixelFormatName(raw.format)) +
           (raw.cfa != hw::Cfa::kNone ? tr(" raw") : QString());
  } else {
    return;
  }
  const double latency = 1000 * (SteadySeconds() - frame.received_s);
  latencies_ms_.push_back(latency);
  if (latencies_ms_.size() > 30) latencies_ms_.erase(latencies_ms_.begin());
  camera_view_->setCaption(tr("Camera \u00b7 %1 \u00b7 %2 \u00b7 frame %3")
                               .arg(FormatExposure(frame.exposure_us), what)
                               .arg(frame.index));
  stats_label_->setText(tr("Frame %1 \u00b7 lost %2 \u00b7 replaced %3 \u00b7 shown %4 ms after "
                           "arrival")
                            .arg(frame.index + 1)
                            .arg(frame.device_gaps)
                            .arg(frame.replaced + gui_replaced_.load())
                            .arg(displayLatencyMs(), 0, 'f', 1));
  ++frames_shown_;
  emit frameShown();
#endif
}

QString PreviewPanel::deviceStatus() const { return device_status_; }

double PreviewPanel::displayLatencyMs() const {
  if (latencies_ms_.empty()) return -1;
  std::vector<double> v = latencies_ms_;
  std::nth_element(v.begin(), v.begin() + std::ptrdiff_t(v.size() / 2), v.end());
  return v[v.size() / 2];
}

void PreviewPanel::setPixelFormat(const QString& format) {
  const int i = format_combo_->findText(format);
  if (i >= 0) format_combo_->setCurrentIndex(i);
  applyDeviceState();
}

void PreviewPanel::setFrameRate(double frames_per_s) {
  rate_spin_->setValue(frames_per_s);
  applyDeviceState();
}

void PreviewPanel::setRaw(bool raw) { raw_check_->setChecked(raw); }

void PreviewPanel::loadSettings(QSettings& s) {
  setExposure(s.value(QStringLiteral("preview/exposure_us"), 10000.0).toDouble());
  setGain(s.value(QStringLiteral("preview/gain"), 1.0).toDouble());
  const int p = pattern_combo_->findData(
      s.value(QStringLiteral("preview/pattern"), int(PreviewPatternKind::kFloodlit)).toInt());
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
