#include "ui/acquisition/acquisition_panel.h"

#include <QDateTime>
#include <QDir>
#include <QFileInfo>
#include <QGroupBox>
#include <QHBoxLayout>
#include <QPushButton>
#include <QSettings>
#include <QTimer>
#include <QVBoxLayout>
#include <exception>
#include <filesystem>

#include "ui/acquisition/error_chart.h"
#include "ui/acquisition/level_table_model.h"
#include "ui/acquisition/levels_view.h"
#include "ui/acquisition/run_status_view.h"
#include "ui/acquisition/setup_checklist_dialog.h"
#include "ui/devices/rig_measurement.h"

namespace sp::ui {

AcquisitionPanel::AcquisitionPanel(QWidget* parent) : QWidget(parent) {
  RegisterMetaTypes();
  rig_opener_ = OpenRigForAcquisition;
  sessions_root_ = SessionsDirectory();
  session_ = new AcquisitionSession(this);
  levels_ = new LevelsView(this);
  levels_->hide();
  rebuild_timer_ = new QTimer(this);
  rebuild_timer_->setSingleShot(true);
  rebuild_timer_->setInterval(400);
  connect(rebuild_timer_, &QTimer::timeout, this, &AcquisitionPanel::rebuildSource);
  checklist_ = new SetupChecklistRunner(this);
  buildUi();
  connect(session_, &AcquisitionSession::started, this, &AcquisitionPanel::onStarted);
  connect(session_, &AcquisitionSession::levelFinished, this, &AcquisitionPanel::onLevel);
  connect(session_, &AcquisitionSession::progressed, this, &AcquisitionPanel::onProgress);
  connect(session_, &AcquisitionSession::finished, this, &AcquisitionPanel::onFinished);
  connect(session_, &AcquisitionSession::deviceFault, this, &AcquisitionPanel::onDeviceFault);
  connect(session_, &AcquisitionSession::storageFault, this, &AcquisitionPanel::onStorageFault);
  connect(session_, &AcquisitionSession::pausedChanged, this, [this](bool paused) {
    pause_button_->setText(paused ? tr("Resume") : tr("Pause"));
    status_->showPaused(paused);
  });
  connect(session_, &AcquisitionSession::failed, this, [this](const QString& m) {
    status_->setSummary(m);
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
  status_ = new RunStatusView(run_box);
  rl->addWidget(status_);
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

  checklist_dialog_ = new SetupChecklistDialog(this);
  connect(checklist_dialog_, &SetupChecklistDialog::runRequested, this,
          &AcquisitionPanel::runChecklist);
  connect(checklist_dialog_, &SetupChecklistDialog::itemRequested, this,
          &AcquisitionPanel::runChecklistItem);
  connect(checklist_dialog_, &SetupChecklistDialog::startRequested, this, [this] {
    if (checklistPassed())
      start();
    else
      startAnyway();
  });
  connect(checklist_dialog_, &SetupChecklistDialog::cancelRequested, checklist_,
          &SetupChecklistRunner::cancel);
  connect(checklist_, &SetupChecklistRunner::itemStarted, this,
          [this](int item) { checklist_dialog_->setBusy(CheckItem(item)); });
  connect(checklist_, &SetupChecklistRunner::itemFinished, this,
          &AcquisitionPanel::refreshChecklist);
  connect(checklist_, &SetupChecklistRunner::finished, this, [this] {
    refreshChecklist();
    updateEnabled();
    const ChecklistResult& r = checklist_->result();
    const QString failed = QString::fromStdString(r.FailedTitles());
    emit statusMessage(r.passed()         ? tr("The set-up checklist passed")
                       : failed.isEmpty() ? tr("The set-up checklist is not complete")
                                          : tr("The set-up checklist failed: %1").arg(failed));
    emit checklistFinished(checklistPassed());
  });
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

QString AcquisitionPanel::validationText() const { return status_->validationText(); }

void AcquisitionPanel::setPace(double pace) { method_form_->setPace(pace); }

void AcquisitionPanel::formChanged() {
  refreshChecklist();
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
    } catch (const SourceError& e) {
      error = SourceForm::failureText(e);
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
        resume_dir_.clear();
        updateEnabled();
        emit sourceFailed(error);
        emit statusMessage(error);
        return;
      }
      showSourceStatus();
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
  // The checklist holds the devices while it runs.
  start_button_->setEnabled(!run && !building_ && !checklist_->running());
  pause_button_->setEnabled(run);
  cancel_button_->setEnabled(run);
  // The scene and the method are fixed while a run goes on.
  source_form_->setEnabled(!run);
  method_form_->setEnabled(!run);
}

void AcquisitionPanel::setDevices(const DeviceChoice& devices) {
  devices_ = devices;
  refreshChecklist();
  if (devices_.virtual_lab()) checklist_dialog_->hide();
  showSourceStatus();
  if (devices_.virtual_lab()) formChanged();  // the calibration is part of what to measure
}

void AcquisitionPanel::showSourceStatus() {
  if (devices_.virtual_lab()) {
    source_form_->setStatus(sourceText());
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
    status_->setSummary(m);
    resume_dir_.clear();  // a resume waits for the next offer, not for the next Start
    emit statusMessage(m);
    return;
  }
  levels_->model()->clear();
  run_time_s_ = 0;
  const std::string label = rig.label;
  const QString method = QString::fromLatin1(core::MethodName(o.method.method));
  auto journal = journalFor(rig.measurement->width(), rig.measurement->height(),
                            rig.measurement->channels(), QString::fromStdString(label) +
                                                             QStringLiteral(" \u00b7 ") + method);
  if (session_->start(std::move(rig), o, fault_options_, journal))
    levels_->chart()->beginRun(
        QStringLiteral("%1 \u00b7 %2").arg(method, QString::fromStdString(label)), method);
  journalStarted(journal, session_->running());
  updateEnabled();
}

void AcquisitionPanel::start() {
  if (session_->running()) return;
  core::RunOptions o = runOptions();
  try {
    o.Check();
  } catch (const std::invalid_argument& e) {
    status_->setSummary(tr("Bad option: %1").arg(QString::fromStdString(e.what())));
    resume_dir_.clear();
    return;
  }
  if (!devices_.virtual_lab()) {
    // A resumed run goes on with the devices of a run that started before: no checklist.
    if (resume_dir_.isEmpty() && !start_anyway_ && !checklistPassed()) {
      showChecklist();
      const QString failed = QString::fromStdString(checklist_->result().FailedTitles());
      const QString m =
          failed.isEmpty()
              ? tr("Check the set-up first: the capture on the devices starts from a passed "
                   "checklist (Run), or with Start anyway.")
              : tr("The set-up checklist failed (%1): fix it and run it again, or Start anyway.")
                    .arg(failed);
      status_->setSummary(m);
      emit statusMessage(m);
      return;
    }
    if (checklist_->running()) {
      status_->setSummary(tr("The set-up checklist holds the devices: wait for it or stop it."));
      resume_dir_.clear();
      return;
    }
    checklist_dialog_->hide();
    startOnRig(o);
    return;
  }
  if (!source_ || source_->spec() != sourceSpec()) {
    start_when_ready_ = true;
    if (!building_ || rebuild_timer_->isActive()) rebuildSource();
    status_->setSummary(tr("Building the scene; the acquisition starts when it is ready."));
    return;
  }
  levels_->model()->clear();
  run_time_s_ = 0;
  const QString method = QString::fromLatin1(core::MethodName(o.method.method));
  const QString label = QString::fromStdString(source_->spec().Label());
  auto journal = journalFor(source_->width(), source_->height(), source_->channels(),
                            label + QStringLiteral(" \u00b7 ") + method);
  if (session_->start(source_, o, journal))
    levels_->chart()->beginRun(QStringLiteral("%1 \u00b7 %2").arg(method, label), method);
  journalStarted(journal, session_->running());
  updateEnabled();
}

void AcquisitionPanel::setRigOpener(RigOpener opener) {
  rig_opener_ = opener ? std::move(opener) : RigOpener(OpenRigForAcquisition);
  checklist_->setRigOpener(rig_opener_);
}

void AcquisitionPanel::setExposure(double exposure_us) {
  DeviceChoice d = devices_;
  d.exposure_us = exposure_us;
  setDevices(d);
}

SetupChecklistOptions AcquisitionPanel::checklistOptions() const {
  SetupChecklistOptions c;
  const SourceSpec spec = source_form_->spec();
  const core::RunOptions o = runOptions();
  c.devices = devices_;
  c.width = spec.width;
  c.height = spec.height;
  c.exposure_us = devices_.exposure_us;
  c.method = o.method.method;
  c.lanczos_budget = o.method.lanczos.pattern_budget;
  c.validation_captures = o.method.method == core::Method::kBrute ? 0 : o.validation.captures;
  return c;
}

const ChecklistResult& AcquisitionPanel::checklistResult() const { return checklist_->result(); }

bool AcquisitionPanel::checklistPassed() const {
  const ChecklistResult& r = checklist_->result();
  return !checklist_->running() && r.key == KeyOf(checklistOptions()) && r.passed();
}

bool AcquisitionPanel::checklistRunning() const { return checklist_->running(); }

void AcquisitionPanel::refreshChecklist() {
  if (!checklist_dialog_) return;  // building the form
  const SetupChecklistOptions o = checklistOptions();
  if (!checklist_->running() && checklist_->result().key != KeyOf(o)) checklist_->reset(KeyOf(o));
  const QString exposure = o.exposure_us > 0 ? tr("exposure %1 us").arg(o.exposure_us)
                                             : tr("the rig's default exposure");
  checklist_dialog_->showState(checklist_->result(), checklist_->running(),
                               tr("camera %1, %2 x %3 rays, %4")
                                   .arg(devices_.camera)
                                   .arg(o.width)
                                   .arg(o.height)
                                   .arg(exposure));
}

void AcquisitionPanel::showChecklist() {
  if (devices_.virtual_lab()) {
    emit statusMessage(tr("The set-up checklist is for hardware devices: check a camera other "
                          "than the virtual lab's in the Devices dock."));
    return;
  }
  refreshChecklist();
  checklist_dialog_->show();
  checklist_dialog_->raise();
}

void AcquisitionPanel::runChecklist() { runChecklistItems(AllCheckItems()); }

void AcquisitionPanel::runChecklistItem(int item) {
  if (item < 0 || item >= kCheckItems) return;
  runChecklistItems({CheckItem(item)});
}

void AcquisitionPanel::runChecklistItems(const std::vector<CheckItem>& items) {
  if (devices_.virtual_lab() || checklist_->running()) return;
  if (session_->running()) {
    status_->setSummary(tr("The run holds the devices: the checklist runs once it has ended."));
    return;
  }
  checklist_->run(checklistOptions(), items);
  refreshChecklist();
  updateEnabled();
}

void AcquisitionPanel::startAnyway() {
  start_anyway_ = true;
  start();
  start_anyway_ = false;
}

QString AcquisitionPanel::faultMessage() const {
  return session_->pausedByFault() ? status_->faultText() : QString();
}

void AcquisitionPanel::togglePause() {
  if (session_->pausedByFault())
    session_->resume();  // tries the capture again now
  else if (session_->paused())
    session_->resume();
  else
    session_->pause();
}

void AcquisitionPanel::cancel() {
  if (session_->running()) cancel_requested_ = true;
  session_->cancel();
}

void AcquisitionPanel::onStarted(const QString& description) {
  status_->begin(description);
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
  status_->showProgress(p, session_->paused() || session_->pausedByFault());
}

void AcquisitionPanel::onFinished(std::shared_ptr<const core::RunOutcome> o) {
  QString counts = tr("%1 patterns in %2 levels")
                       .arg(levels_->model()->totalPatterns())
                       .arg(levels_->model()->rowCount());
  if (o->validation.captures > 0)
    counts += tr(", then %1 validation captures").arg(o->validation.captures);
  const QString text = status_->showFinished(*o, counts);
  pause_button_->setText(tr("Pause"));
  settleJournal(*o);
  updateEnabled();
  emit runFinished(o);
  emit statusMessage(text);
}

void AcquisitionPanel::onDeviceFault(core::FaultEvent event, const core::FaultStatus& s) {
  const QString text = status_->showDeviceFault(event, s, fault_options_);
  if (event == core::FaultEvent::kPaused || event == core::FaultEvent::kStillWaiting)
    pause_button_->setText(tr("Resume"));
  else if (event == core::FaultEvent::kResumed)
    pause_button_->setText(session_->paused() ? tr("Resume") : tr("Pause"));
  if (!text.isEmpty()) emit statusMessage(text);
}

void AcquisitionPanel::onStorageFault(core::FaultEvent event, const core::StorageStatus& s) {
  const QString text = status_->showStorageFault(event, s);
  if (!text.isEmpty()) emit statusMessage(text);
}

std::optional<core::SessionJournaling> AcquisitionPanel::journalFor(int width, int height,
                                                                     int channels,
                                                                     const QString& label) {
  RunRecord record;
  record.settings = settings();
  record.devices = devices_;
  record.label = label;
  record.started = QDateTime::currentDateTimeUtc();
  core::SessionJournaling journal;
  session_new_ = resume_dir_.isEmpty();
  const QString dir = session_new_ ? NewSessionDirectory(sessions_root_) : resume_dir_;
  resume_dir_.clear();
  if (session_new_) {
    try {
      WriteRunRecordFile(dir, record);
    } catch (const std::exception& e) {
      status_->setSessionText(
          tr("Not journaled: %1. The captures of this run are lost if symphoto ends before it.")
              .arg(QString::fromStdString(e.what())));
      RemoveSession(dir);
      session_new_ = false;
      return std::nullopt;
    }
  }
  session_dir_ = dir;
  journal.directory = dir.toStdString();
  journal.identity = RunIdentity(record, width, height, channels);
  journal.storage.retry_interval_ms = 1000;  // waits until the directory takes the frame
  return journal;
}

void AcquisitionPanel::journalStarted(const std::optional<core::SessionJournaling>& journal,
                                      bool started) {
  cancel_requested_ = false;
  if (!journal) {
    if (started) session_dir_.clear();
    return;
  }
  const QString dir = QString::fromStdString(journal->directory);
  if (!started) {
    if (session_new_) RemoveSession(dir);  // the run never began: nothing to keep
    session_dir_.clear();
    return;
  }
  // What the journal costs: a capture's value and variance in float32, and the room there is.
  const core::JournalIdentity& id = journal->identity;
  const double frame_mb = double(id.width) * id.height * id.channels * 2 * 4 / 1e6;
  std::error_code ec;
  const std::filesystem::space_info space = std::filesystem::space(journal->directory, ec);
  const QString size = QString::number(frame_mb, 'g', 3);
  const QString cost = ec ? tr("%1 MB a capture").arg(size)
                          : tr("%1 MB a capture, %2 GB free")
                                .arg(size)
                                .arg(double(space.available) / 1e9, 0, 'f', 1);
  status_->setSessionText(session_new_
                              ? tr("Journaled in %1 (%2)").arg(QDir::toNativeSeparators(dir), cost)
                              : tr("Resuming the session %1: its frames are replayed, the rest "
                                   "captured (%2)")
                                    .arg(QDir::toNativeSeparators(dir), cost));
}

void AcquisitionPanel::settleJournal(const core::RunOutcome& o) {
  if (session_dir_.isEmpty() || o.session_directory.empty()) return;
  const QString dir = QDir::toNativeSeparators(session_dir_);
  const QString counts = tr("%1 frames replayed, %2 captured")
                             .arg(o.session_replayed)
                             .arg(o.session_captured);
  // A failed run keeps its captures for a resume, and so does one stopped by other means than
  // Cancel (the window closed); a finished run or one the user cancelled needs none.
  const bool finished = o.error.empty() && !o.cancelled;
  if (!finished && !cancel_requested_) {
    status_->setSessionText(tr("The session %1 keeps this run's captures (%2): Acquisition \u25b8 Resume "
                               "an interrupted acquisition continues it")
                                .arg(dir, counts));
    return;
  }
  QString error;
  if (RemoveSession(session_dir_, &error))
    status_->setSessionText(tr("Session %1 (%2) removed: the run %3")
                                .arg(dir, counts,
                                     o.cancelled ? tr("was cancelled") : tr("is complete")));
  else
    status_->setSessionText(error);
}

QString AcquisitionPanel::sessionText() const { return status_->sessionText(); }

void AcquisitionPanel::resumeRun(const InterruptedRun& run) {
  if (session_->running()) return;
  setDevices(run.record.devices);
  applySettings(run.record.settings);
  resume_dir_ = run.directory;
  start();
}

AcquisitionSettings AcquisitionPanel::settings() const {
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
  return a;
}

void AcquisitionPanel::applySettings(const AcquisitionSettings& a) {
  loading_settings_ = true;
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

void AcquisitionPanel::loadSettings(QSettings& st) { applySettings(ReadAcquisitionSettings(st)); }

void AcquisitionPanel::saveSettings(QSettings& st) const { WriteAcquisitionSettings(settings(), st); }

}  // namespace sp::ui
