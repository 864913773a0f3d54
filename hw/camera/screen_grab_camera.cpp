#include "hw/camera/screen_grab_camera.h"

#include <QGuiApplication>
#include <QImage>
#include <QPixmap>
#include <QPointer>
#include <QScreen>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <mutex>
#include <stdexcept>
#include <utility>

#include "hw/camera/raw_conversion.h"
#include "hw/screen/gui_thread.h"
#include "hw/screen/screens.h"
#include "core/base/format.h"

namespace sp::hw {

namespace {

double NowSeconds() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

}  // namespace

void ScreenGrabOptions::Check() const {
  if (screen.empty())
    throw std::invalid_argument(
        "ScreenGrabOptions::screen is empty; name the screen to grab by "
        "index (\"1\") or name (\"HDMI-1\")");
  if (x < 0 || y < 0 || width < 0 || height < 0)
    throw std::invalid_argument("the grab region " + std::to_string(x) + ", " + std::to_string(y) +
                                ", " + std::to_string(width) + " x " + std::to_string(height) +
                                " has a negative field");
  if (!(frame_period_ms > 0) || !std::isfinite(frame_period_ms))
    throw std::invalid_argument("frame_period_ms must be a finite value > 0, got " +
                                std::to_string(frame_period_ms));
}

// Shared by the camera (any thread) and the GUI thread's grabs.
struct ScreenGrabCamera::State {
  QPointer<QScreen> screen;  // GUI thread only; cleared when the screen goes away
  QObject* guard = nullptr;  // context of the screenRemoved connection (GUI thread)
  std::atomic<bool> connected{true};
  std::atomic<uint64_t> sequence{0};
  std::string who;   // "camera 'screen:1'"
  std::string name;  // the screen's name
  int index = -1;
  double dpr = 1;
  int x = 0, y = 0, width = 0, height = 0;  // device pixels
};

ScreenGrabCamera::ScreenGrabCamera(ScreenGrabOptions options)
    : options_(std::move(options)), state_(std::make_shared<State>()) {
  options_.Check();
  RequireGuiApplication("screen-grab camera on screen '" + options_.screen + "'");
  if (!OnGuiThread())
    throw std::logic_error("a ScreenGrabCamera must be created on the GUI thread");
  QScreen* screen = FindScreen(options_.screen);
  State& s = *state_;
  s.screen = screen;
  s.index = ScreenIndex(screen);
  s.name = screen->name().toStdString();
  s.who = "camera 'screen:" + std::to_string(s.index) + "'";
  s.dpr = screen->devicePixelRatio();
  const int sw = int(std::lround(screen->geometry().width() * s.dpr));
  const int sh = int(std::lround(screen->geometry().height() * s.dpr));
  s.x = options_.x;
  s.y = options_.y;
  s.width = options_.width > 0 ? options_.width : sw - s.x;
  s.height = options_.height > 0 ? options_.height : sh - s.y;
  if (s.width < 1 || s.height < 1 || s.x + s.width > sw || s.y + s.height > sh)
    throw std::invalid_argument("the grab region " + std::to_string(s.x) + ", " +
                                std::to_string(s.y) + ", " + std::to_string(s.width) + " x " +
                                std::to_string(s.height) + " leaves screen '" + s.name + "' (" +
                                std::to_string(sw) + " x " + std::to_string(sh) + ")");
  s.guard = new QObject();
  std::shared_ptr<State> state = state_;
  QObject::connect(qGuiApp, &QGuiApplication::screenRemoved, s.guard,
                   [state, screen](QScreen* removed) {
                     if (removed != screen) return;
                     state->screen = nullptr;
                     state->connected = false;
                   });
}

ScreenGrabCamera::~ScreenGrabCamera() {
  StopStream();
  if (OnGuiThread())
    delete state_->guard;
  else
    state_->guard->deleteLater();
}

CameraInfo ScreenGrabCamera::info() const {
  return {"screen:" + std::to_string(state_->index), "symphoto",
          "screen grab of '" + state_->name + "' " + std::to_string(state_->width) + " x " +
              std::to_string(state_->height),
          "", "screen-grab"};
}

CameraCapabilities ScreenGrabCamera::capabilities() const {
  CameraCapabilities c;
  c.width = state_->width;
  c.height = state_->height;
  c.has_exposure = false;
  c.exposure_min_us = 1;
  c.exposure_max_us = 1e7;
  c.has_gain = false;
  c.pixel_formats = {PixelFormat::kRGB8};
  c.software_trigger = true;  // a grab is taken when asked
  c.simulated = false;
  return c;
}

double ScreenGrabCamera::set_exposure_us(double exposure_us) {
  if (!std::isfinite(exposure_us) || exposure_us < 1 || exposure_us > 1e7)
    throw std::invalid_argument("exposure_us " + core::ShortNumber(exposure_us) + " is outside 1 .. 1e7 us");
  exposure_us_ = exposure_us;  // nominal: a grab has no exposure
  return exposure_us;
}

double ScreenGrabCamera::set_gain(double) {
  throw std::invalid_argument(state_->who + " has no gain control");
}

void ScreenGrabCamera::set_pixel_format(PixelFormat format) {
  if (format != PixelFormat::kRGB8)
    throw std::invalid_argument(state_->who + " only delivers RGB8, not " +
                                PixelFormatName(format));
}

bool ScreenGrabCamera::connected() const { return state_->connected; }

Frame ScreenGrabCamera::Snap(int timeout_ms) {
  if (timeout_ms <= 0)
    throw std::invalid_argument("Snap: timeout_ms must be > 0, got " + std::to_string(timeout_ms));
  std::shared_ptr<State> state = state_;
  const std::string gone = state->who + " lost its screen '" + state->name +
                           "' (unplugged?). Reconnect it and open the camera again.";
  if (!state->connected) throw DeviceError(core::FaultKind::kDisconnected, state->who, gone);
  auto image = std::make_shared<QImage>();
  const double t0 = NowSeconds();
  RunOnGuiThread(
      [state, image, gone] {
        if (!state->screen) throw DeviceError(core::FaultKind::kDisconnected, state->who, gone);
        const double d = state->dpr;
        const QPixmap pixmap = state->screen->grabWindow(
            0, int(std::lround(state->x / d)), int(std::lround(state->y / d)),
            int(std::lround(state->width / d)), int(std::lround(state->height / d)));
        *image = pixmap.toImage().convertToFormat(QImage::Format_RGB888);
      },
      timeout_ms, state->who);
  const double t1 = NowSeconds();
  last_grab_ms_ = (t1 - t0) * 1e3;
  if (image->isNull() || image->width() != state->width || image->height() != state->height)
    throw DeviceError(core::FaultKind::kConfiguration, state->who,
                      state->who + " grabbed a " + std::to_string(image->width()) + " x " +
                          std::to_string(image->height()) + " image instead of " +
                          std::to_string(state->width) + " x " + std::to_string(state->height) +
                          "; the screen's resolution or scaling changed. Open the camera again.");
  RawImage raw;
  raw.data = image->constBits();
  raw.size = size_t(image->sizeInBytes());
  raw.width = image->width();
  raw.height = image->height();
  raw.format = PixelFormat::kRGB8;
  raw.row_bytes = size_t(image->bytesPerLine());
  Frame f = ConvertRaw(raw, true);
  f.exposure_us = exposure_us_;
  f.gain = 1;
  f.sequence = state->sequence++;
  f.received_s = t1;
  return f;
}

void ScreenGrabCamera::StartStream(FrameCallback callback) {
  if (!callback) throw std::invalid_argument("StartStream needs a callback");
  if (streaming_) throw std::logic_error(state_->who + " is already streaming");
  const uint64_t gen = frames_.Start(std::move(callback));
  stop_stream_ = false;
  streaming_ = true;
  stream_thread_ = std::thread([this, gen] {
    const auto period = std::chrono::duration<double, std::milli>(options_.frame_period_ms);
    auto next = std::chrono::steady_clock::now();
    while (!stop_stream_ && state_->connected) {
      try {
        // A short timeout: StopStream() on the GUI thread waits for this thread at most that
        // long while the grab it asked for cannot run.
        frames_.Offer(Snap(int(std::max(200.0, options_.frame_period_ms * 2))), gen);
      } catch (const std::exception&) {
        break;  // the screen is gone or the GUI thread stopped; Snap() says which
      }
      next += std::chrono::duration_cast<std::chrono::steady_clock::duration>(period);
      std::this_thread::sleep_until(next);
    }
  });
}

void ScreenGrabCamera::StopStream() {
  if (!streaming_) return;
  stop_stream_ = true;
  if (stream_thread_.joinable()) stream_thread_.join();
  frames_.Stop();
  streaming_ = false;
}

}  // namespace sp::hw
