#pragma once

#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "core/tensor/image.h"
#include "hw/camera/camera.h"
#include "hw/projector/virtual_projector.h"

namespace sp::ui {

// Settings of the live view of a hardware camera. Values outside the camera's ranges are
// clamped to them (and the status says so).
struct DevicePreviewSettings {
  double exposure_us = 10000;  // exposure time, microseconds
  double gain = -1;            // gain in the device's units; < 0: leave the camera's
  std::string pixel_format;    // a format of the camera's list ("Mono8"); empty: leave it
  double frame_rate = 0;       // frames per second; 0: leave the camera's
  bool demosaic = true;        // Bayer mosaics demosaiced (true) or shown raw
  // The rig's HDR capture instead of the stream: the bracket of the camera model an
  // acquisition would use (hw::RigCameraModel at this exposure), merged (core::MergeExposures).
  bool hdr = false;
  bool operator==(const DevicePreviewSettings& o) const {
    return exposure_us == o.exposure_us && gain == o.gain && pixel_format == o.pixel_format &&
           frame_rate == o.frame_rate && demosaic == o.demosaic && hdr == o.hdr;
  }
  bool operator!=(const DevicePreviewSettings& o) const { return !(*this == o); }
};

// What the live view of a hardware camera says about it.
struct DevicePreviewStatus {
  enum class State {
    kClosed,   // no camera chosen, or the view let go of it
    kOpening,  // opening it
    kLive,     // frames coming
    kHeld,     // open, not live
    kLost,     // gone (or never found): tried again every second; the view resumes by itself
  };
  State state = State::kClosed;
  std::string camera;   // the camera's id
  std::string message;  // a sentence for the user
  hw::CameraInfo info;
  hw::CameraCapabilities caps;
  double exposure_us = 0;  // as the camera applied them
  double gain = 0;
  double frame_rate = 0;
  std::string pixel_format;
  std::vector<std::string> notes;  // settings clamped to the camera's ranges, formats refused
  // The hardware layer's virtual camera shows its patterns on this simulated projector (the
  // preview's pattern goes there instead of a screen); null for other cameras.
  std::shared_ptr<hw::VirtualProjector> simulated_projector;
};

// One frame of the live view: the camera's frame as delivered (stream), or an HDR capture.
struct DevicePreviewFrame {
  uint64_t index = 0;                       // frames of this view since it opened the camera
  std::shared_ptr<const hw::Frame> frame;   // stream: linear values, full scale 1
  // HDR: the merged radiance (pixels x channels, the camera model's units), its size, and the
  // radiance that fills the sensor at the base exposure (white).
  core::Image hdr;
  int width = 0;
  int height = 0;
  double white = 0;
  int64_t saturated = 0;  // samples at full scale (stream), or saturated at every exposure (HDR)
  double exposure_us = 0;
  // Delivery: frames the camera numbered but never delivered (gaps in its counter), and frames
  // the stream replaced by newer ones before this view took them.
  uint64_t device_gaps = 0;
  uint64_t replaced = 0;
  double received_s = 0;  // steady-clock time the frame arrived (HDR: when the merge ended)
};

// The live view of a hardware camera (an Aravis GigE Vision or USB3 Vision device, the hardware
// layer's virtual camera, a screen grab): opens the camera by its id on a thread of its own,
// applies the settings within the camera's ranges, and streams it through hw::FrameStream
// (latest frame wins), or takes HDR captures. A camera that stops delivering (unplugged, the
// fake GigE camera killed: no frame for two seconds, or the device reports it lost) is let go
// of, and opened again every second until it answers; the view then resumes by itself.
//
//   DeviceCameraPreview live(on_frame, on_status);     // both run on the view's threads
//   live.Open("Aravis-Fake-GV01");  live.SetSettings(s);  live.SetLive(true);
//   live.Close();                                       // lets the camera go (an acquisition)
//
// Public calls are thread-safe and never wait for the camera: the GUI thread is never blocked
// on it. The callbacks run on the view's threads; they must not call back into it.
class DeviceCameraPreview {
 public:
  using FrameCallback = std::function<void(std::shared_ptr<const DevicePreviewFrame>)>;
  using StatusCallback = std::function<void(const DevicePreviewStatus&)>;
  using Opener = std::function<std::unique_ptr<hw::Camera>(const std::string& id)>;

  // `opener`: how a camera is opened (default hw::OpenCamera).
  DeviceCameraPreview(FrameCallback on_frame, StatusCallback on_status, Opener opener = {});
  ~DeviceCameraPreview();
  DeviceCameraPreview(const DeviceCameraPreview&) = delete;
  DeviceCameraPreview& operator=(const DeviceCameraPreview&) = delete;

  // Opens `id` (a different id closes the camera open now); an empty id closes it.
  void Open(const std::string& id);
  void Close() { Open(std::string()); }
  // Closes and waits (at most timeout_s) until the camera is let go of, for whoever opens it
  // next; false when it took longer (a camera that is gone can take seconds to close).
  bool CloseAndWait(double timeout_s);
  void SetSettings(const DevicePreviewSettings& settings);
  void SetLive(bool live);
  // How long without a frame counts as a lost camera (seconds; default 2, at least 4 frame
  // periods and the exposure).
  void SetLostAfter(double seconds);

 private:
  void Loop();
  bool OpenCamera(const std::string& id);  // on the loop; false: not there (status says why)
  void ApplySettings(const DevicePreviewSettings& s);
  void StartStreaming();
  void TakeHdr(const DevicePreviewSettings& s);
  void LoseCamera(const std::string& why);
  void ReleaseCamera();
  void Report(DevicePreviewStatus::State state, const std::string& message);
  bool WaitFor(double seconds);  // false when woken by a change or stop

  FrameCallback on_frame_;
  StatusCallback on_status_;
  Opener opener_;

  std::mutex mutex_;
  std::condition_variable wake_;
  bool stop_ = false;
  bool changed_ = false;
  std::string want_id_;
  DevicePreviewSettings settings_;
  bool live_ = true;
  double lost_after_s_ = 2;
  bool closed_ = true;  // no camera open, none being let go of
  std::condition_variable closed_cv_;

  // The loop's own (no lock).
  std::string open_id_;
  std::shared_ptr<hw::Camera> camera_;
  DevicePreviewStatus status_;
  DevicePreviewSettings applied_;
  bool applied_once_ = false;
  std::vector<std::thread> reapers_;  // let go of lost cameras (a dead GigE device takes seconds)

  // Shared with the stream's delivery thread.
  std::atomic<double> last_frame_s_{0};
  std::atomic<uint64_t> index_{0};
  std::atomic<uint64_t> last_sequence_{0};
  std::atomic<uint64_t> gaps_{0};
  std::thread thread_;  // last: started once everything above exists
};

}  // namespace sp::ui
