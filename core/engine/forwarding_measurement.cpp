#include "core/engine/forwarding_measurement.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <exception>
#include <stdexcept>
#include <string>
#include <thread>

#include "core/base/check.h"

namespace sp::core {

PacedMeasurement::PacedMeasurement(Measurement& inner, double factor)
    : ForwardingMeasurement(inner), factor_(factor) {
  if (!(factor >= 0) || !std::isfinite(factor))
    throw std::invalid_argument("the pace factor must be a finite value >= 0");
}

Capture PacedMeasurement::Acquire(const Pattern& pattern) {
  Capture c = ForwardingMeasurement::Acquire(pattern);
  if (factor_ > 0)
    std::this_thread::sleep_for(std::chrono::duration<double>(c.simulated_s * factor_));
  return c;
}

void FaultToleranceOptions::Check() const {
  CheckOption(retry_interval_ms >= 1 && retry_interval_ms <= 3600000, "retry_interval_ms",
              "in [1, 3600000]", retry_interval_ms);
  CheckOption(!std::isnan(give_up_after_s), "give_up_after_s",
              "a number of seconds (-1: wait until cancelled)", give_up_after_s);
}

std::string FaultEventName(FaultEvent event) {
  switch (event) {
    case FaultEvent::kPaused:
      return "paused";
    case FaultEvent::kStillWaiting:
      return "still waiting";
    case FaultEvent::kResumed:
      return "resumed";
    case FaultEvent::kGaveUp:
      return "gave up";
    case FaultEvent::kCancelled:
      return "cancelled";
  }
  return "unknown";
}

FaultTolerantMeasurement::FaultTolerantMeasurement(Measurement& inner,
                                                   FaultToleranceOptions options,
                                                   FaultCallbacks callbacks)
    : ForwardingMeasurement(inner), options_(std::move(options)), callbacks_(std::move(callbacks)) {
  options_.Check();
}

void FaultTolerantMeasurement::Cancel() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    cancelled_ = true;
  }
  wake_.notify_all();
}

void FaultTolerantMeasurement::RetryNow() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    retry_now_ = true;
  }
  wake_.notify_all();
}

FaultStatus FaultTolerantMeasurement::status() const {
  std::lock_guard<std::mutex> lock(mutex_);
  FaultStatus s = status_;
  if (s.waiting)
    s.waited_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - since_).count();
  return s;
}

void FaultTolerantMeasurement::Report(FaultEvent event) {
  if (callbacks_.on_status) callbacks_.on_status(event, status());
}

Capture FaultTolerantMeasurement::Acquire(const Pattern& pattern) {
  using Clock = std::chrono::steady_clock;
  bool faulted = false;
  for (;;) {
    if (faulted) {
      // Wait for the next attempt: the interval, RetryNow, or Cancel.
      bool attempt = false;
      {
        std::unique_lock<std::mutex> lock(mutex_);
        const bool config =
            status_.kind == FaultKind::kConfiguration && !options_.retry_configuration_faults;
        const auto wake_at = Clock::now() + std::chrono::milliseconds(options_.retry_interval_ms);
        Clock::time_point deadline = Clock::time_point::max();
        if (options_.give_up_after_s >= 0)
          deadline = since_ + std::chrono::duration_cast<Clock::duration>(
                                  std::chrono::duration<double>(options_.give_up_after_s));
        wake_.wait_until(lock, std::min(config ? deadline : wake_at, deadline),
                         [&] { return cancelled_ || retry_now_; });
        if (cancelled_) {
          status_.waited_s = std::chrono::duration<double>(Clock::now() - since_).count();
          const std::string message = status_.message;
          lock.unlock();
          Report(FaultEvent::kCancelled);
          std::lock_guard<std::mutex> relock(mutex_);
          status_.waiting = false;
          throw AcquisitionCancelled("the acquisition was cancelled while waiting for " +
                                     status_.device + " (" + message + ")");
        }
        if (!retry_now_ && Clock::now() >= deadline) {
          const FaultStatus s = status_;
          lock.unlock();
          Report(FaultEvent::kGaveUp);
          std::lock_guard<std::mutex> relock(mutex_);
          status_.waiting = false;
          char waited[32];
          std::snprintf(waited, sizeof waited, "%g", options_.give_up_after_s);
          throw DeviceFault(
              s.kind, s.device,
              s.message + " (gave up after waiting " + waited + " s for " + s.device + ")");
        }
        attempt = retry_now_ || !config;
        retry_now_ = false;
        if (attempt) ++status_.attempts;
      }
      if (!attempt) continue;
      if (callbacks_.reconnect) {
        DeviceFault fault(status_.kind, status_.device, status_.message);
        try {
          callbacks_.reconnect(fault);
        } catch (const DeviceFault& e) {
          {
            std::lock_guard<std::mutex> lock(mutex_);
            status_.kind = e.kind();
            status_.device = e.device().empty() ? status_.device : e.device();
            status_.message = e.what();
          }
          Report(FaultEvent::kStillWaiting);
          continue;
        } catch (const std::exception& e) {
          {
            std::lock_guard<std::mutex> lock(mutex_);
            status_.kind = FaultKind::kConfiguration;
            status_.message = e.what();
          }
          Report(FaultEvent::kStillWaiting);
          continue;
        }
      }
    }
    try {
      Capture c = ForwardingMeasurement::Acquire(pattern);
      if (faulted) {
        {
          std::lock_guard<std::mutex> lock(mutex_);
          status_.waiting = false;
          status_.waited_s = std::chrono::duration<double>(Clock::now() - since_).count();
          ++status_.recovered;
        }
        Report(FaultEvent::kResumed);
      }
      return c;
    } catch (const DeviceFault& e) {
      {
        std::lock_guard<std::mutex> lock(mutex_);
        status_.kind = e.kind();
        status_.device = e.device();
        status_.message = e.what();
        status_.capture = pattern.sequence;
        if (!faulted) {
          since_ = Clock::now();
          status_.waiting = true;
          status_.attempts = 0;
          status_.waited_s = 0;
          retry_now_ = false;  // a Resume from before this fault is not a fix for it
        }
      }
      Report(faulted ? FaultEvent::kStillWaiting : FaultEvent::kPaused);
      faulted = true;
    }
  }
}

}  // namespace sp::core
