#include "ui/preview/device_preview.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <exception>
#include <stdexcept>
#include <utility>

#include "core/base/format.h"
#include "core/sensor/hdr.h"
#include "hw/camera/virtual_camera.h"
#include "hw/rig/rig_setup.h"

namespace sp::ui {

namespace {

double Now() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

std::string Quoted(const std::string& id) { return "camera '" + id + "'"; }

// `v` within [lo, hi]; a note for `notes` when it had to move.
double Clamped(double v, double lo, double hi, const char* what, const char* unit,
               std::vector<std::string>* notes) {
  if (v >= lo && v <= hi) return v;
  const double c = std::clamp(v, lo, hi);
  notes->push_back(std::string(what) + " " + core::ShortNumber(v) + " " + unit +
                   " is outside the camera's range " + core::ShortNumber(lo) + " .. " +
                   core::ShortNumber(hi) + ": set to " + core::ShortNumber(c));
  return c;
}

}  // namespace

DeviceCameraPreview::DeviceCameraPreview(FrameCallback on_frame, StatusCallback on_status,
                                         Opener opener)
    : on_frame_(std::move(on_frame)),
      on_status_(std::move(on_status)),
      opener_(opener ? std::move(opener) : Opener([](const std::string& id) {
        return hw::OpenCamera(id);
      })),
      thread_([this] { Loop(); }) {}

DeviceCameraPreview::~DeviceCameraPreview() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stop_ = true;
  }
  wake_.notify_all();
  thread_.join();
  for (std::thread& t : reapers_) t.join();
}

void DeviceCameraPreview::Open(const std::string& id) {
  std::lock_guard<std::mutex> lock(mutex_);
  if (want_id_ == id) return;
  want_id_ = id;
  if (!id.empty()) closed_ = false;
  changed_ = true;
  wake_.notify_all();
}

bool DeviceCameraPreview::CloseAndWait(double timeout_s) {
  Close();
  std::unique_lock<std::mutex> lock(mutex_);
  return closed_cv_.wait_for(lock, std::chrono::duration<double>(timeout_s),
                             [this] { return closed_; });
}

void DeviceCameraPreview::SetSettings(const DevicePreviewSettings& settings) {
  std::lock_guard<std::mutex> lock(mutex_);
  settings_ = settings;
  changed_ = true;
  wake_.notify_all();
}

void DeviceCameraPreview::SetLive(bool live) {
  std::lock_guard<std::mutex> lock(mutex_);
  live_ = live;
  changed_ = true;
  wake_.notify_all();
}

void DeviceCameraPreview::SetLostAfter(double seconds) {
  std::lock_guard<std::mutex> lock(mutex_);
  if (seconds > 0 && std::isfinite(seconds)) lost_after_s_ = seconds;
}

bool DeviceCameraPreview::WaitFor(double seconds) {
  std::unique_lock<std::mutex> lock(mutex_);
  const bool woken = wake_.wait_for(lock, std::chrono::duration<double>(seconds),
                                    [this] { return stop_ || changed_; });
  return !woken;
}

void DeviceCameraPreview::Report(DevicePreviewStatus::State state, const std::string& message) {
  status_.state = state;
  status_.camera = open_id_;
  status_.message = message;
  if (on_status_) on_status_(status_);
}

