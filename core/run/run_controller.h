#pragma once

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <exception>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>

#include "core/engine/acquisition.h"
#include "core/engine/forwarding_measurement.h"
#include "core/eval/method_runner.h"
#include "core/eval/self_validation.h"
#include "core/io/capture_journal.h"
#include "core/run/capture_tap.h"

namespace sp::core {

// Options of one run: the method and its settings, the self-validation after it, and the pace
// of the (simulated) rig.
struct RunOptions {
  MethodOptions method;  // which method, and each method's own options
  // After a finished run, this many validation patterns the acquisition never used are captured
  // through the same measurement and predicted from its result (SelfValidate). Not for
  // brute force (it measures T whole); first_sequence is set by the run.
  ValidationOptions validation;
  // After every capture, sleep its simulated time times this factor (0: as fast as the
  // simulation goes; 1: the pace of the real rig). For demonstrations.
  double pace = 0;
  // Keep the validation captures in the outcome (RunOutcome::validation_samples), for a view
  // that shows them; false: only the report.
  bool keep_validation_samples = true;
  // Throws std::invalid_argument naming the bad option.
  void Check() const;
};

// Where a run is, after every captured pattern.
struct RunProgress {
  int level = 0;                // hierarchy level (Lanczos: iteration; brute force: 0)
  int64_t pattern = 0;          // 1-based pattern within the level
  int64_t level_patterns = 0;   // patterns of this level (0: not known yet)
  int64_t patterns_so_far = 0;  // over the whole run
  double elapsed_s = 0;         // wall-clock seconds since the start
  double eta_s = -1;            // wall-clock seconds left in this level, -1 while unknown
  double simulated_s = 0;       // rig seconds of the captures so far
  // The run is taking its validation captures: `pattern` of `level_patterns` counts them, the
  // ETA is that of the validation; patterns_so_far stays the acquisition's.
  bool validating = false;
};

// How a run ended. `run.result.tensor` is set for the hierarchical methods (also when
// cancelled: the progressive approximation of the last completed level).
struct RunOutcome {
  MethodRun run;
  int width = 0;   // the run's ray space (the validation samples' images are width x height)
  int height = 0;
  bool cancelled = false;
  std::string error;  // a sentence when the run failed, else empty
  double wall_s = 0;  // wall-clock seconds of the run, validation included
  // Cancelled while a capture waited for a device: why (the engine was inside that capture,
  // so a hierarchical run keeps no progressive result); else empty.
  std::string cancelled_waiting;
  // The self-validation of a finished run (RunOptions::validation); empty (captures == 0)
  // when none ran: brute force, no captures asked for, a cancelled or failed run, or a
  // validation that was cancelled or failed. Its true errors are set where the measurement has
  // ground truth.
  ValidationReport validation;
  // The validation captures as taken (pattern, capture, prediction), in order, for the
  // validation view. Kept up to kMaxValidationSampleBytes of images in all; the captures past
  // that still count in `validation` but are not kept (validation_samples_dropped of them).
  std::vector<ValidationSample> validation_samples;
  int64_t validation_samples_dropped = 0;
  // A validation capture failed (the acquisition's result is kept): what happened; else empty.
  std::string validation_error;
  // A journaled run (SessionJournaling): its session directory, the frames replayed from it and
  // those captured live (validation included), and, when a frame on disk could not be replayed
  // and was captured again with those after it, why (JournaledMeasurement::damaged_frame).
  std::string session_directory;
  int64_t session_replayed = 0;
  int64_t session_captured = 0;
  std::string session_recaptured;
  // What ended a failed or cancelled run, for callers that tell errors apart by type (the
  // command line's stop signal, a cancelled wait for a device); null when it ended normally.
  std::exception_ptr exception;
  // Cancel came after the acquisition had finished: its result is kept, the validation was
  // stopped (or not started) and `validation` is empty; the captures taken are in the samples.
  bool validation_cancelled = false;

