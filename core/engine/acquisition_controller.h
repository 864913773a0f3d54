#pragma once

#include <atomic>
#include <condition_variable>
#include <exception>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <thread>

#include "core/engine/acquisition.h"
#include "core/engine/forwarding_measurement.h"

namespace sp::core {

// Runs Acquire() on its own thread, with pause, resume and cancel between patterns.
//
//   AcquisitionController c(measurement, options, callbacks);
//   c.Start();  ...  c.Pause(); c.Resume(); c.Cancel();
//   const AcquisitionResult& r = c.Wait();   // rethrows the engine's exception, if any
//
// Start/Pause/Resume/Cancel/Wait may be called from any thread. The callbacks run on the
// controller's thread; the measurement must not be used elsewhere while it runs.
class AcquisitionController {
 public:
  AcquisitionController(Measurement& measurement, AcquisitionOptions options,
                        AcquisitionCallbacks callbacks = {});
  ~AcquisitionController();  // cancels and joins
  AcquisitionController(const AcquisitionController&) = delete;
  AcquisitionController& operator=(const AcquisitionController&) = delete;

  void Start();
  void Pause();
  void Resume();
  void Cancel();
  bool paused() const { return paused_; }
  bool running() const { return running_; }

  // Device faults: `faults` (the measurement, or one it wraps; it must outlive the controller)
  // then pauses the acquisition itself while a device is gone. Cancel() also ends such a wait
  // (Wait() then throws AcquisitionCancelled; the session journal keeps the captures taken),
  // and Resume() retries at once (after the user fixed a setting). Call before Start().
  void AttachFaults(FaultTolerantMeasurement* faults) { faults_ = faults; }
  // True while a capture waits for a device; fault() says which and why.
  bool paused_by_fault() const { return faults_ && faults_->status().waiting; }
  FaultStatus fault() const { return faults_ ? faults_->status() : FaultStatus(); }
  // Blocks until the acquisition ends; returns its result or rethrows its error.
  const AcquisitionResult& Wait();

 private:
  bool ShouldStop();

  Measurement& measurement_;
  AcquisitionOptions options_;
  AcquisitionCallbacks callbacks_;
  std::thread thread_;
  std::mutex mutex_;
  std::condition_variable wake_;
  std::atomic<bool> paused_{false};
  std::atomic<bool> cancelled_{false};
  std::atomic<bool> running_{false};
  std::optional<AcquisitionResult> result_;
  std::exception_ptr error_;
  FaultTolerantMeasurement* faults_ = nullptr;
};

}  // namespace sp::core
