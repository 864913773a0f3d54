#pragma once

#include <atomic>
#include <memory>
#include <string>
#include <vector>

#include "hw/camera/frame.h"
#include "hw/camera/frame_stream.h"
#include "hw/camera/pixel_format.h"
#include "hw/device_error.h"

namespace sp::hw {

// What identifies a camera, as ListCameras() reports it.
struct CameraInfo {
  std::string id;       // what OpenCamera() takes: "Aravis-Fake-GV01", "virtual", "screen:1"
  std::string vendor;   // "Basler", "Aravis", "symphoto"
  std::string model;    // the device's model name
  std::string serial;   // serial number, or empty
  std::string backend;  // "aravis-gige", "aravis-usb3", "aravis-fake", "virtual", "screen-grab"
};

// How a calibration names a camera: vendor, model and serial number where it has them, with
// its id when it has no serial ("Basler acA1300 40012345", "Aravis Fake (Aravis-Fake-GV01)").
std::string CameraIdentity(const CameraInfo& info);

// What a camera can do; callers ask for this instead of testing the backend's type.
struct CameraCapabilities {
  int width = 0;  // frame size in pixels (the current region of interest)
  int height = 0;
  bool has_exposure = true;    // false: frames ignore set_exposure_us (a screen grab)
  double exposure_min_us = 0;  // exposure range, microseconds
  double exposure_max_us = 0;
  bool has_gain = false;  // false: set_gain is refused
  double gain_min = 0;    // gain range, in the device's own units (dB, raw steps, factor)
  double gain_max = 0;
  std::vector<PixelFormat> pixel_formats;  // formats the device offers that hw converts
  bool has_frame_rate = false;  // false: set_frame_rate is refused (the device sets its own)
  double frame_rate_min = 0;    // frame rate range of the free-running stream, frames/s
  double frame_rate_max = 0;
  // True when Snap() triggers exactly one exposure by software; false when it takes the first
  // frame of a free-running stream that started after the call (the previous one is dropped).
  bool software_trigger = false;
  // True when frames are rendered rather than measured (the virtual lab): the rig then reports
  // the camera model's time for a capture instead of the wall-clock time.
  bool simulated = false;
};

// A camera: single frames by software trigger for measurement, a free-running stream for live
// preview. Backends: Aravis (GigE Vision, USB3 Vision and Aravis' in-process fake), the virtual
// lab, and a screen grab (for the display loopback test).
//
//   std::unique_ptr<Camera> cam = OpenCamera("Aravis-Fake-GV01");
//   cam->set_exposure_us(20000);
//   Frame f = cam->Snap(/*timeout_ms=*/1000);      // linear values, f.saturated clipped samples
//   cam->StartStream([](std::shared_ptr<const Frame> f) { preview(*f); });   // latest wins
//
// A camera is used by one thread at a time (the engine's, or the GUI's for set-up); the stream
// callback runs on the stream's own delivery thread. Every method may throw DeviceError when
// the device fails (its message names the camera and says what to do); argument errors throw
// std::invalid_argument.
class Camera {
 public:
  virtual ~Camera() = default;

  virtual CameraInfo info() const = 0;
  virtual CameraCapabilities capabilities() const = 0;

  // Exposure time, microseconds. set_exposure_us refuses values outside the capability range
  // (std::invalid_argument) and returns the value the device applied (devices round it).
  virtual double exposure_us() const = 0;
  virtual double set_exposure_us(double exposure_us) = 0;
  // Analogue gain in the device's units; set_gain returns the value applied.
  virtual double gain() const = 0;
  virtual double set_gain(double gain) = 0;
  // Pixel format of the frames; set_pixel_format refuses formats not in capabilities().
  virtual PixelFormat pixel_format() const = 0;
  virtual void set_pixel_format(PixelFormat format) = 0;

  // Frame rate of the free-running stream (live preview), frames per second; 0 where the
  // device has no such control. set_frame_rate refuses values outside the capability range
  // (std::invalid_argument) and returns the rate the device applied.
  virtual double frame_rate() const { return 0; }
  virtual double set_frame_rate(double frames_per_s);

  // Whether Bayer frames are demosaiced to RGB (true, the default) or delivered as 1-channel
  // mosaics tagged with their Cfa (for a merge in the sensor's domain, as the rig does).
  void set_demosaic(bool demosaic) { demosaic_ = demosaic; }
  bool demosaic() const { return demosaic_; }

  // Takes one frame: by software trigger where the camera has one, else the next free-running
  // frame that started after the call. Waits up to timeout_ms beyond the exposure time; throws
  // DeviceError on a timeout or a lost device, std::logic_error while streaming.
  virtual Frame Snap(int timeout_ms) = 0;

  // Starts a free-running stream for live preview: frames go to `callback` on the stream's
  // thread, the newest one winning when the callback is slower than the camera (FrameStream).
  // StopStream() returns once the callback has returned for the last time; it is a no-op when
  // not streaming. Neither may be called from inside the callback.
  virtual void StartStream(FrameCallback callback) = 0;
  virtual void StopStream() = 0;
  virtual bool streaming() const = 0;
  // Delivery statistics of the current (or last) stream.
  virtual FrameStream::Stats stream_stats() const = 0;

  // False once the device is known to be gone (unplugged, powered off); reopen it with
  // OpenCamera() and hand the new object to whoever used the old one.
  virtual bool connected() const = 0;

 protected:
  std::atomic<bool> demosaic_{true};
};

// Every camera that can be opened: the Aravis devices found now (GigE Vision discovery takes
// up to about a second), the virtual lab ("virtual"), and, when a QGuiApplication exists, one
// screen-grab camera per screen ("screen:<index>"). Call from the GUI thread if screen-grab
// cameras are wanted; else from any one thread.
std::vector<CameraInfo> ListCameras();

// Opens a camera by the id ListCameras() reports. Also accepts "virtual:<scene>" for a virtual
// lab on any scene of core::SceneCatalog() (64 x 64 rays, 1 channel, its own virtual projector:
// see VirtualCamera::projector()), "screen:<index or name>", and, for Aravis, whatever
// arv_camera_new accepts (an IP address). Throws DeviceError("camera 'X' not found; available:
// ...") when nothing answers to the id.
std::unique_ptr<Camera> OpenCamera(const std::string& id);

}  // namespace sp::hw