  // Samples are large (capture, its variance and the prediction, in double): 256 MB holds
  // about 50 of a 256 x 256 RGB scene, 800 of a 64 x 64 one.
  static constexpr int64_t kMaxValidationSampleBytes = int64_t(256) << 20;
};

// How a run on a rig lives through device faults: a capture failing with a DeviceFault
// pauses the run inside the capture (FaultTolerantMeasurement) until the device is back.
struct DeviceFaultHandling {
  FaultToleranceOptions options;  // retry interval; waits until the device is back
  // Gets the device back before each attempt (hw::RigReconnector); empty: just try again.
  std::function<void(const DeviceFault&)> reconnect;
};

// Every capture of a run journaled into a session directory (JournaledMeasurement, on top of
// the devices, their fault handling and the pace): a run that was killed resumes from the same
// directory, with the same identity, by replaying the frames on disk, and gives the tensor an
// uninterrupted run gives. The validation's captures are journaled too, after the method's.
struct SessionJournaling {
  std::string directory;
  JournalIdentity identity;  // what the session was started with; a resume must match it
  // The inner measurement's capture clock (JournaledMeasurement::set_capture_clock); may be empty.
  std::function<double()> capture_clock;
  // A full disk or an unwritable directory pauses the run until the frame is stored (or Cancel
  // ends the wait); give_up_after_s and the retry interval as given, on_status is the
  // controller's (RunCallbacks::on_storage).
  StorageFaultOptions storage;
};

// What a run reports; every callback runs on a thread of the run (the engine's, or the
// controller's own), never on the caller's. Any may be empty.
struct RunCallbacks {
  std::function<void(const LevelStats&)> on_level;
  std::function<void(const RunProgress&)> on_progress;
  std::function<void(std::shared_ptr<const CaptureFrame>)> on_capture;
  // Symmetric and dual runs: after each completed level, just after on_level, a copy of the
  // tensor so far (AcquisitionCallbacks::on_tensor), the callee's to keep.
  std::function<void(int level, std::shared_ptr<const HierarchicalTensor>)> on_tensor;
  // Runs with DeviceFaultHandling: a capture waits for a device (kPaused, then kStillWaiting
  // after each failed attempt), got it back (kResumed), or the wait ended.
  std::function<void(FaultEvent, const FaultStatus&)> on_fault;
  // Journaled runs: the session directory refused a frame and the run waits for it (kPaused,
  // kStillWaiting), stored it (kResumed), or the wait ended.
  std::function<void(FaultEvent, const StorageStatus&)> on_storage;
  std::function<void(std::shared_ptr<const RunOutcome>)> on_finished;  // last call of a run
};

// Runs any acquisition method on its own thread with pause, resume and cancel: the one
// controller of the GUI and the command line. The hierarchical methods (symmetric, dual) run
// core::Acquire there, which pauses and cancels between patterns and keeps the progressive
// result of the last completed level; brute force and Lanczos are paused and cancelled through
// the capture tap (a cancelled one keeps nothing). A run that ends without being cancelled or
// failing is then validated (RunOptions::validation) on the same measurement: its captures go
// through the same devices, pace and preview, pause holds them, and Cancel ends the
// validation but keeps the acquisition's result.
//
//   RunController run(source->NewMeasurement(1), options, callbacks);
//   run.Start();  ...  run.Pause(); run.Resume(); run.Cancel();
//   std::shared_ptr<const RunOutcome> outcome = run.Wait();  // also given to on_finished
//
// With SessionJournaling every capture goes to a session directory first; the constructor
// throws what JournaledMeasurement's does (SessionInUse, SessionMismatch, std::runtime_error).
//
// With DeviceFaultHandling (a rig) the measurement is wrapped in a FaultTolerantMeasurement:
// paused_by_fault() is true while a capture waits for its device, Resume() tries again at
// once, Cancel() ends the wait (the outcome is cancelled, with cancelled_waiting set).
//
// Start/Pause/Resume/Cancel/Wait may be called from any thread but the run's own; the
// destructor cancels and joins.
class RunController {
 public:
  RunController(std::unique_ptr<Measurement> measurement, RunOptions options,
                RunCallbacks callbacks,
                std::optional<DeviceFaultHandling> faults = std::nullopt,
                std::optional<SessionJournaling> journal = std::nullopt);
  // Over a measurement the caller owns; it must outlive the controller.
  RunController(Measurement& measurement, RunOptions options, RunCallbacks callbacks,
                std::optional<DeviceFaultHandling> faults = std::nullopt,
                std::optional<SessionJournaling> journal = std::nullopt);
  ~RunController();
  RunController(const RunController&) = delete;
  RunController& operator=(const RunController&) = delete;

  void Start();
  void Pause();
  void Resume();
  void Cancel();
  bool paused() const { return paused_; }
  // True while a capture waits for a device that failed; fault() says which and why.
  bool paused_by_fault() const { return faults_ && faults_->status().waiting; }
  FaultStatus fault() const { return faults_ ? faults_->status() : FaultStatus(); }
  // True from Start() until just before on_finished returns.
  bool running() const { return running_; }
  // Waits for the run's thread to end.
  void Join();
  // Joins, then returns the outcome (null if the run never started).
  std::shared_ptr<const RunOutcome> Wait();

  const RunOptions& options() const { return options_; }

 private:
  using Clock = std::chrono::steady_clock;
  bool hierarchical() const;
  void Run();
  // Runs the method into `outcome`; throws what ended it.
  void RunAcquisition(RunOutcome& outcome);
  // The engine's pause point: blocks while paused, true once cancelled.
  bool ShouldStop();
  // Validates the finished run of `outcome` into it; never throws.
  void Validate(RunOutcome& outcome);
  void OnLevel(const LevelStats& stats);
  void OnEngineProgress(const AcquisitionProgress& p);
  void OnCapture(std::shared_ptr<const CaptureFrame> frame);
  double Since(Clock::time_point t) const;

  std::unique_ptr<Measurement> owned_;
  Measurement& measurement_;
  RunOptions options_;
  RunCallbacks callbacks_;
  std::unique_ptr<FaultTolerantMeasurement> faults_;  // runs with DeviceFaultHandling
  std::unique_ptr<PacedMeasurement> paced_;
  std::unique_ptr<JournaledMeasurement> journal_;  // runs with SessionJournaling
  std::unique_ptr<CaptureTap> tap_;
  // The validation captures' gate over tap_ (pause and cancel for every method).
  std::unique_ptr<CaptureTap> validation_tap_;
  std::thread thread_;
  std::shared_ptr<const RunOutcome> outcome_;  // set by the run's thread before it ends
  std::mutex mutex_;                           // with wake_: the engine's pause point
  std::condition_variable wake_;
  std::atomic<bool> paused_{false};
  std::atomic<bool> running_{false};
  std::atomic<bool> cancelled_{false};
  // Bookkeeping of the run's thread.
  Clock::time_point start_;
  Clock::time_point level_start_;
  int64_t baseline_patterns_ = 0;  // brute force / Lanczos: the pattern count of the run
  int lanczos_step_ = 0;
  std::atomic<bool> validating_{false};
};

}  // namespace sp::core
