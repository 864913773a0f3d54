#pragma once

#include <atomic>
#include <cstdint>
#include <functional>
#include <memory>
#include <mutex>
#include <vector>

#include "core/engine/acquisition.h"
#include "core/engine/forwarding_measurement.h"
#include "ui/common/job_worker.h"

namespace sp::ui {

// The tensor of a running hierarchical acquisition after each completed level, for views that
// follow the run live. The engine keeps its tensor to itself until the run ends, so this
// records every capture on the way to the engine and, after each level, rebuilds that level's
// tensor on its own thread by replaying the recorded captures through core::Acquire with
// max_levels set to the level. The engine is deterministic, so the replay takes the same
// decisions and yields exactly the engine's tensor of that level (the progressive
// approximation: leaves plus the estimates of the unresolved nodes). Captures are recorded in
// float32 and handed on to the engine as recorded, so live and replayed runs see the same
// numbers (as with the capture journal). A replay costs engine time only, no captures; levels
// that finish while a replay runs are skipped in favour of the newest ("latest wins"). When
// the recorded captures would pass `max_bytes`, recording stops and so do the snapshots.
//
//   LevelSnapshots snaps(tap, options, [](int level, auto tensor) { PostToGui(level, tensor); });
//   AcquisitionController c(snaps.measurement(), options, {.on_level = [&](auto& s) {
//     snaps.LevelDone(s.level); }});
//
// Qt-free. measurement() and LevelDone() belong to the engine's thread; the callback runs on
// the snapshot thread; Stop() and the destructor (which stops and joins) on any other thread.
class LevelSnapshots {
 public:
  using Callback =
      std::function<void(int level, std::shared_ptr<const core::HierarchicalTensor> tensor)>;

  LevelSnapshots(core::Measurement& inner, core::AcquisitionOptions options, Callback on_snapshot,
                 int64_t max_bytes = int64_t(1) << 30);
  ~LevelSnapshots();
  LevelSnapshots(const LevelSnapshots&) = delete;
  LevelSnapshots& operator=(const LevelSnapshots&) = delete;

  // The measurement to give the engine: `inner`, with every capture recorded.
  core::Measurement& measurement();
  // Level `level` is complete (engine thread, from on_level): rebuild its tensor.
  void LevelDone(int level);
  // Drops a queued rebuild and abandons a running one; once it returns, no callback runs or
  // follows (the callback must not call Stop).
  void Stop();
  // False once the budget ran out (no more snapshots for this run).
  bool recording() const { return recording_; }
  // Bytes of the recorded captures.
  int64_t recorded_bytes() const { return bytes_; }

 private:
  struct Stored {
    Eigen::MatrixXf value;
    Eigen::MatrixXf variance;
    double simulated_s = 0;
  };
  class Recorder;
  class Replay;

  core::AcquisitionOptions options_;
  Callback on_snapshot_;
  int64_t max_bytes_;
  std::unique_ptr<Recorder> recorder_;
  mutable std::mutex mutex_;
  std::mutex callback_mutex_;                       // held while the callback runs, and by Stop()
  std::vector<std::shared_ptr<const Stored>> log_;  // guarded by mutex_
  std::atomic<bool> recording_{true};
  std::atomic<bool> stopped_{false};
  std::atomic<int64_t> bytes_{0};
  JobWorker worker_;  // last: joined first
};

}  // namespace sp::ui
