#pragma once

#include <condition_variable>
#include <cstdint>
#include <functional>
#include <memory>
#include <mutex>
#include <thread>

#include "core/sensor/camera_model.h"
#include "ui/session/acquisition_source.h"

namespace sp::ui {

// The live camera's settings.
struct PreviewSettings {
  double exposure_us = 10000;  // exposure time, microseconds (> 0)
  double gain = 1;             // analog gain, linear (>= 1): the sensor's e-/DN divided by it
  double max_fps = 12;         // frames per second at most (> 0)
  bool hdr = false;            // true: HDR captures (full bracket) instead of single exposures
  void Check() const;          // throws std::invalid_argument naming the bad field
};

// One live camera frame: raw sensor values of a single exposure of the pattern being shown, or
// (HDR mode) the virtual lab's HDR capture of it.
struct PreviewFrame {
  uint64_t index = 0;  // frames since the controller started
  int width = 0;
  int height = 0;
  core::DnImage dn;     // rays x channels, DN (empty in HDR mode)
  core::Image hdr;      // HDR mode: the capture, rays x channels, units of T (else empty)
  core::Image pattern;  // what the projector showed (rays x 1 or rays x channels)
  double exposure_us = 0;
  double gain = 1;
  int max_dn = 0;         // ADC maximum
  int dark_dn = 0;        // sensor offset
  int saturation_dn = 0;  // at and above: saturated
  int64_t saturated = 0;  // saturated pixel channels
};

// Simulates the virtual lab's camera in free-running mode on its own thread: the projector
// shows a pattern, the camera takes single exposures at the chosen exposure time and gain
// (with the sensor's shot, read and quantisation noise and its saturation), a dozen frames a
// second; or, in HDR mode, the lab camera's HDR capture (the full exposure bracket and its
// certified merge, core::CaptureHdr), a few frames a second. T p is computed once per pattern.
// Only the newest frame matters; the viewer keeps the latest.
//
//   PreviewController live([](std::shared_ptr<const PreviewFrame> f) { PostToGui(f); });
//   live.SetSource(source);  live.SetPattern(Image::Ones(rays, 1));  live.SetLive(true);
//
// Qt-free. Public calls are thread-safe; the callback runs on the controller's thread. Reads
// the scene through AcquisitionSource::Radiance (thread-safe), never the acquisition's lab.
class PreviewController {
 public:
  using FrameCallback = std::function<void(std::shared_ptr<const PreviewFrame>)>;

  explicit PreviewController(FrameCallback on_frame);
  ~PreviewController();
  PreviewController(const PreviewController&) = delete;
  PreviewController& operator=(const PreviewController&) = delete;

  void SetSource(std::shared_ptr<const AcquisitionSource> source);
  // The projector pattern (rays x 1 or rays x channels, values in [0, 1]); a pattern of the
  // wrong size is replaced by the floodlit one.
  void SetPattern(core::Image pattern);
  void SetSettings(const PreviewSettings& settings);
  // Runs (true) or holds (false) the frame loop.
  void SetLive(bool live);
  bool live() const;

 private:
  void Loop();

  FrameCallback on_frame_;
  mutable std::mutex mutex_;
  std::condition_variable wake_;
  bool stop_ = false;
  bool live_ = false;
  bool scene_changed_ = false;
  std::shared_ptr<const AcquisitionSource> source_;
  core::Image pattern_;
  PreviewSettings settings_;
  std::thread thread_;
};

}  // namespace sp::ui
