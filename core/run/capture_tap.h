#pragma once

#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <functional>
#include <memory>
#include <mutex>
#include <stdexcept>

#include "core/engine/forwarding_measurement.h"

namespace sp::core {

// One image the engine took: the pattern the projector showed and what the camera returned.
// Immutable once published.
struct CaptureFrame {
  int width = 0;
  int height = 0;
  int64_t index = 0;       // 0-based capture index within the run
  Image pattern;           // rays x 1 (white) or rays x channels, values in [0, 1]
  Image value;             // rays x channels: HDR image, black level removed, units of T
  double simulated_s = 0;  // what the capture costs on the (simulated) rig, seconds
};

// Thrown out of CaptureTap::Acquire when the run was cancelled while the method has no
// cancellation points of its own (brute force, Lanczos).
class RunCancelled : public std::runtime_error {
 public:
  RunCancelled() : std::runtime_error("the acquisition was cancelled") {}
};

// A measurement decorator between an acquisition method and the device: every capture is
// passed on unchanged and published (pattern and image) to `on_capture`, for the live preview.
// With the gate enabled it also holds captures while paused and refuses them once cancelled,
// which gives brute force and Lanczos (whose loops have no pause points) pause and cancel.
//
//   CaptureTap tap(lab, [](std::shared_ptr<const CaptureFrame> f) { ... });   // engine thread
//   RunMethod(tap, options);
//
// Acquire runs on the engine's thread; Pause/Resume/Cancel may be called from any thread.
class CaptureTap : public ForwardingMeasurement {
 public:
  using FrameCallback = std::function<void(std::shared_ptr<const CaptureFrame>)>;

  CaptureTap(Measurement& inner, FrameCallback on_capture, bool gate);
  Capture Acquire(const Pattern& pattern) override;

  void Pause();
  void Resume();
  void Cancel();
  int64_t captures() const { return captures_; }
  // Simulated rig seconds of the captures so far.
  double simulated_s() const { return simulated_s_; }

 private:
  FrameCallback on_capture_;
  bool gate_;
  std::mutex mutex_;
  std::condition_variable wake_;
  bool paused_ = false;
  bool cancelled_ = false;
  std::atomic<int64_t> captures_{0};
  std::atomic<double> simulated_s_{0};
};

}  // namespace sp::core