void DeviceCameraPreview::Loop() {
  for (;;) {
    std::string id;
    DevicePreviewSettings settings;
    bool live = false;
    double lost_after = 2;
    {
      std::unique_lock<std::mutex> lock(mutex_);
      // Streaming, the loop only watches the stream; an HDR view takes captures back to back.
      const bool busy = camera_ && live_ && settings_.hdr;
      if (!busy)
        wake_.wait_for(lock, std::chrono::milliseconds(200), [this] { return stop_ || changed_; });
      if (stop_) break;
      changed_ = false;
      id = want_id_;
      settings = settings_;
      live = live_;
      lost_after = lost_after_s_;
    }
    if (id != open_id_) {
      ReleaseCamera();
      open_id_ = id;
      status_ = DevicePreviewStatus();
      if (id.empty()) {
        for (std::thread& t : reapers_) t.join();
        reapers_.clear();
        Report(DevicePreviewStatus::State::kClosed, "no camera");
        {
          std::lock_guard<std::mutex> lock(mutex_);
          closed_ = want_id_.empty();
        }
        closed_cv_.notify_all();
        continue;
      }
    }
    if (open_id_.empty()) continue;
    if (!camera_) {
      if (!OpenCamera(open_id_)) {
        WaitFor(1.0);  // then try again, unless something changed
        continue;
      }
      applied_once_ = false;
    }
    try {
      if (!applied_once_ || settings != applied_) ApplySettings(settings);
      if (!live) {
        if (camera_->streaming()) camera_->StopStream();
        if (status_.state != DevicePreviewStatus::State::kHeld)
          Report(DevicePreviewStatus::State::kHeld, Quoted(open_id_) + " is open, not live");
        continue;
      }
      if (settings.hdr) {
        if (camera_->streaming()) camera_->StopStream();
        TakeHdr(settings);
        continue;
      }
      if (!camera_->streaming()) StartStreaming();
      // Watch the stream: a camera that stops delivering is lost.
      const double period = status_.frame_rate > 0 ? 1 / status_.frame_rate : 0;
      const double limit =
          std::max({lost_after, 4 * period, 2 * status_.exposure_us * 1e-6 + period});
      const double silent = Now() - last_frame_s_.load();
      if (!camera_->connected())
        LoseCamera(Quoted(open_id_) + " reports that it was disconnected");
      else if (silent > limit)
        LoseCamera(Quoted(open_id_) + " sent no frame for " + core::ShortNumber(std::round(silent * 10) / 10) +
                   " s");
    } catch (const std::exception& e) {
      LoseCamera(e.what());
    }
  }
  ReleaseCamera();
}

bool DeviceCameraPreview::OpenCamera(const std::string& id) {
  const bool was_lost = status_.state == DevicePreviewStatus::State::kLost;
  if (!was_lost) Report(DevicePreviewStatus::State::kOpening, "opening " + Quoted(id) + "\u2026");
  try {
    std::unique_ptr<hw::Camera> cam = opener_(id);
    if (!cam) throw std::runtime_error("nothing answers to that id");
    camera_ = std::shared_ptr<hw::Camera>(std::move(cam));
    status_.info = camera_->info();
    status_.caps = camera_->capabilities();
    auto* simulated = dynamic_cast<hw::VirtualCamera*>(camera_.get());
    status_.simulated_projector = simulated ? simulated->projector() : nullptr;
    return true;
  } catch (const std::exception& e) {
    camera_.reset();
    std::string why = e.what();
    if (was_lost)
      why = status_.message;  // keep saying what was lost; it is still away
    else
      why = Quoted(id) + " cannot be opened: " + why;
    Report(DevicePreviewStatus::State::kLost,
           was_lost ? why : why + ". Trying again every second.");
    return false;
  }
}

void DeviceCameraPreview::ApplySettings(const DevicePreviewSettings& s) {
  hw::Camera& cam = *camera_;
  const hw::CameraCapabilities& c = status_.caps;
  std::vector<std::string> notes;
  const bool restart = cam.streaming();
  if (!s.pixel_format.empty()) {
    const hw::PixelFormat want = hw::ParsePixelFormat(s.pixel_format);
    const bool offered =
        std::find(c.pixel_formats.begin(), c.pixel_formats.end(), want) != c.pixel_formats.end();
    if (!offered) {
      notes.push_back("pixel format " + s.pixel_format + " is not one this camera offers");
    } else if (want != cam.pixel_format()) {
      if (restart) cam.StopStream();  // the payload size changes
      cam.set_pixel_format(want);
    }
  }
  if (c.has_exposure)
    cam.set_exposure_us(
        Clamped(s.exposure_us, c.exposure_min_us, c.exposure_max_us, "exposure", "us", &notes));
  if (s.gain >= 0 && c.has_gain)
    cam.set_gain(Clamped(s.gain, c.gain_min, c.gain_max, "gain", "", &notes));
  if (s.frame_rate > 0 && c.has_frame_rate)
    cam.set_frame_rate(
        Clamped(s.frame_rate, c.frame_rate_min, c.frame_rate_max, "frame rate", "frames/s", &notes));
  else if (s.frame_rate > 0)
    notes.push_back("this camera sets its own frame rate");
  cam.set_demosaic(s.demosaic);
  status_.exposure_us = c.has_exposure ? cam.exposure_us() : 0;
  status_.gain = c.has_gain ? cam.gain() : 0;
  status_.frame_rate = c.has_frame_rate ? cam.frame_rate() : 0;
  status_.pixel_format = hw::PixelFormatName(cam.pixel_format());
  status_.notes = notes;
  applied_ = s;
  applied_once_ = true;
  if (restart && !cam.streaming() && !s.hdr) StartStreaming();
  Report(cam.streaming() || s.hdr ? DevicePreviewStatus::State::kLive
                                  : DevicePreviewStatus::State::kHeld,
         Quoted(open_id_) + " (" + status_.info.vendor + " " + status_.info.model + "), " +
             status_.pixel_format + ", " + std::to_string(c.width) + " x " +
             std::to_string(c.height));
}

