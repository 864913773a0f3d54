#include "ui/acquisition/acquisition_panel.h"

#include <QFileInfo>
#include <QGroupBox>
#include <QHBoxLayout>
#include <QLabel>
#include <QProgressBar>
#include <QPushButton>
#include <QSettings>
#include <QTimer>
#include <QVBoxLayout>
#include <cmath>
#include <exception>

#include "core/eval/acquisition_report.h"
#include "ui/acquisition/error_chart.h"
#include "ui/acquisition/level_table_model.h"
#include "ui/acquisition/levels_view.h"
#include "ui/devices/rig_measurement.h"
#include "ui/session/session_settings.h"
#include "ui/validation/validation_text.h"

namespace sp::ui {

namespace {

QString Clock(double s) {
  if (!(s >= 0) || !std::isfinite(s)) return QStringLiteral("\u2013");
  const int64_t t = static_cast<int64_t>(std::lround(s));
  if (t >= 3600)
    return QString::asprintf("%lld:%02lld:%02lld", static_cast<long long>(t / 3600),
                             static_cast<long long>(t / 60 % 60), static_cast<long long>(t % 60));
  return QString::asprintf("%lld:%02lld", static_cast<long long>(t / 60),
                           static_cast<long long>(t % 60));
}

QString RigTime(double s) {
  if (s < 120) return QString::number(s, 'f', 1) + QStringLiteral(" s");
  if (s < 7200) return QString::number(s / 60, 'f', 1) + QStringLiteral(" min");
  return QString::number(s / 3600, 'f', 2) + QStringLiteral(" h");
}

}  // namespace

AcquisitionPanel::AcquisitionPanel(QWidget* parent) : QWidget(parent) {
  RegisterMetaTypes();
  rig_opener_ = OpenRigForAcquisition;
  session_ = new AcquisitionSession(this);
  levels_ = new LevelsView(this);
  levels_->hide();
  rebuild_timer_ = new QTimer(this);
  rebuild_timer_->setSingleShot(true);
  rebuild_timer_->setInterval(400);
  connect(rebuild_timer_, &QTimer::timeout, this, &AcquisitionPanel::rebuildSource);
  buildUi();
  connect(session_, &AcquisitionSession::started, this, &AcquisitionPanel::onStarted);
  connect(session_, &AcquisitionSession::levelFinished, this, &AcquisitionPanel::onLevel);
  connect(session_, &AcquisitionSession::progressed, this, &AcquisitionPanel::onProgress);
  connect(session_, &AcquisitionSession::finished, this, &AcquisitionPanel::onFinished);
  connect(session_, &AcquisitionSession::deviceFault, this, &AcquisitionPanel::onDeviceFault);
  connect(session_, &AcquisitionSession::pausedChanged, this, [this](bool paused) {
    pause_button_->setText(paused ? tr("Resume") : tr("Pause"));
    progress_label_->setText(paused ? tr("Paused between patterns") : progress_label_->text());
  });
  connect(session_, &AcquisitionSession::failed, this, [this](const QString& m) {
    summary_label_->setText(m);
    emit statusMessage(m);
  });
  updateEnabled();
}

AcquisitionPanel::~AcquisitionPanel() = default;

void AcquisitionPanel::buildUi() {
  auto* root = new QVBoxLayout(this);
  root->setContentsMargins(6, 6, 6, 6);
  root->setSpacing(8);

  source_form_ = new SourceForm(this);
  root->addWidget(source_form_);
  method_form_ = new MethodForm(this);
  root->addWidget(method_form_);
  auto* run_box = new QGroupBox(tr("Run"), this);
  auto* rl = new QVBoxLayout(run_box);
  auto* buttons = new QHBoxLayout;
  start_button_ = new QPushButton(tr("Start"), run_box);
  start_button_->setObjectName(QStringLiteral("startButton"));
  start_button_->setDefault(true);
  pause_button_ = new QPushButton(tr("Pause"), run_box);
  cancel_button_ = new QPushButton(tr("Cancel"), run_box);
  buttons->addWidget(start_button_);
  buttons->addWidget(pause_button_);
  buttons->addWidget(cancel_button_);
  rl->addLayout(buttons);
  progress_ = new QProgressBar(run_box);
  progress_->setRange(0, 1);
  progress_->setValue(0);
  progress_->setTextVisible(true);
  progress_->setFormat(tr("idle"));
  rl->addWidget(progress_);
  progress_label_ = new QLabel(run_box);
  progress_label_->setWordWrap(true);
  rl->addWidget(progress_label_);
  fault_label_ = new QLabel(run_box);
  fault_label_->setObjectName(QStringLiteral("faultLabel"));
  fault_label_->setWordWrap(true);
  fault_label_->setTextInteractionFlags(Qt::TextSelectableByMouse);
  fault_label_->setStyleSheet(QStringLiteral("color: #b35c00; font-weight: bold;"));
  fault_label_->hide();
  rl->addWidget(fault_label_);
  summary_label_ = new QLabel(run_box);
  summary_label_->setWordWrap(true);
  summary_label_->setTextInteractionFlags(Qt::TextSelectableByMouse);
  rl->addWidget(summary_label_);
  validation_label_ = new QLabel(run_box);
  validation_label_->setWordWrap(true);
  validation_label_->setTextInteractionFlags(Qt::TextSelectableByMouse);
  validation_label_->setToolTip(
      tr("The error estimated from the validation captures (the worst class of light), a 90% "
         "interval, the error a perfect result would show on these noisy captures, and the true "
         "error where the scene has ground truth; per class in the Validation tab"));
  validation_label_->hide();
  rl->addWidget(validation_label_);
  root->addWidget(run_box);
  auto* open_session = new QPushButton(tr("Open a saved session\u2026"), this);
  open_session->setToolTip(
      tr("Open a tensor file (.h5) saved earlier, with the scene it was measured from"));
  connect(open_session, &QPushButton::clicked, this, &AcquisitionPanel::openSessionRequested);
  root->addWidget(open_session);
  root->addStretch(1);

  connect(start_button_, &QPushButton::clicked, this, &AcquisitionPanel::start);
  connect(pause_button_, &QPushButton::clicked, this, &AcquisitionPanel::togglePause);
  connect(cancel_button_, &QPushButton::clicked, this, &AcquisitionPanel::cancel);
  connect(source_form_, &SourceForm::changed, this, &AcquisitionPanel::formChanged);
}

SourceSpec AcquisitionPanel::sourceSpec() const {
  SourceSpec s = source_form_->spec();
  // The Devices dock's calibration, on the virtual lab: its mirror-array rig sees only the 3 x 3
  // light field.
  if (devices_.virtual_lab() && s.kind == SourceKind::kScene && s.scene == "lightfield-3x3")
    s.calibration = devices_.calibration.toStdString();
  return s;
}

QString AcquisitionPanel::sourceText() const {
  if (!source_) return QString();
  QString text = QString::fromStdString(source_->description());
  if (devices_.virtual_lab() && !devices_.calibration.isEmpty() && !source_->calibrated())
    text += tr(" (the calibration %1 is not used: the virtual lab's mirror-array rig sees only "
               "lightfield-3x3)")
                .arg(QFileInfo(devices_.calibration).fileName());
  return text;
}

void AcquisitionPanel::setSourceSpec(const SourceSpec& s) {
  source_form_->setSpec(s);
  formChanged();
}

core::RunOptions AcquisitionPanel::runOptions() const { return method_form_->runOptions(); }

void AcquisitionPanel::setMethod(core::Method method) { method_form_->setMethod(method); }

void AcquisitionPanel::setTolerance(double tolerance) { method_form_->setTolerance(tolerance); }

void AcquisitionPanel::setMaxLevels(int levels) { method_form_->setMaxLevels(levels); }

void AcquisitionPanel::setValidationCaptures(int captures) {
  method_form_->setValidationCaptures(captures);
}

QString AcquisitionPanel::validationText() const {
  return validation_label_->isHidden() ? QString() : validation_label_->text();
}

void AcquisitionPanel::setPace(double pace) { method_form_->setPace(pace); }

void AcquisitionPanel::formChanged() {
  updateEnabled();
  if (loading_settings_) return;
  if (source_ && source_->spec() == sourceSpec()) return;
  rebuild_timer_->start();
}

void AcquisitionPanel::rebuildSource() {
  rebuild_timer_->stop();
  const SourceSpec spec = sourceSpec();
  if (source_ && source_->spec() == spec && !building_) {
    emit sourceReady(source_);
    return;
  }
  source_.reset();
  building_ = true;
  source_form_->setStatus(tr("Building %1\u2026").arg(QString::fromStdString(spec.Label())));
  updateEnabled();
  builder_.Submit([this, spec](uint64_t gen) {
    std::shared_ptr<const AcquisitionSource> s;
    QString error;
    try {
      s = AcquisitionSource::Build(spec);
    } catch (const std::exception& e) {
      error = QString::fromStdString(e.what());
    }
    PostTo(this, [this, gen, s, error] {
      if (builder_.IsStale(gen)) return;
      building_ = false;
      source_ = s;
      if (!s) {
        source_form_->setStatus(error);
        start_when_ready_ = false;
        updateEnabled();
        emit sourceFailed(error);
        emit statusMessage(error);
        return;
      }
      source_form_->setStatus(sourceText());
      updateEnabled();
      emit sourceReady(s);
      if (start_when_ready_) {
        start_when_ready_ = false;
        start();
      }
    });
  });
}

void AcquisitionPanel::updateEnabled() {
  const bool run = session_ && session_->running();
  start_button_->setEnabled(!run && !building_);
  pause_button_->setEnabled(run);
  cancel_button_->setEnabled(run);
  // The scene and the method are fixed while a run goes on.
  source_form_->setEnabled(!run);
  method_form_->setEnabled(!run);
}

void AcquisitionPanel::setDevices(const DeviceChoice& devices) {
  devices_ = devices;
  if (devices_.virtual_lab()) {
    source_form_->setStatus(sourceText());
    formChanged();  // the calibration is part of what to measure
  } else if (devices_.calibration.isEmpty()) {
    source_form_->setStatus(
        tr("Acquisitions run on the devices (camera %1), at the size above; the scene is what "
           "the camera sees.")
            .arg(devices_.camera));
  } else {
    source_form_->setStatus(
        tr("Acquisitions run on the devices (camera %1) in the ray space of the calibration %2 "
           "(its size, not the one above); the scene is what the camera sees.")
            .arg(devices_.camera, QFileInfo(devices_.calibration).fileName()));
  }
}

void AcquisitionPanel::startOnRig(const core::RunOptions& o) {
  RigMeasurement rig;
  try {
    const SourceSpec spec = source_form_->spec();
    rig = rig_opener_(devices_, spec.width, spec.height);
  } catch (const std::exception& e) {
    const QString m = tr("Cannot start on the devices: %1").arg(QString::fromStdString(e.what()));
    summary_label_->setText(m);
    emit statusMessage(m);
    return;
  }
  levels_->model()->clear();
  run_time_s_ = 0;
  const std::string label = rig.label;
  const QString method = QString::fromLatin1(core::MethodName(o.method.method));
  if (session_->start(std::move(rig), o, fault_options_))
    levels_->chart()->beginRun(
        QStringLiteral("%1 \u00b7 %2").arg(method, QString::fromStdString(label)), method);
  updateEnabled();
}

void AcquisitionPanel::start() {
  if (session_->running()) return;
  core::RunOptions o = runOptions();
  try {
    o.Check();
  } catch (const std::invalid_argument& e) {
    summary_label_->setText(tr("Bad option: %1").arg(QString::fromStdString(e.what())));
    return;
  }
  if (!devices_.virtual_lab()) {
    startOnRig(o);
    return;
  }
  if (!source_ || source_->spec() != sourceSpec()) {
    start_when_ready_ = true;
    if (!building_ || rebuild_timer_->isActive()) rebuildSource();
    summary_label_->setText(tr("Building the scene; the acquisition starts when it is ready."));
    return;
  }
  levels_->model()->clear();
  run_time_s_ = 0;
  const QString method = QString::fromLatin1(core::MethodName(o.method.method));
  if (session_->start(source_, o)) {
    levels_->chart()->beginRun(
        QStringLiteral("%1 \u00b7 %2").arg(method, QString::fromStdString(source_->spec().Label())),
        method);
  }
  updateEnabled();
}

void AcquisitionPanel::setRigOpener(RigOpener opener) {
  rig_opener_ = opener ? std::move(opener) : RigOpener(OpenRigForAcquisition);
}

QString AcquisitionPanel::faultMessage() const {
  return session_->pausedByFault() ? fault_label_->text() : QString();
}

void AcquisitionPanel::togglePause() {
  if (session_->pausedByFault())
    session_->resume();  // tries the capture again now
  else if (session_->paused())
    session_->resume();
  else
    session_->pause();
}

void AcquisitionPanel::cancel() { session_->cancel(); }

void AcquisitionPanel::onStarted(const QString& description) {
  progress_->setRange(0, 0);  // busy until the first pattern reports
  progress_->setFormat(tr("level 0 \u00b7 floodlit image"));
  progress_label_->setText(tr("Running %1").arg(description));
  summary_label_->clear();
  validation_label_->clear();
  validation_label_->hide();
  fault_label_->clear();
  fault_label_->hide();
  pause_button_->setText(tr("Pause"));
  updateEnabled();
  emit runStarted();
  emit statusMessage(tr("Acquisition started: %1").arg(description));
}

void AcquisitionPanel::onLevel(const core::LevelStats& s) {
  levels_->model()->appendLevel(s);
  run_time_s_ += s.capture_s + s.engine_s;
  levels_->chart()->addLevel(std::max(run_time_s_, 1e-3), s);
}

void AcquisitionPanel::onProgress(const core::RunProgress& p) {
  if (p.validating) {
    progress_->setRange(0, static_cast<int>(std::max<int64_t>(1, p.level_patterns)));
    progress_->setValue(static_cast<int>(p.pattern));
    progress_->setFormat(tr("validation \u00b7 capture %1 / %2 \u00b7 ETA %3")
                             .arg(p.pattern)
                             .arg(p.level_patterns)
                             .arg(Clock(p.eta_s)));
  } else if (p.level_patterns > 0) {
    progress_->setRange(0, static_cast<int>(std::min<int64_t>(p.level_patterns, 1 << 30)));
    progress_->setValue(static_cast<int>(std::min<int64_t>(p.pattern, 1 << 30)));
    progress_->setFormat(tr("level %1 \u00b7 pattern %2 / %3 \u00b7 ETA %4")
                             .arg(p.level)
                             .arg(p.pattern)
                             .arg(p.level_patterns)
                             .arg(Clock(p.eta_s)));
  }
  if (!session_->paused() && !session_->pausedByFault() && p.validating)
    progress_label_->setText(
        tr("Validating: capturing patterns the run never used \u00b7 elapsed %1 \u00b7 rig "
           "time %2")
            .arg(Clock(p.elapsed_s))
            .arg(RigTime(p.simulated_s)));
  else if (!session_->paused() && !session_->pausedByFault())
    progress_label_->setText(
        tr("ETA of the level %1 \u00b7 elapsed %2 \u00b7 %3 patterns \u00b7 rig time %4")
            .arg(Clock(p.eta_s))
            .arg(Clock(p.elapsed_s))
            .arg(p.patterns_so_far)
            .arg(RigTime(p.simulated_s)));
}

void AcquisitionPanel::onFinished(std::shared_ptr<const core::RunOutcome> o) {
  progress_->setRange(0, 1);
  progress_->setValue(o->error.empty() && !o->cancelled ? 1 : 0);
  progress_->setFormat(!o->error.empty() ? tr("failed")
                       : o->cancelled    ? tr("cancelled")
                                         : tr("done"));
  QString text;
  if (!o->error.empty()) {
    text = tr("The acquisition failed: %1").arg(QString::fromStdString(o->error));
  } else {
    text = QString::fromStdString(core::SummaryLine(o->run.result));
    if (o->cancelled && !o->cancelled_waiting.empty())
      text = tr("Cancelled while waiting for a device: %1. The captures of this run are not kept.")
                 .arg(QString::fromStdString(o->cancelled_waiting));
    else if (o->cancelled)
      text = o->run.result.tensor
                 ? tr("Cancelled; kept the progressive result of the last level: %1").arg(text)
                 : tr("Cancelled; this method keeps no partial result.");
    text += tr(" \u00b7 wall %1").arg(Clock(o->wall_s));
    if (o->run.result.suspect)
      text += tr(". SUSPECT TENSOR: %1").arg(QString::fromStdString(o->run.result.suspect_reason));
  }
  summary_label_->setText(text);
  const QString validation = ValidationSummary(*o);
  validation_label_->setText(validation);
  validation_label_->setVisible(!validation.isEmpty());
  if (!validation.isEmpty()) text += QStringLiteral(" \u00b7 ") + validation;
  fault_label_->clear();
  fault_label_->hide();
  pause_button_->setText(tr("Pause"));
  QString counts = tr("%1 patterns in %2 levels")
                       .arg(levels_->model()->totalPatterns())
                       .arg(levels_->model()->rowCount());
  if (o->validation.captures > 0)
    counts += tr(", then %1 validation captures").arg(o->validation.captures);
  progress_label_->setText(counts);
  updateEnabled();
  emit runFinished(o);
  emit statusMessage(text);
}

void AcquisitionPanel::onDeviceFault(core::FaultEvent event, const core::FaultStatus& s) {
  const QString device = QString::fromStdString(s.device);
  const QString what = QString::fromStdString(s.message);
  switch (event) {
    case core::FaultEvent::kPaused:
    case core::FaultEvent::kStillWaiting: {
      const QString where =
          s.capture >= 0 ? tr("Paused at capture %1: ").arg(s.capture + 1) : tr("Paused: ");
      const QString limit =
          fault_options_.give_up_after_s >= 0
              ? tr(" for up to %1 s").arg(fault_options_.give_up_after_s)
              : QString();
      QString text = where + what + QLatin1Char('\n') +
                     tr("Waiting for the %1 to come back, retrying every %2 s%3. Resume tries "
                        "again now; Cancel ends the run.")
                         .arg(device)
                         .arg(fault_options_.retry_interval_ms / 1000.0)
                         .arg(limit);
      if (event == core::FaultEvent::kStillWaiting)
        text += QLatin1Char(' ') + tr("Waited %1 s, %2 attempt(s).")
                                       .arg(s.waited_s, 0, 'f', 0)
                                       .arg(s.attempts);
      fault_label_->setText(text);
      fault_label_->show();
      pause_button_->setText(tr("Resume"));
      progress_->setFormat(tr("paused: waiting for the %1").arg(device));
      progress_label_->setText(tr("Paused by a device fault"));
      if (event == core::FaultEvent::kPaused) emit statusMessage(where + what);
      break;
    }
    case core::FaultEvent::kResumed: {
      const QString text =
          tr("The %1 is back after %2 s; continuing.").arg(device).arg(s.waited_s, 0, 'f', 1);
      fault_label_->clear();
      fault_label_->hide();
      pause_button_->setText(session_->paused() ? tr("Resume") : tr("Pause"));
      progress_label_->setText(text);
      emit statusMessage(text);
      break;
    }
    case core::FaultEvent::kGaveUp:
    case core::FaultEvent::kCancelled:
      fault_label_->clear();
      fault_label_->hide();
      break;
  }
}

void AcquisitionPanel::loadSettings(QSettings& st) {
  loading_settings_ = true;
  const AcquisitionSettings a = ReadAcquisitionSettings(st);
  setSourceSpec(a.source);
  setMethod(a.method);
  setTolerance(a.tolerance);
  method_form_->setRmsTest(a.rms_test, a.rms_threshold);
  method_form_->setMaxLevels(a.max_levels);
  method_form_->setBudget(a.budget);
  setValidationCaptures(a.validation_captures);
  setPace(a.pace);
  loading_settings_ = false;
  rebuildSource();
}

void AcquisitionPanel::saveSettings(QSettings& st) const {
  AcquisitionSettings a;
  a.source = sourceSpec();
  const core::RunOptions o = runOptions();
  a.method = o.method.method;
  a.tolerance = o.method.hierarchical.test.tolerance;
  a.rms_test = o.method.hierarchical.test.kind == core::Rank1TestKind::kRms;
  a.rms_threshold = o.method.hierarchical.test.rms_threshold;
  a.max_levels = o.method.hierarchical.max_levels;
  a.budget = int(o.method.lanczos.pattern_budget);
  a.validation_captures = o.validation.captures;
  a.pace = o.pace;
  WriteAcquisitionSettings(a, st);
}

}  // namespace sp::ui
