#pragma once

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <functional>
#include <mutex>
#include <string>

#include "core/engine/fault_error.h"
#include "core/engine/measurement.h"

namespace sp::core {

// A measurement that passes everything to another one; decorators (journal, pacing) derive
// from it and override what they change. The inner measurement must outlive it.
class ForwardingMeasurement : public Measurement {
 public:
  explicit ForwardingMeasurement(Measurement& inner) : inner_(inner) {}
  int width() const override { return inner_.width(); }
  int height() const override { return inner_.height(); }
  int channels() const override { return inner_.channels(); }
  Capture Acquire(const Pattern& pattern) override { return inner_.Acquire(pattern); }
  int64_t exposures_taken() const override { return inner_.exposures_taken(); }
  int64_t exposures_skipped() const override { return inner_.exposures_skipped(); }
  bool wants_prediction() const override { return inner_.wants_prediction(); }
  bool has_ground_truth() const override { return inner_.has_ground_truth(); }
  Image Exact(const Image& pattern) const override { return inner_.Exact(pattern); }

 protected:
  Measurement& inner() { return inner_; }

 private:
  Measurement& inner_;
};

// Sleeps after every capture for its simulated time times `factor`, so that a simulated rig
// runs at (a fraction of) the pace of a real one: for demonstrations and for interrupting an
// acquisition at a chosen point in tests.
class PacedMeasurement : public ForwardingMeasurement {
 public:
  PacedMeasurement(Measurement& inner, double factor);
  Capture Acquire(const Pattern& pattern) override;

 private:
  double factor_;
};

// How FaultTolerantMeasurement waits for a device that failed a capture.
struct FaultToleranceOptions {
  int retry_interval_ms = 1000;  // between attempts to reopen the device and capture again, ms
  // Longest wait for one capture's device, seconds; after it the capture fails with the
  // fault's message (a MeasurementError that ends the acquisition). < 0: wait until the device
  // is back or the wait is cancelled (the GUI's choice; the command line sets a finite one).
  double give_up_after_s = -1;
  // Configuration faults (FaultKind::kConfiguration: a wrong pixel format) need someone to fix
  // a setting. false: they are tried again only when RetryNow() is called (the user's Resume);
  // true: at every retry interval as well (a command line, where nobody presses Resume).
  bool retry_configuration_faults = false;
  // Throws std::invalid_argument naming the bad field and its value.
  void Check() const;
};

// Where a fault-tolerant capture stands.
struct FaultStatus {
  bool waiting = false;                       // true while a capture waits for its device
  FaultKind kind = FaultKind::kDisconnected;  // of the newest fault
  std::string device;                         // "camera 'ID'" or "projector 'ID'"
  std::string message;    // the newest fault's sentence (what, where, what to do)
  int64_t capture = -1;   // Pattern::sequence of the waiting capture (-1: not set)
  int attempts = 0;       // reconnections tried for this fault
  double waited_s = 0;    // since the capture failed, seconds
  int64_t recovered = 0;  // faults this measurement recovered from so far
};

// What happened to a fault-tolerant capture, as reported to the status callback.
enum class FaultEvent {
  kPaused,        // a capture failed with a DeviceFault; the acquisition waits
  kStillWaiting,  // an attempt to get the device back failed (the message may be new)
  kResumed,       // the device is back and the capture was taken; the acquisition continues
  kGaveUp,        // give_up_after_s passed; the capture fails
  kCancelled,     // Cancel() while waiting; the capture fails with AcquisitionCancelled
};

// "paused", "still waiting", "resumed", "gave up", "cancelled".
std::string FaultEventName(FaultEvent event);

// Callbacks of a fault-tolerant measurement. Both run on the engine's thread, inside Acquire.
struct FaultCallbacks {
  // Told of every FaultEvent, with the status after it.
  std::function<void(FaultEvent, const FaultStatus&)> on_status;
  // Gets the failed device back before each new attempt: reopens it (a camera by its id, a
  // projector's screen by name) and hands it to the measurement. Returns when that worked (or
  // when there is nothing to reopen, as for a timeout); throws DeviceFault while the device
  // is still not there (its message becomes the status's). Any other exception is reported
  // as a configuration fault and waited out the same way. Empty: captures are just retried.
  std::function<void(const DeviceFault&)> reconnect;
};

// Turns device faults into a pause: when the inner measurement throws DeviceFault, Acquire
// does not return or throw; it reports the fault, tries every retry_interval_ms to get the
// device back (the reconnect callback) and capture the same pattern again, and returns that
// capture once it succeeds. The engine waits inside Acquire with its state intact, so nothing
// already measured is lost and the acquisition continues where it stopped; a journal above
// this measurement records only the captures that succeeded.
//
//   FaultTolerantMeasurement ft(rig, {.retry_interval_ms = 1000}, {on_status, reconnect});
//   JournaledMeasurement j(ft, "session/", identity);    // the journal on top
//   AcquisitionController c(j, options);  c.AttachFaults(&ft);   // Cancel ends a wait
//
// Other MeasurementErrors (a broken capture, a non-finite image) pass through unchanged.
// Acquire runs on the engine's thread; Cancel, RetryNow and status may be called from any.
class FaultTolerantMeasurement : public ForwardingMeasurement {
 public:
  FaultTolerantMeasurement(Measurement& inner, FaultToleranceOptions options,
                           FaultCallbacks callbacks = {});
  Capture Acquire(const Pattern& pattern) override;

  // Ends a wait (now or later) with AcquisitionCancelled; captures without a fault are not
  // affected (the engine's own stop request handles those).
  void Cancel();
  // Tries again now instead of at the next interval; the only retry of a configuration fault
  // unless retry_configuration_faults.
  void RetryNow();
  FaultStatus status() const;
  const FaultToleranceOptions& options() const { return options_; }

 private:
  void Report(FaultEvent event);

  FaultToleranceOptions options_;
  FaultCallbacks callbacks_;
  mutable std::mutex mutex_;
  std::condition_variable wake_;
  bool cancelled_ = false;
  bool retry_now_ = false;
  FaultStatus status_;
  std::chrono::steady_clock::time_point since_;
};

}  // namespace sp::core
