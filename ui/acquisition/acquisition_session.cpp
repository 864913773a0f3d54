#include "ui/acquisition/acquisition_session.h"

#include <exception>
#include <utility>

namespace sp::ui {

AcquisitionSession::AcquisitionSession(QObject* parent) : QObject(parent) { RegisterMetaTypes(); }

AcquisitionSession::~AcquisitionSession() {
  // Join before the slots and this object go: the run's callbacks post to `this`.
  controller_.reset();
}

bool AcquisitionSession::start(std::shared_ptr<const AcquisitionSource> source,
                               const core::RunOptions& options,
                               std::optional<core::SessionJournaling> journal) {
  if (controller_) {
    emit failed(tr("An acquisition is already running; cancel it first."));
    return false;
  }
  if (!source) {
    emit failed(tr("The scene is not ready yet."));
    return false;
  }
  std::unique_ptr<core::Measurement> m;
  try {
    m = source->NewMeasurement(source->spec().seed);
  } catch (const std::exception& e) {
    emit failed(tr("Cannot start the acquisition: %1").arg(QString::fromStdString(e.what())));
    return false;
  }
  const QString label = QString::fromStdString(source->spec().Label());
  if (journal && !journal->capture_clock) journal->capture_clock = core::CaptureClock(*m);
  return startRun(std::move(m), std::move(source), label, options, std::nullopt,
                  std::move(journal));
}

bool AcquisitionSession::start(std::unique_ptr<core::Measurement> measurement, const QString& label,
                               const core::RunOptions& options,
                               std::optional<core::SessionJournaling> journal) {
  if (controller_) {
    emit failed(tr("An acquisition is already running; cancel it first."));
    return false;
  }
  if (!measurement) {
    emit failed(tr("There is no measurement to run."));
    return false;
  }
  return startRun(std::move(measurement), nullptr, label, options, std::nullopt,
                  std::move(journal));
}

bool AcquisitionSession::start(RigMeasurement rig, const core::RunOptions& options,
                               const core::FaultToleranceOptions& faults,
                               std::optional<core::SessionJournaling> journal) {
  if (controller_) {
    emit failed(tr("An acquisition is already running; cancel it first."));
    return false;
  }
  if (!rig.measurement) {
    emit failed(tr("There is no measurement to run."));
    return false;
  }
  core::DeviceFaultHandling handling;
  handling.options = faults;
  handling.reconnect = std::move(rig.reconnect);
  return startRun(std::move(rig.measurement), nullptr, QString::fromStdString(rig.label), options,
                  std::move(handling), std::move(journal));
}

bool AcquisitionSession::startRun(std::unique_ptr<core::Measurement> measurement,
                                  std::shared_ptr<const AcquisitionSource> source,
                                  const QString& label, const core::RunOptions& options,
                                  std::optional<core::DeviceFaultHandling> faults,
                                  std::optional<core::SessionJournaling> journal) {
  const uint64_t run = ++run_id_;
  core::RunCallbacks cb;
  cb.on_level = [this, run](const core::LevelStats& s) {
    PostTo(this, [this, run, s] {
      if (run == run_id_) emit levelFinished(s);
    });
  };
  cb.on_progress = [this, run](const core::RunProgress& p) {
    if (progress_slot_.Put(p))
      PostTo(this, [this, run] {
        if (run == run_id_) deliverProgress();
      });
  };
  cb.on_capture = [this, run](std::shared_ptr<const core::CaptureFrame> f) {
    if (frame_slot_.Put(std::move(f)))
      PostTo(this, [this, run] {
        if (run == run_id_) deliverFrame();
      });
  };
  cb.on_tensor = [this, run](int level, std::shared_ptr<const core::HierarchicalTensor> t) {
    if (snapshot_slot_.Put({level, std::move(t)}))
      PostTo(this, [this, run] {
        if (run == run_id_ && controller_) deliverSnapshot();
      });
  };
  cb.on_fault = [this, run](core::FaultEvent e, const core::FaultStatus& st) {
    PostTo(this, [this, run, e, st] {
      if (run != run_id_) return;
      fault_ = st;
      if (e == core::FaultEvent::kCancelled || e == core::FaultEvent::kGaveUp) fault_.waiting = false;
      emit deviceFault(e, fault_);
    });
  };
  cb.on_storage = [this, run](core::FaultEvent e, const core::StorageStatus& st) {
    PostTo(this, [this, run, e, st] {
      if (run == run_id_) emit storageFault(e, st);
    });
  };
  cb.on_finished = [this, run](std::shared_ptr<const core::RunOutcome> o) {
    PostTo(this, [this, run, o] {
      if (run == run_id_) finish(o);
    });
  };
  try {
    progress_slot_.Clear();
    frame_slot_.Clear();
    snapshot_slot_.Clear();
    controller_ = std::make_unique<core::RunController>(std::move(measurement), options, cb,
                                                        std::move(faults), std::move(journal));
  } catch (const std::exception& e) {
    controller_.reset();
    emit failed(tr("Cannot start the acquisition: %1").arg(QString::fromStdString(e.what())));
    return false;
  }
  source_ = std::move(source);
  paused_ = false;
  fault_ = core::FaultStatus();
  controller_->Start();
  emit started(label + " · " + QString::fromLatin1(core::MethodName(options.method.method)));
  return true;
}

void AcquisitionSession::pause() {
  if (!controller_ || paused_) return;
  controller_->Pause();
  paused_ = true;
  emit pausedChanged(true);
}

void AcquisitionSession::resume() {
  if (controller_ && !paused_ && fault_.waiting) {
    controller_->Resume();  // the capture waiting for its device is tried again now
    return;
  }
  if (!controller_ || !paused_) return;
  controller_->Resume();
  paused_ = false;
  emit pausedChanged(false);
}

void AcquisitionSession::cancel() {
  if (!controller_) return;
  controller_->Cancel();
  if (paused_) {
    paused_ = false;
    emit pausedChanged(false);
  }
}

void AcquisitionSession::deliverProgress() {
  if (auto p = progress_slot_.Take()) emit progressed(*p);
}

void AcquisitionSession::deliverFrame() {
  if (auto f = frame_slot_.Take()) emit frameCaptured(*f);
}

void AcquisitionSession::deliverSnapshot() {
  if (auto s = snapshot_slot_.Take()) emit levelSnapshot(s->first, s->second);
}

void AcquisitionSession::finish(std::shared_ptr<const core::RunOutcome> outcome) {
  // on_finished is the run thread's last act: joining here waits only for its return.
  controller_->Join();
  controller_.reset();
  snapshot_slot_.Clear();  // the outcome's tensor supersedes it
  paused_ = false;
  fault_.waiting = false;
  deliverProgress();
  deliverFrame();
  emit finished(outcome);
}

}  // namespace sp::ui
