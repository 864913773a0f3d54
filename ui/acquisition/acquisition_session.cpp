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
                               const RunOptions& options) {
  if (controller_) {
    emit failed(tr("An acquisition is already running; cancel it first."));
    return false;
  }
  if (!source) {
    emit failed(tr("The scene is not ready yet."));
    return false;
  }
  const uint64_t run = ++run_id_;
  RunCallbacks cb;
  cb.on_level = [this, run](const core::LevelStats& s) {
    PostTo(this, [this, run, s] {
      if (run == run_id_) emit levelFinished(s);
    });
  };
  cb.on_progress = [this, run](const RunProgress& p) {
    if (progress_slot_.Put(p))
      PostTo(this, [this, run] {
        if (run == run_id_) deliverProgress();
      });
  };
  cb.on_capture = [this, run](std::shared_ptr<const CaptureFrame> f) {
    if (frame_slot_.Put(std::move(f)))
      PostTo(this, [this, run] {
        if (run == run_id_) deliverFrame();
      });
  };
  cb.on_finished = [this, run](std::shared_ptr<const RunOutcome> o) {
    PostTo(this, [this, run, o] {
      if (run == run_id_) finish(o);
    });
  };
  try {
    progress_slot_.Clear();
    frame_slot_.Clear();
    controller_ =
        std::make_unique<RunController>(source->NewMeasurement(source->spec().seed), options, cb);
  } catch (const std::exception& e) {
    controller_.reset();
    emit failed(tr("Cannot start the acquisition: %1").arg(QString::fromStdString(e.what())));
    return false;
  }
  source_ = std::move(source);
  paused_ = false;
  controller_->Start();
  emit started(QString::fromStdString(source_->spec().Label()) + " · " +
               QString::fromLatin1(core::MethodName(options.method.method)));
  return true;
}

void AcquisitionSession::pause() {
  if (!controller_ || paused_) return;
  controller_->Pause();
  paused_ = true;
  emit pausedChanged(true);
}

void AcquisitionSession::resume() {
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

void AcquisitionSession::finish(std::shared_ptr<const RunOutcome> outcome) {
  // on_finished is the run thread's last act: joining here waits only for its return.
  controller_->Join();
  controller_.reset();
  paused_ = false;
  deliverProgress();
  deliverFrame();
  emit finished(outcome);
}

}  // namespace sp::ui