void DeviceCameraPreview::StartStreaming() {
  last_frame_s_ = Now();  // the first frame gets the same grace as any other
  last_sequence_ = 0;
  hw::Camera* cam = camera_.get();
  cam->StartStream([this, cam](std::shared_ptr<const hw::Frame> f) {
    last_frame_s_ = Now();
    auto out = std::make_shared<DevicePreviewFrame>();
    out->index = index_++;
    const uint64_t previous = last_sequence_.exchange(f->sequence);
    if (previous > 0 && f->sequence > previous + 1) gaps_ += f->sequence - previous - 1;
    out->device_gaps = gaps_.load();
    out->replaced = cam->stream_stats().replaced;
    out->width = f->width;
    out->height = f->height;
    out->saturated = f->saturated;
    out->exposure_us = f->exposure_us;
    out->received_s = f->received_s > 0 ? f->received_s : Now();
    out->frame = std::move(f);
    if (on_frame_) on_frame_(std::move(out));
  });
  Report(DevicePreviewStatus::State::kLive,
         Quoted(open_id_) + " (" + status_.info.vendor + " " + status_.info.model + "), " +
             status_.pixel_format + ", " + std::to_string(status_.caps.width) + " x " +
             std::to_string(status_.caps.height) + ", live");
}

void DeviceCameraPreview::TakeHdr(const DevicePreviewSettings& s) {
  hw::Camera& cam = *camera_;
  hw::RigSetup setup;
  setup.camera = open_id_;
  setup.require_known_noise = false;
  setup.base_exposure_us = status_.exposure_us > 0 ? status_.exposure_us : s.exposure_us;
  const core::CameraModelOptions model = hw::RigCameraModel(cam, setup).model;
  const core::ExposurePlan plan = core::FullBracket(model);
  const hw::CameraCapabilities& c = status_.caps;
  std::vector<core::Frame> frames;
  for (double e : plan.exposures_us(model)) {
    const double applied = c.has_exposure
                               ? cam.set_exposure_us(std::clamp(e, c.exposure_min_us, c.exposure_max_us))
                               : 0;
    const hw::Frame f = cam.Snap(3000);
    last_frame_s_ = Now();
    frames.push_back(hw::ToSensorFrame(f, applied));
    if (frames.back().dn.rows() != frames.front().dn.rows())
      throw std::runtime_error(Quoted(open_id_) + " changed its frame size within a bracket");
  }
  if (c.has_exposure) cam.set_exposure_us(setup.base_exposure_us);
  const core::HdrImage hdr = core::MergeExposures(frames, model);
  auto out = std::make_shared<DevicePreviewFrame>();
  out->index = index_++;
  out->width = c.width;
  out->height = c.height;
  out->hdr = hdr.value;
  out->white = model.usable_e() / (model.sensitivity_e_per_unit_us * setup.base_exposure_us);
  out->saturated = hdr.saturated_count;
  out->exposure_us = setup.base_exposure_us;
  out->received_s = Now();
  if (int64_t(out->width) * out->height != out->hdr.rows())
    throw std::runtime_error(Quoted(open_id_) + " delivered frames of another size than it reports");
  Report(DevicePreviewStatus::State::kLive,
         Quoted(open_id_) + ": HDR, " + std::to_string(frames.size()) + " exposures merged");
  if (on_frame_) on_frame_(std::move(out));
}

void DeviceCameraPreview::LoseCamera(const std::string& why) {
  ReleaseCamera();
  Report(DevicePreviewStatus::State::kLost,
         why + ". Waiting for it to come back: the preview resumes by itself.");
}

void DeviceCameraPreview::ReleaseCamera() {
  if (!camera_) return;
  std::shared_ptr<hw::Camera> cam = std::move(camera_);
  camera_.reset();
  status_.simulated_projector.reset();
  // Stopping and closing a camera that is gone can take seconds: on a thread of its own.
  reapers_.emplace_back([cam]() mutable {
    try {
      cam->StopStream();
    } catch (const std::exception&) {
      // It is being let go of: nothing to report to.
    }
    cam.reset();
  });
}

}  // namespace sp::ui
