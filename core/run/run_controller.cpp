#include "core/run/run_controller.h"

#include <algorithm>
#include <cmath>
#include <exception>
#include <limits>
#include <stdexcept>
#include <utility>

#include "core/base/check.h"

namespace sp::core {

void RunOptions::Check() const {
  method.hierarchical.Check();
  method.lanczos.Check();
  validation.Check(std::numeric_limits<int64_t>::max());  // the rays: RunController checks them
  CheckOption(pace >= 0 && std::isfinite(pace), "pace", "a finite factor >= 0", pace);
}

namespace {

Measurement& Owned(const std::unique_ptr<Measurement>& m) {
  if (!m) throw std::invalid_argument("RunController: no measurement");
  return *m;
}

}  // namespace

RunController::RunController(std::unique_ptr<Measurement> measurement, RunOptions options,
                             RunCallbacks callbacks, std::optional<DeviceFaultHandling> faults,
                             std::optional<SessionJournaling> journal)
    : RunController(Owned(measurement), std::move(options), std::move(callbacks),
                    std::move(faults), std::move(journal)) {
  owned_ = std::move(measurement);
}

RunController::RunController(Measurement& measurement, RunOptions options, RunCallbacks callbacks,
                             std::optional<DeviceFaultHandling> faults,
                             std::optional<SessionJournaling> journal)
    : measurement_(measurement), options_(std::move(options)), callbacks_(std::move(callbacks)) {
  options_.Check();
  const int64_t rays = int64_t(measurement_.width()) * measurement_.height();
  if (options_.method.method == Method::kBrute) options_.validation.captures = 0;
  options_.validation.Check(rays);
  Measurement* inner = &measurement_;
  if (faults) {
    faults->options.Check();
    FaultCallbacks fc;
    fc.reconnect = std::move(faults->reconnect);
    fc.on_status = [this](FaultEvent e, const FaultStatus& s) {
      if (callbacks_.on_fault) callbacks_.on_fault(e, s);
    };
    faults_ = std::make_unique<FaultTolerantMeasurement>(*inner, faults->options, std::move(fc));
    inner = faults_.get();
  }
  if (options_.pace > 0) {
    paced_ = std::make_unique<PacedMeasurement>(*inner, options_.pace);
    inner = paced_.get();
  }
  if (journal) {
    // On top of the fault handling, so that a capture tried again keeps its place in the journal.
    journal_ = std::make_unique<JournaledMeasurement>(*inner, journal->directory,
                                                      std::move(journal->identity));
    if (journal->capture_clock) journal_->set_capture_clock(std::move(journal->capture_clock));
    journal->storage.on_status = [this](FaultEvent e, const StorageStatus& s) {
      if (callbacks_.on_storage) callbacks_.on_storage(e, s);
    };
    journal_->WaitOnStorageFaults(std::move(journal->storage));
    inner = journal_.get();
  }
  tap_ = std::make_unique<CaptureTap>(
      *inner, [this](std::shared_ptr<const CaptureFrame> f) { OnCapture(std::move(f)); },
      !hierarchical());
  validation_tap_ = std::make_unique<CaptureTap>(*tap_, nullptr, true);
  baseline_patterns_ = options_.method.method == Method::kBrute
                           ? (options_.method.brute.measure ? rays : 1)
                           : options_.method.lanczos.pattern_budget;
}

RunController::~RunController() {
  Cancel();
  Join();
}

bool RunController::hierarchical() const { return Hierarchical(options_.method.method); }

void RunController::Start() {
  if (thread_.joinable() || running_)
    throw std::logic_error("RunController::Start: already started");
  running_ = true;
  start_ = level_start_ = Clock::now();
  thread_ = std::thread([this] { Run(); });
}

void RunController::Pause() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    paused_ = true;
  }
  tap_->Pause();
  validation_tap_->Pause();
}

void RunController::Resume() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    paused_ = false;
  }
  wake_.notify_all();
  if (faults_) faults_->RetryNow();  // a capture waiting for its device tries again now
  tap_->Resume();
  validation_tap_->Resume();
}

void RunController::Cancel() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    cancelled_ = true;
  }
  wake_.notify_all();
  if (faults_) faults_->Cancel();
  if (journal_) journal_->Cancel();
  tap_->Cancel();
  validation_tap_->Cancel();
}

bool RunController::ShouldStop() {
  std::unique_lock<std::mutex> lock(mutex_);
  wake_.wait(lock, [this] { return !paused_ || cancelled_; });
  return cancelled_;
}

void RunController::Join() {
  if (thread_.joinable() && thread_.get_id() != std::this_thread::get_id()) thread_.join();
}

std::shared_ptr<const RunOutcome> RunController::Wait() {
  Join();
  return outcome_;
}

double RunController::Since(Clock::time_point t) const {
  return std::chrono::duration<double>(Clock::now() - t).count();
}

void RunController::Run() {
  auto outcome = std::make_shared<RunOutcome>();
  outcome->run.method = options_.method.method;
  outcome->width = measurement_.width();
  outcome->height = measurement_.height();
  try {
    RunAcquisition(*outcome);
  } catch (const RunCancelled&) {
    outcome->cancelled = true;
    outcome->exception = std::current_exception();
  } catch (const AcquisitionCancelled& e) {
    outcome->cancelled = true;
    outcome->cancelled_waiting = e.what();
    outcome->exception = std::current_exception();
  } catch (const std::exception& e) {
    outcome->error = e.what();
    outcome->exception = std::current_exception();
  } catch (...) {
    outcome->error = "the acquisition failed with an unknown error";
    outcome->exception = std::current_exception();
  }
  if (outcome->error.empty() && !outcome->cancelled) Validate(*outcome);
  if (journal_) {
    outcome->session_directory = journal_->directory();
    outcome->session_replayed = journal_->replayed();
    outcome->session_captured = journal_->captured();
    outcome->session_recaptured = journal_->damaged_frame();
  }
  outcome->wall_s = Since(start_);
  outcome_ = outcome;
  running_ = false;
  if (callbacks_.on_finished) callbacks_.on_finished(std::move(outcome));
}

