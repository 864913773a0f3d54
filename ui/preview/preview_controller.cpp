#include "ui/preview/preview_controller.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <exception>
#include <stdexcept>

#include "core/sensor/hdr.h"

namespace sp::ui {

void PreviewSettings::Check() const {
  if (!(exposure_us > 0) || !std::isfinite(exposure_us))
    throw std::invalid_argument("preview exposure_us must be > 0");
  if (!(gain >= 1) || !std::isfinite(gain))
    throw std::invalid_argument("preview gain must be >= 1");
  if (!(max_fps > 0)) throw std::invalid_argument("preview max_fps must be > 0");
}

PreviewController::PreviewController(FrameCallback on_frame)
    : on_frame_(std::move(on_frame)), thread_([this] { Loop(); }) {}

PreviewController::~PreviewController() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stop_ = true;
  }
  wake_.notify_all();
  thread_.join();
}

void PreviewController::SetSource(std::shared_ptr<const AcquisitionSource> source) {
  std::lock_guard<std::mutex> lock(mutex_);
  source_ = std::move(source);
  scene_changed_ = true;
  wake_.notify_all();
}

void PreviewController::SetPattern(core::Image pattern) {
  std::lock_guard<std::mutex> lock(mutex_);
  pattern_ = std::move(pattern);
  scene_changed_ = true;
  wake_.notify_all();
}

void PreviewController::SetSettings(const PreviewSettings& settings) {
  settings.Check();
  std::lock_guard<std::mutex> lock(mutex_);
  settings_ = settings;
  wake_.notify_all();
}

void PreviewController::SetLive(bool live) {
  std::lock_guard<std::mutex> lock(mutex_);
  live_ = live;
  wake_.notify_all();
}

bool PreviewController::live() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return live_;
}

void PreviewController::Loop() {
  using Clock = std::chrono::steady_clock;
  std::shared_ptr<const AcquisitionSource> source;
  core::Image pattern, radiance;
  uint64_t index = 0;
  auto next = Clock::now();
  for (;;) {
    PreviewSettings settings;
    bool changed = false;
    {
      std::unique_lock<std::mutex> lock(mutex_);
      wake_.wait(lock, [this] { return stop_ || (live_ && source_); });
      if (stop_) return;
      // Pace the loop; a change of settings or scene wakes it early.
      wake_.wait_until(lock, next, [this] { return stop_ || scene_changed_; });
      if (stop_) return;
      if (!live_ || !source_) continue;
      settings = settings_;
      if (scene_changed_ || source != source_) {
        changed = true;
        source = source_;
        pattern = pattern_;
        scene_changed_ = false;
      }
    }
    const double fps = settings.hdr ? std::min(settings.max_fps, 4.0) : settings.max_fps;
    next = Clock::now() +
           std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(1 / fps));
    try {
      if (changed || radiance.rows() != source->rays()) {
        if (pattern.rows() != source->rays()) pattern = core::Image::Ones(source->rays(), 1);
        radiance = source->Radiance(pattern);
      }
      core::CameraModelOptions o = source->camera();
      o.gain_e_per_dn /= settings.gain;
      auto frame = std::make_shared<PreviewFrame>();
      frame->index = index++;
      frame->width = source->width();
      frame->height = source->height();
      frame->pattern = pattern;
      frame->exposure_us = settings.exposure_us;
      frame->gain = settings.gain;
      frame->max_dn = o.max_dn();
      frame->dark_dn = static_cast<int>(o.dark_level_dn);
      frame->saturation_dn = o.saturation_dn();
      if (settings.hdr) {
        // The lab camera's HDR capture (full bracket, certified merge) of the radiance computed
        // once per pattern: the scene is not traced again for every frame.
        const uint64_t seed = source->spec().seed;
        const core::HdrCapture hdr =
            core::CaptureHdr(radiance, core::FullBracket(o), o, [seed, index](int k) {
              return core::NoiseStream(seed, 0x6864727072657669ull, index, uint64_t(k));
            });
        frame->hdr = hdr.image.value;
        frame->saturated = hdr.image.saturated_count;
      } else {
        core::NoiseStream noise(source->spec().seed, 0x7072657669657765ull, index, 0);
        core::Frame raw = core::SimulateExposure(radiance, settings.exposure_us, o, noise);
        for (int64_t i = 0; i < raw.dn.size(); ++i)
          if (int(raw.dn.data()[i]) >= frame->saturation_dn) ++frame->saturated;
        frame->dn = std::move(raw.dn);
      }
      if (on_frame_) on_frame_(std::move(frame));
    } catch (const std::exception&) {
      // A pattern or scene that does not fit is replaced on the next change; drop the frame.
      std::lock_guard<std::mutex> lock(mutex_);
      live_ = false;
    }
  }
}

}  // namespace sp::ui
