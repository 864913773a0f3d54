#include "hw/camera/virtual_camera.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "hw/camera/raw_conversion.h"
#include "core/base/format.h"

namespace sp::hw {

namespace {

// Noise stream kind of the virtual camera's frames (core's VirtualLab uses 0 and 1).
constexpr uint64_t kCameraStream = 7;

double NowSeconds() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

// The format of `bits` in a family, if it exists.
PixelFormat Mono(int bits) {
  switch (bits) {
    case 8:
      return PixelFormat::kMono8;
    case 10:
      return PixelFormat::kMono10;
    case 12:
      return PixelFormat::kMono12;
    case 14:
      return PixelFormat::kMono14;
    case 16:
      return PixelFormat::kMono16;
    default:
      return PixelFormat::kUnknown;
  }
}

PixelFormat BayerRG(int bits) {
  switch (bits) {
    case 8:
      return PixelFormat::kBayerRG8;
    case 10:
      return PixelFormat::kBayerRG10;
    case 12:
      return PixelFormat::kBayerRG12;
    case 16:
      return PixelFormat::kBayerRG16;
    default:
      return PixelFormat::kUnknown;
  }
}

PixelFormat Rgb(int bits) {
  switch (bits) {
    case 8:
      return PixelFormat::kRGB8;
    case 12:
      return PixelFormat::kRGB12;
    case 16:
      return PixelFormat::kRGB16;
    default:
      return PixelFormat::kUnknown;
  }
}

}  // namespace

void VirtualCameraOptions::Check() const {
  sensor.Check();
  if (!(frame_period_ms > 0) || !std::isfinite(frame_period_ms))
    throw std::invalid_argument("frame_period_ms must be a finite value > 0, got " +
                                std::to_string(frame_period_ms));
}

VirtualCamera::VirtualCamera(std::shared_ptr<const core::SceneTransport> scene,
                             std::shared_ptr<VirtualProjector> projector,
                             VirtualCameraOptions options)
    : scene_(std::move(scene)), projector_(std::move(projector)), options_(std::move(options)) {
  if (!scene_) throw std::invalid_argument("VirtualCamera needs a scene, got a null pointer");
  if (!projector_)
    throw std::invalid_argument("VirtualCamera needs a virtual projector, got a null pointer");
  options_.Check();
  frame_period_ms_ = options_.frame_period_ms;
  if (scene_->channels() != 1 && scene_->channels() != 3)
    throw std::invalid_argument("VirtualCamera needs a scene of 1 or 3 channels, got " +
                                std::to_string(scene_->channels()));
  if (projector_->width() != scene_->width() || projector_->height() != scene_->height())
    throw std::invalid_argument("the virtual projector (" + std::to_string(projector_->width()) +
                                " x " + std::to_string(projector_->height()) +
                                ") must match the scene's " + std::to_string(scene_->width()) +
                                " x " + std::to_string(scene_->height()) + " rays");
  if (options_.sensor.bayer && scene_->channels() == 3 &&
      (scene_->width() < 2 || scene_->height() < 2))
    throw std::invalid_argument("a Bayer sensor needs a scene of at least 2 x 2 rays");
  const std::vector<PixelFormat> formats = Formats();
  const int bits = options_.sensor.bits;
  PixelFormat native = formats.back();  // the 16-bit container
  for (PixelFormat f : formats)
    if (PixelFormatBits(f) == bits) native = f;
  format_ = native;
  exposure_us_ = options_.sensor.base_exposure_us;
}

VirtualCamera::~VirtualCamera() { StopStream(); }

std::vector<PixelFormat> VirtualCamera::Formats() const {
  const bool mosaic = options_.sensor.bayer && scene_->channels() == 3;
  PixelFormat (*family)(int) = scene_->channels() == 1 ? Mono : mosaic ? BayerRG : Rgb;
  std::vector<PixelFormat> out;
  for (int bits : {8, options_.sensor.bits, 16}) {
    const PixelFormat f = family(bits);
    if (f != PixelFormat::kUnknown && std::find(out.begin(), out.end(), f) == out.end())
      out.push_back(f);
  }
  return out;
}

CameraInfo VirtualCamera::info() const {
  // One device whatever the scene in front of it: a calibration records the model, so the
  // scene (which the id virtual:<scene> chose) is not part of it.
  return {"virtual", "symphoto", "virtual lab camera", "", "virtual"};
}

CameraCapabilities VirtualCamera::capabilities() const {
  CameraCapabilities c;
  c.width = scene_->width();
  c.height = scene_->height();
  c.has_exposure = true;
  c.exposure_min_us = 1;
  c.exposure_max_us = 1e7;
  c.has_gain = true;
  c.gain_min = 1;
  c.gain_max = 16;
  c.pixel_formats = Formats();
  c.has_frame_rate = true;
  c.frame_rate_min = 1;
  c.frame_rate_max = 100;
  c.software_trigger = true;
  c.simulated = true;
  return c;
}

double VirtualCamera::set_exposure_us(double exposure_us) {
  CheckFault();
  if (!std::isfinite(exposure_us) || exposure_us < 1 || exposure_us > 1e7)
    throw std::invalid_argument("exposure_us " + core::ShortNumber(exposure_us) +
                                " is outside the virtual camera's range 1 .. 1e7 us");
  exposure_us_ = exposure_us;
  return exposure_us;
}

double VirtualCamera::set_frame_rate(double frames_per_s) {
  CheckFault();
  if (!std::isfinite(frames_per_s) || frames_per_s < 1 || frames_per_s > 100)
    throw std::invalid_argument("frame rate " + core::ShortNumber(frames_per_s) +
                                " is outside the virtual camera's range 1 .. 100 frames/s");
  frame_period_ms_ = 1000 / frames_per_s;
  return frames_per_s;
}

double VirtualCamera::set_gain(double gain) {
  CheckFault();
  if (!std::isfinite(gain) || gain < 1 || gain > 16)
    throw std::invalid_argument("gain " + core::ShortNumber(gain) +
                                " is outside the virtual camera's range 1 .. 16");
  gain_ = gain;
  return gain;
}

void VirtualCamera::set_pixel_format(PixelFormat format) {
  CheckFault();
  const std::vector<PixelFormat> formats = Formats();
  if (std::find(formats.begin(), formats.end(), format) == formats.end()) {
    std::string offered;
    for (PixelFormat f : formats) offered += (offered.empty() ? "" : ", ") + PixelFormatName(f);
    throw std::invalid_argument("the virtual camera does not offer pixel format " +
                                PixelFormatName(format) + "; it offers " + offered);
  }
  format_ = format;
}

void VirtualCamera::CheckFault() const {
  if (fault_ == Fault::kDisconnected)
    throw DeviceError(
        core::FaultKind::kDisconnected, "camera 'virtual'",
        "camera 'virtual' was disconnected. Check its cable and power, reopen it and hand the "
        "new camera to the rig.");
}

Frame VirtualCamera::Render() {
  const int w = scene_->width(), h = scene_->height();
  const int64_t n = scene_->rays();
  const int chans = scene_->channels();
  core::Image p = projector_->pattern();
  if (p.cols() != 1 && p.cols() != chans) p = p.rowwise().mean().eval();  // colour on grey
  core::Image radiance = scene_->Apply(p);
  const double b = projector_->black_level();
  if (b > 0) {
    std::lock_guard<std::mutex> lock(flood_mutex_);
    if (flood_.size() == 0) flood_ = scene_->Apply(core::Image::Ones(n, 1));
    radiance = (1 - b) * radiance + b * flood_;
  }
  radiance = radiance.cwiseMax(0.0);  // light is never negative (round-off of a scene)
  if (!core::AllFinite(radiance))
    throw DeviceError(core::FaultKind::kConfiguration, "camera 'virtual'",
                      "camera 'virtual': scene '" + scene_->name() +
                          "' returned non-finite radiance; the scene is broken");
  const bool mosaic = options_.sensor.bayer && chans == 3;
  if (mosaic) radiance = core::BayerMosaic(radiance, w, h);

  core::CameraModelOptions o = options_.sensor;
  o.gain_e_per_dn /= gain_;
  const double exposure = exposure_us_;
  const uint64_t k = sequence_++;
  core::NoiseStream noise(options_.seed, kCameraStream, k, 0);
  const core::Frame sensor = core::SimulateExposure(radiance, exposure, o, noise);

  // The sensor's DN in the format's container: shifted up (a 12-bit ADC in Mono16 fills its
  // top bits) or down (Mono8 keeps the top 8 bits).
  const PixelFormat format = format_;
  const int fbits = PixelFormatBits(format);
  const int shift = fbits - o.bits;
  const int samples = PixelFormatSamples(format);
  const Eigen::Index cols = sensor.dn.cols();
  std::vector<uint8_t> bytes(PixelFormatRowBytes(format, w) * size_t(h));
  for (int64_t r = 0; r < n; ++r) {
    for (int s = 0; s < samples; ++s) {
      const unsigned dn = sensor.dn(r, std::min<Eigen::Index>(s, cols - 1));
      const unsigned v = shift >= 0 ? dn << shift : dn >> (-shift);
      const size_t i = size_t(r) * size_t(samples) + size_t(s);
      if (fbits > 8) {
        const uint16_t v16 = uint16_t(v);
        std::memcpy(&bytes[2 * i], &v16, 2);  // little-endian host, as the conversion expects
      } else {
        bytes[i] = uint8_t(v);
      }
    }
  }
  RawImage raw;
  raw.data = bytes.data();
  raw.size = bytes.size();
  raw.width = w;
  raw.height = h;
  raw.format = format;
  Frame f = ConvertRaw(raw, demosaic());
  f.exposure_us = exposure;
  f.gain = gain_;
  f.sequence = k;
  f.received_s = NowSeconds();
  return f;
}

Frame VirtualCamera::Snap(int timeout_ms) {
  if (timeout_ms <= 0)
    throw std::invalid_argument("Snap: timeout_ms must be > 0, got " + std::to_string(timeout_ms));
  if (streaming_)
    throw std::logic_error("camera 'virtual' is streaming; call StopStream() before Snap()");
  CheckFault();
  if (fault_ == Fault::kTimeout)
    throw DeviceError(core::FaultKind::kTimeout, "camera 'virtual'",
                      "camera 'virtual' delivered no frame within " + std::to_string(timeout_ms) +
                          " ms of a software trigger, although it answers. Check the trigger "
                          "settings, or raise the frame timeout.");
  return Render();
}

void VirtualCamera::StartStream(FrameCallback callback) {
  if (!callback) throw std::invalid_argument("StartStream needs a callback");
  if (streaming_) throw std::logic_error("camera 'virtual' is already streaming");
  CheckFault();
  const uint64_t gen = frames_.Start(std::move(callback));
  stop_stream_ = false;
  streaming_ = true;
  stream_thread_ = std::thread([this, gen] {
    auto next = std::chrono::steady_clock::now();
    while (!stop_stream_ && fault_ != Fault::kDisconnected) {
      try {
        frames_.Offer(Render(), gen);
      } catch (const std::exception&) {
        break;  // a broken scene ends the live view; Snap() reports the reason
      }
      const auto period = std::chrono::duration<double, std::milli>(frame_period_ms_.load());
      next += std::chrono::duration_cast<std::chrono::steady_clock::duration>(period);
      std::this_thread::sleep_until(next);
    }
  });
}

void VirtualCamera::StopStream() {
  if (!streaming_) return;
  stop_stream_ = true;
  if (stream_thread_.joinable()) stream_thread_.join();
  frames_.Stop();
  streaming_ = false;
}

}  // namespace sp::hw
