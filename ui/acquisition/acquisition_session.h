#pragma once

#include <QObject>
#include <QString>
#include <memory>

#include "core/run/run_controller.h"
#include "ui/common/latest_slot.h"
#include "ui/common/metatypes.h"
#include "ui/devices/rig_measurement.h"
#include "ui/session/acquisition_source.h"

namespace sp::ui {

// The Qt face of one acquisition: owns a RunController and turns its callbacks (on the engine's
// thread) into signals emitted on this object's (the GUI) thread, through queued calls carrying
// immutable copies. Level statistics are all delivered, in order; progress, captured frames
// and the tensor after each level (symmetric and dual runs: levelSnapshot, the engine's copy)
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
  // false and emits failed() when a run is going on, the options are bad or the session given
  // cannot be journaled into (another process holds it, it was started with other options).
  // With `journal` every capture is journaled into its directory first (a session with frames
  // on disk is resumed: they are replayed); the outcome says how many were replayed and taken.
  bool start(std::shared_ptr<const AcquisitionSource> source, const core::RunOptions& options,
             std::optional<core::SessionJournaling> journal = std::nullopt);
  // Starts a run on `measurement` (a rig over hardware devices; no source, no ground truth),
  // described by `label`. Returns false and emits failed() as above.
  bool start(std::unique_ptr<core::Measurement> measurement, const QString& label,
             const core::RunOptions& options,
             std::optional<core::SessionJournaling> journal = std::nullopt);
  // Starts a run on a rig that lives through device faults: a capture failing with a
  // core::DeviceFault pauses the run (deviceFault(), pausedByFault()) and is tried again every
  // `faults.retry_interval_ms` after rig.reconnect, until the device is back (by default
  // without end); resume() tries at once, cancel() ends the wait. Returns false and emits
  // failed() as above.
  bool start(RigMeasurement rig, const core::RunOptions& options,
             const core::FaultToleranceOptions& faults = {},
             std::optional<core::SessionJournaling> journal = std::nullopt);
  void pause();
  void resume();
  void cancel();
  bool running() const { return controller_ != nullptr; }
  bool paused() const { return paused_; }
  // True while a capture waits for a device that failed (as last reported by deviceFault()).
  bool pausedByFault() const { return fault_.waiting; }
  // The newest device fault of the current (or last) run; waiting is false when none.
  const core::FaultStatus& fault() const { return fault_; }
  // The source of the current (or last) run; null for a run on a rig.
  std::shared_ptr<const AcquisitionSource> source() const { return source_; }

 signals:
  void started(const QString& description);
  void levelFinished(const sp::core::LevelStats& stats);
  void progressed(const sp::core::RunProgress& progress);
  void frameCaptured(std::shared_ptr<const sp::core::CaptureFrame> frame);
  // The run's tensor after level `level` (the progressive approximation), while it runs.
  void levelSnapshot(int level, std::shared_ptr<const sp::core::HierarchicalTensor> tensor);
  void pausedChanged(bool paused);
  // A device fault of a run on a rig, in the order it happened: the status after `event`.
  void deviceFault(sp::core::FaultEvent event, const sp::core::FaultStatus& status);
  // A journaled run's session directory refused a frame (kPaused, kStillWaiting), stored it
  // after all (kResumed), or the wait ended; the run waits while it refuses.
  void storageFault(sp::core::FaultEvent event, const sp::core::StorageStatus& status);
  void finished(std::shared_ptr<const sp::core::RunOutcome> outcome);
  void failed(const QString& message);

 private:
  bool startRun(std::unique_ptr<core::Measurement> measurement,
                std::shared_ptr<const AcquisitionSource> source, const QString& label,
                const core::RunOptions& options, std::optional<core::DeviceFaultHandling> faults,
                std::optional<core::SessionJournaling> journal);
  void deliverProgress();
  void deliverFrame();
  void deliverSnapshot();
  void finish(std::shared_ptr<const core::RunOutcome> outcome);

  std::shared_ptr<const AcquisitionSource> source_;
  LatestSlot<core::RunProgress> progress_slot_;
  LatestSlot<std::shared_ptr<const core::CaptureFrame>> frame_slot_;
  LatestSlot<std::pair<int, std::shared_ptr<const core::HierarchicalTensor>>> snapshot_slot_;
  bool paused_ = false;
  core::FaultStatus fault_;
  uint64_t run_id_ = 0;                        // drops queued calls of an earlier run
  std::unique_ptr<core::RunController> controller_;  // last: destroyed (joined) first
};

}  // namespace sp::ui
