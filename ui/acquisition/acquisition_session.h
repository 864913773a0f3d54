#pragma once

#include <QObject>
#include <QString>
#include <memory>

#include "ui/common/latest_slot.h"
#include "ui/common/metatypes.h"
#include "ui/session/acquisition_source.h"
#include "ui/session/run_controller.h"

namespace sp::ui {

// The Qt face of one acquisition: owns a RunController and turns its callbacks (on the engine's
// thread) into signals emitted on this object's (the GUI) thread, through queued calls carrying
// immutable copies. Level statistics are all delivered, in order; progress and captured frames
// are "latest wins" (a slow GUI sees the newest, never a backlog); finished() comes last.
//
//   AcquisitionSession s;
//   connect(&s, &AcquisitionSession::levelFinished, model, &LevelTableModel::appendLevel);
//   s.start(source, options);     // returns at once; the run goes on in the background
//
// GUI thread only. The destructor cancels a running acquisition and waits for it.
class AcquisitionSession : public QObject {
  Q_OBJECT

 public:
  explicit AcquisitionSession(QObject* parent = nullptr);
  ~AcquisitionSession() override;

  // Starts a run on a fresh measurement of `source` (seeded with its spec's seed). Returns
  // false and emits failed() when a run is going on or the options are bad.
  bool start(std::shared_ptr<const AcquisitionSource> source, const RunOptions& options);
  void pause();
  void resume();
  void cancel();
  bool running() const { return controller_ != nullptr; }
  bool paused() const { return paused_; }
  // The source of the current (or last) run.
  std::shared_ptr<const AcquisitionSource> source() const { return source_; }

 signals:
  void started(const QString& description);
  void levelFinished(const sp::core::LevelStats& stats);
  void progressed(const sp::ui::RunProgress& progress);
  void frameCaptured(std::shared_ptr<const sp::ui::CaptureFrame> frame);
  void pausedChanged(bool paused);
  void finished(std::shared_ptr<const sp::ui::RunOutcome> outcome);
  void failed(const QString& message);

 private:
  void deliverProgress();
  void deliverFrame();
  void finish(std::shared_ptr<const RunOutcome> outcome);

  std::shared_ptr<const AcquisitionSource> source_;
  LatestSlot<RunProgress> progress_slot_;
  LatestSlot<std::shared_ptr<const CaptureFrame>> frame_slot_;
  bool paused_ = false;
  uint64_t run_id_ = 0;                        // drops queued calls of an earlier run
  std::unique_ptr<RunController> controller_;  // last: destroyed (joined) first
};

}  // namespace sp::ui
