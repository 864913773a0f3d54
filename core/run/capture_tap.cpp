#include "core/run/capture_tap.h"

#include <utility>

namespace sp::core {

CaptureTap::CaptureTap(Measurement& inner, FrameCallback on_capture, bool gate)
    : ForwardingMeasurement(inner), on_capture_(std::move(on_capture)), gate_(gate) {}

Capture CaptureTap::Acquire(const Pattern& pattern) {
  if (gate_) {
    std::unique_lock<std::mutex> lock(mutex_);
    wake_.wait(lock, [this] { return !paused_ || cancelled_; });
    if (cancelled_) throw RunCancelled();
  }
  Capture c = ForwardingMeasurement::Acquire(pattern);
  const int64_t index = captures_++;
  simulated_s_ = simulated_s_ + c.simulated_s;
  if (on_capture_) {
    auto frame = std::make_shared<CaptureFrame>();
    frame->width = width();
    frame->height = height();
    frame->index = index;
    frame->pattern = pattern.is_blocks() ? pattern.Rasterize(width(), height()) : pattern.image;
    frame->value = c.value;
    frame->simulated_s = c.simulated_s;
    on_capture_(std::move(frame));
  }
  return c;
}

void CaptureTap::Pause() {
  std::lock_guard<std::mutex> lock(mutex_);
  paused_ = true;
}

void CaptureTap::Resume() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    paused_ = false;
  }
  wake_.notify_all();
}

void CaptureTap::Cancel() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    cancelled_ = true;
  }
  wake_.notify_all();
}

}  // namespace sp::core
