#pragma once

#include <atomic>
#include <memory>
#include <string>
#include <thread>

#include "hw/camera/camera.h"

namespace sp::hw {

// Options of the screen-grab camera.
struct ScreenGrabOptions {
  std::string screen;  // the screen to grab: index ("1") or name ("HDMI-1"); required
  // Region of the screen in device pixels; width or height 0: the whole screen.
  int x = 0;
  int y = 0;
  int width = 0;
  int height = 0;
  double frame_period_ms = 100;  // frame period of the live stream, milliseconds
  // Throws std::invalid_argument naming the bad field.
  void Check() const;
};

// A "camera" that photographs a screen through the window system (QScreen::grabWindow): what
// the display path really put on the screen a projector window covers, pixel for pixel. It
// proves the display-to-capture path (RunLoopback) without optics: frames are RGB8, values
// level / 255, with no noise, no exposure (exposure and gain are nominal: frames carry the
// value last set, the image ignores it) and no trigger (Snap grabs at once).
//
// Construct and destroy on the GUI thread; Snap() may be called from any thread (the grab runs
// on the GUI thread, whose event loop must be running when Snap is called from elsewhere).
// If the screen disappears, Snap() throws DeviceError.
class ScreenGrabCamera : public Camera {
 public:
  // Throws DeviceError("screen 'X' not found; screens: ...") or std::logic_error without a
  // QGuiApplication or off the GUI thread, std::invalid_argument for a region off the screen.
  explicit ScreenGrabCamera(ScreenGrabOptions options);
  ~ScreenGrabCamera() override;
  ScreenGrabCamera(const ScreenGrabCamera&) = delete;
  ScreenGrabCamera& operator=(const ScreenGrabCamera&) = delete;

  CameraInfo info() const override;
  CameraCapabilities capabilities() const override;
  double exposure_us() const override { return exposure_us_; }
  double set_exposure_us(double exposure_us) override;
  double gain() const override { return 1; }
  double set_gain(double gain) override;
  PixelFormat pixel_format() const override { return PixelFormat::kRGB8; }
  void set_pixel_format(PixelFormat format) override;
  Frame Snap(int timeout_ms) override;
  void StartStream(FrameCallback callback) override;
  void StopStream() override;
  bool streaming() const override { return streaming_; }
  FrameStream::Stats stream_stats() const override { return frames_.stats(); }
  bool connected() const override;

  // Duration of the last grab, milliseconds: the time resolution of what it measures.
  double last_grab_ms() const { return last_grab_ms_; }

 private:
  struct State;

  ScreenGrabOptions options_;
  std::shared_ptr<State> state_;
  std::atomic<double> exposure_us_{10000};
  std::atomic<double> last_grab_ms_{0};
  FrameStream frames_;
  std::thread stream_thread_;
  std::atomic<bool> streaming_{false};
  std::atomic<bool> stop_stream_{false};
};

}  // namespace sp::hw