void RunController::RunAcquisition(RunOutcome& outcome) {
  if (!hierarchical()) {
    lanczos_step_ = 0;
    outcome.run =
        core::RunMethod(*tap_, options_.method, [this](const LevelStats& s) { OnLevel(s); });
    return;
  }
  AcquisitionOptions ao = options_.method.hierarchical;
  ao.method = options_.method.method;
  AcquisitionCallbacks cb;
  cb.on_level = [this](const LevelStats& s) { OnLevel(s); };
  cb.on_progress = [this](const AcquisitionProgress& p) { OnEngineProgress(p); };
  cb.on_tensor = callbacks_.on_tensor;
  cb.should_stop = [this] { return ShouldStop(); };
  outcome.run.result = Acquire(*tap_, ao, cb);
  outcome.cancelled = cancelled_ && !outcome.run.result.complete;
}

void RunController::Validate(RunOutcome& o) {
  ValidationOptions v = options_.validation;
  const AcquisitionResult& r = o.run.result;
  const bool lanczos = o.run.method == Method::kLanczos;
  if (v.captures <= 0 || (!r.tensor && !lanczos)) return;
  if (cancelled_) {  // cancelled as the acquisition finished: keep it, skip the validation
    o.validation_cancelled = true;
    return;
  }
  // After the acquisition's own captures: simulations draw fresh noise, journals keep order.
  v.first_sequence = r.patterns;
  const ErrorByClass* truth = r.error.valid() ? &r.error : nullptr;
  const auto start = Clock::now();
  const int level = r.levels.empty() ? 0 : r.levels.back().level;
  auto report = [&](int64_t taken) {
    if (!callbacks_.on_progress) return;
    RunProgress p;
    p.validating = true;
    p.level = level;
    p.pattern = taken;
    p.level_patterns = v.captures;
    p.patterns_so_far = r.patterns;
    p.elapsed_s = Since(start_);
    if (taken > 0) p.eta_s = Since(start) / double(taken) * double(v.captures - taken);
    p.simulated_s = tap_->simulated_s();
    callbacks_.on_progress(p);
  };
  int64_t taken = 0, bytes = 0;
  auto on_sample = [&](const ValidationSample& s) {
    const int64_t b = int64_t(s.probe.image.size() + s.capture.value.size() +
                              s.capture.variance.size() + s.prediction.size()) *
                      int64_t(sizeof(double));
    // Once one sample is over the budget the later ones go too: the kept ones stay in order.
    if (options_.keep_validation_samples && o.validation_samples_dropped == 0 &&
        bytes + b <= RunOutcome::kMaxValidationSampleBytes) {
      o.validation_samples.push_back(s);
      bytes += b;
    } else {
      ++o.validation_samples_dropped;
    }
    report(++taken);
  };
  validating_ = true;
  report(0);
  try {
    if (r.tensor)
      o.validation = SelfValidate(*validation_tap_, *r.tensor, v, truth, on_sample);
    else
      o.validation = SelfValidate(
          *validation_tap_, [&o](const Image& p) { return o.run.lanczos.Render(p); }, v, truth,
          on_sample);
  } catch (const RunCancelled&) {
    o.validation_cancelled = true;
  } catch (const AcquisitionCancelled&) {  // cancelled while a capture waited for a device
    o.validation_cancelled = true;
  } catch (const std::exception& e) {
    o.validation_error = e.what();
  }
  if (o.validation_cancelled || !o.validation_error.empty()) o.validation = ValidationReport();
  validating_ = false;
}

void RunController::OnLevel(const LevelStats& stats) {
  level_start_ = Clock::now();
  ++lanczos_step_;
  if (callbacks_.on_level) callbacks_.on_level(stats);
}

void RunController::OnEngineProgress(const AcquisitionProgress& p) {
  if (!callbacks_.on_progress) return;
  RunProgress r;
  r.level = p.level;
  r.pattern = p.pattern;
  r.level_patterns = p.level_patterns;
  r.patterns_so_far = p.patterns_so_far;
  r.elapsed_s = Since(start_);
  const double in_level = Since(level_start_);
  if (p.pattern > 0) r.eta_s = in_level / double(p.pattern) * double(p.level_patterns - p.pattern);
  r.simulated_s = tap_->simulated_s();
  callbacks_.on_progress(r);
}

void RunController::OnCapture(std::shared_ptr<const CaptureFrame> frame) {
  const int64_t done = frame->index + 1;
  if (callbacks_.on_capture) callbacks_.on_capture(std::move(frame));
  if (hierarchical() || !callbacks_.on_progress || validating_) return;
  // Brute force and Lanczos report no per-pattern progress of their own: count captures
  // against the run's known pattern count.
  RunProgress r;
  r.level = options_.method.method == Method::kLanczos ? lanczos_step_ : 0;
  r.pattern = done;
  r.level_patterns = baseline_patterns_;
  r.patterns_so_far = done;
  r.elapsed_s = Since(start_);
  r.eta_s = r.elapsed_s / double(done) * double(std::max<int64_t>(0, baseline_patterns_ - done));
  r.simulated_s = tap_->simulated_s();
  callbacks_.on_progress(r);
}

}  // namespace sp::core
