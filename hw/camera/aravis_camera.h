#pragma once

#include <memory>
#include <string>
#include <vector>

#include "hw/camera/camera.h"

namespace sp::hw {

// GigE Vision and USB3 Vision cameras (and Aravis' in-process fake) through Aravis. This header
// is free of Aravis and GLib so that Qt code may include it; aravis_camera.cpp is the only file
// that includes <arv.h>.
//
//   AravisCamera cam("Aravis-Fake-GV01");      // or an IP address, or "Fake_1"
//   cam.set_pixel_format(PixelFormat::kMono12);
//   Frame f = cam.Snap(1000);                  // software trigger, one frame
//
// Snap() keeps the acquisition running between calls in software-trigger mode (the first Snap
// sets TriggerSelector=FrameStart, TriggerMode=On, TriggerSource=Software) and drops frames
// left in the queue before it triggers. The in-process fake ignores TriggerMode, so for it Snap
// takes the second free-running frame after the call. A GigE device that stops answering
// raises DeviceError within about 2.5 s (Aravis' register timeout); its heartbeat reports
// the lost control after about 12 s, after which every call fails at once.
class AravisCamera : public Camera {
 public:
  // Opens the device; throws DeviceError naming the id when it is not found or refuses control.
  explicit AravisCamera(const std::string& id);
  ~AravisCamera() override;
  AravisCamera(const AravisCamera&) = delete;
  AravisCamera& operator=(const AravisCamera&) = delete;

  CameraInfo info() const override;
  CameraCapabilities capabilities() const override;
  double exposure_us() const override;
  double set_exposure_us(double exposure_us) override;
  double gain() const override;
  double set_gain(double gain) override;
  double frame_rate() const override;
  double set_frame_rate(double frames_per_s) override;
  PixelFormat pixel_format() const override;
  void set_pixel_format(PixelFormat format) override;
  Frame Snap(int timeout_ms) override;
  void StartStream(FrameCallback callback) override;
  void StopStream() override;
  bool streaming() const override;
  FrameStream::Stats stream_stats() const override;
  bool connected() const override;

  // Region of interest in sensor pixels (Aravis rounds to the device's increments). Stops a
  // running acquisition; the next Snap restarts it with buffers of the new size.
  void SetRegion(int x, int y, int width, int height);
  // Any GenICam feature by name, from or to its string form (enumeration entry, integer, float,
  // boolean, string): for settings the Camera interface does not cover (TriggerSource,
  // packet size, line selectors). Throws DeviceError naming the feature on failure.
  void SetFeature(const std::string& name, const std::string& value);
  std::string GetFeature(const std::string& name) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// The Aravis devices found now (runs Aravis' device discovery).
std::vector<CameraInfo> ListAravisCameras();

// Makes Aravis' in-process fake camera ("Fake_1") visible to ListAravisCameras and openable.
// It streams generated frames without a network; meant for tests and demos.
void EnableAravisFakeCamera();

}  // namespace sp::hw
