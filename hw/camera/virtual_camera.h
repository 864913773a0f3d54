#pragma once

#include <atomic>
#include <cstdint>
#include <memory>
#include <mutex>
#include <thread>

#include "core/sensor/camera_model.h"
#include "core/lab/scene_transport.h"
#include "hw/camera/camera.h"
#include "hw/projector/virtual_projector.h"

namespace sp::hw {

// Options of the virtual lab's camera.
struct VirtualCameraOptions {
  // The simulated sensor: ADC bits, full well, conversion gain, read noise, dark level and
  // sensitivity (core's camera model). `bayer` gives 3-channel scenes an RGGB mosaic
  // (BayerRG formats); the bracket and merge fields are not used by the camera itself.
  core::CameraModelOptions sensor;
  uint64_t seed = 1;            // noise seed: the noise of frame k depends only on (seed, k)
  double frame_period_ms = 33;  // frame period of the live stream, milliseconds (set_frame_rate)
  // Throws std::invalid_argument naming the bad field.
  void Check() const;
};

// The virtual lab's camera: renders the scene under the virtual projector's current pattern
// through the scene's exact transport (core::SceneTransport) and core's sensor model (shot and
// read noise, quantisation, clipping, dark level), and hands the raw values to the same
// conversion as a real camera's. Pixels are the scene's rays (coaxial with the projector).
//
//   auto scene = std::shared_ptr<const core::SceneTransport>(core::MakeScene("plane", opts));
//   auto projector = std::make_shared<VirtualProjector>(scene->width(), scene->height());
//   VirtualCamera camera(scene, projector, {});
//   projector->Show(pattern);
//   Frame f = camera.Snap(1000);         // Mono12: (dark + e / gain) / 4095, with noise
//
// Gain is a factor (1 .. 16) dividing the conversion gain (electrons per DN). Snap() returns at
// once; capabilities().simulated is true. Used by one thread at a time (the stream has its own).
class VirtualCamera : public Camera {
 public:
  // Faults to inject, for tests of the code that drives a camera.
  enum class Fault {
    kNone,
    kDisconnected,  // every call throws DeviceError, as for an unplugged camera
    kTimeout,       // Snap throws the frame-timeout DeviceError
  };

  // Throws std::invalid_argument for null arguments, bad options, a scene of other than 1 or 3
  // channels, or a projector of another size than the scene.
  VirtualCamera(std::shared_ptr<const core::SceneTransport> scene,
                std::shared_ptr<VirtualProjector> projector, VirtualCameraOptions options = {});
  ~VirtualCamera() override;

  CameraInfo info() const override;
  CameraCapabilities capabilities() const override;
  double exposure_us() const override { return exposure_us_; }
  double set_exposure_us(double exposure_us) override;
  double gain() const override { return gain_; }
  double set_gain(double gain) override;
  PixelFormat pixel_format() const override { return format_; }
  void set_pixel_format(PixelFormat format) override;
  // 1 to 100 frames/s; a running stream takes the new period from its next frame.
  double frame_rate() const override { return 1000 / frame_period_ms_; }
  double set_frame_rate(double frames_per_s) override;
  Frame Snap(int timeout_ms) override;
  void StartStream(FrameCallback callback) override;
  void StopStream() override;
  bool streaming() const override { return streaming_; }
  FrameStream::Stats stream_stats() const override { return frames_.stats(); }
  bool connected() const override { return fault_ != Fault::kDisconnected; }

  const std::shared_ptr<VirtualProjector>& projector() const { return projector_; }
  const core::SceneTransport& scene() const { return *scene_; }
  const VirtualCameraOptions& options() const { return options_; }
  void InjectFault(Fault fault) { fault_ = fault; }
  // Frames taken so far (Snap and stream).
  uint64_t frames_taken() const { return sequence_; }

 private:
  std::vector<PixelFormat> Formats() const;
  Frame Render();
  void CheckFault() const;

  std::shared_ptr<const core::SceneTransport> scene_;
  std::shared_ptr<VirtualProjector> projector_;
  VirtualCameraOptions options_;
  std::atomic<double> exposure_us_{10000};
  std::atomic<double> gain_{1};
  std::atomic<double> frame_period_ms_{33};
  std::atomic<PixelFormat> format_{PixelFormat::kUnknown};
  std::atomic<Fault> fault_{Fault::kNone};
  std::atomic<uint64_t> sequence_{0};
  std::mutex flood_mutex_;
  core::Image flood_;  // T 1, for the projector's black level
  FrameStream frames_;
  std::thread stream_thread_;
  std::atomic<bool> streaming_{false};
  std::atomic<bool> stop_stream_{false};
};

}  // namespace sp::hw
