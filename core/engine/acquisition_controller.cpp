#include "core/engine/acquisition_controller.h"

namespace sp::core {

AcquisitionController::AcquisitionController(Measurement& measurement, AcquisitionOptions options,
                                             AcquisitionCallbacks callbacks)
    : measurement_(measurement), options_(std::move(options)), callbacks_(std::move(callbacks)) {}

AcquisitionController::~AcquisitionController() {
  Cancel();
  if (thread_.joinable()) thread_.join();
}

void AcquisitionController::Start() {
  if (thread_.joinable()) throw std::logic_error("AcquisitionController::Start: already started");
  running_ = true;
  thread_ = std::thread([this] {
    AcquisitionCallbacks cb = callbacks_;
    auto user_stop = callbacks_.should_stop;
    cb.should_stop = [this, user_stop] { return ShouldStop() || (user_stop && user_stop()); };
    try {
      result_ = Acquire(measurement_, options_, cb);
    } catch (...) {
      error_ = std::current_exception();
    }
    running_ = false;
  });
}

bool AcquisitionController::ShouldStop() {
  std::unique_lock<std::mutex> lock(mutex_);
  wake_.wait(lock, [this] { return !paused_ || cancelled_; });
  return cancelled_;
}

void AcquisitionController::Pause() { paused_ = true; }

void AcquisitionController::Resume() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    paused_ = false;
  }
  wake_.notify_all();
  if (faults_) faults_->RetryNow();
}

void AcquisitionController::Cancel() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    cancelled_ = true;
  }
  wake_.notify_all();
  if (faults_) faults_->Cancel();
}

const AcquisitionResult& AcquisitionController::Wait() {
  if (thread_.joinable()) thread_.join();
  if (error_) std::rethrow_exception(error_);
  if (!result_) throw std::logic_error("AcquisitionController::Wait: never started");
  return *result_;
}

}  // namespace sp::core
