#include "hw/rig/rig.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <stdexcept>
#include <string>
#include <utility>

#include "core/sensor/hdr.h"
#include "core/sensor/repeat_noise.h"
#include "hw/camera/demosaic.h"
#include "core/base/format.h"

namespace sp::hw {

namespace {

double NowSeconds() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

// A pattern or prediction of 1 column applies to every channel.
core::Image Broadcast(const core::Image& p, int channels) {
  if (p.cols() == channels) return p;
  return p.col(0).replicate(1, channels);
}

bool IsFlood(const core::Image& p) { return p.cols() == 1 && (p.array() == 1.0).all(); }

// Restores the camera's demosaic setting when the rig is done with it.
class DemosaicOff {
 public:
  DemosaicOff(Camera& camera, bool off) : camera_(camera), before_(camera.demosaic()) {
    if (off) camera_.set_demosaic(false);
  }
  ~DemosaicOff() { camera_.set_demosaic(before_); }
  DemosaicOff(const DemosaicOff&) = delete;
  DemosaicOff& operator=(const DemosaicOff&) = delete;

 private:
  Camera& camera_;
  bool before_;
};

}  // namespace

struct Rig::Hdr {
  core::HdrImage image;              // sensor domain
  std::vector<double> exposures_us;  // taken, longest first
  int planned = 0;
  int extended = 0;
};

void RigOptions::Check() const {
  camera.Check();
  if (!pixel_format.empty() && ParsePixelFormat(pixel_format) == PixelFormat::kUnknown)
    throw std::invalid_argument(
        "RigOptions::pixel_format '" + pixel_format +
        "' is not a format hw converts; supported: " + SupportedPixelFormatNames());
  if (!std::isfinite(gain))
    throw std::invalid_argument("RigOptions::gain must be finite, got " + core::ShortNumber(gain));
  if (frame_timeout_ms < 1)
    throw std::invalid_argument("the frame timeout must be at least 1 ms, got " +
                                std::to_string(frame_timeout_ms));
  if (show_timeout_ms < 1)
    throw std::invalid_argument("the pattern show timeout must be at least 1 ms, got " +
                                std::to_string(show_timeout_ms));
  if (discard_frames_after_exposure_change < 0 || discard_frames_after_exposure_change > 10)
    throw std::invalid_argument(
        "RigOptions::discard_frames_after_exposure_change must be in "
        "[0, 10], got " +
        std::to_string(discard_frames_after_exposure_change));
  if (noise_repeats < 0 || noise_repeats > 64)
    throw std::invalid_argument("the noise from repeats takes 2 to 64 captures of each pattern (0: "
                                "the model's noise), got " + std::to_string(noise_repeats));
  if (!(renormalise_min_snr > 0) || !std::isfinite(renormalise_min_snr))
    throw std::invalid_argument("RigOptions::renormalise_min_snr must be a finite value > 0, got " +
                                std::to_string(renormalise_min_snr));
}

Rig::Rig(std::shared_ptr<Projector> projector, std::shared_ptr<Camera> camera, RigOptions options,
         PixelMap map)
    : projector_(std::move(projector)), camera_(std::move(camera)), options_(std::move(options)) {
  if (!projector_) throw std::invalid_argument("Rig needs a projector, got a null pointer");
  if (!camera_) throw std::invalid_argument("Rig needs a camera, got a null pointer");
  options_.Check();
  map_ = map.Resolved(projector_->width(), projector_->height());
  SetUpCamera(*camera_);
  channels_ = PixelFormatColourChannels(format_);
  map_.Check(projector_->width(), projector_->height(), camera_width_, camera_height_);
}

void Rig::SetUpCamera(Camera& camera) {
  const std::string name = "camera '" + camera.info().id + "'";
  const PixelFormat current = camera.pixel_format();
  const PixelFormat format =
      options_.pixel_format.empty() ? current : ParsePixelFormat(options_.pixel_format);
  if (format == PixelFormat::kUnknown)
    throw std::invalid_argument(name +
                                " is set to a pixel format hw does not convert; set "
                                "RigOptions::pixel_format to one of " +
                                SupportedPixelFormatNames());
  const int bits = PixelFormatBits(format);
  if (bits != options_.camera.bits)
    throw std::invalid_argument(
        "the rig's noise model is for " + std::to_string(options_.camera.bits) +
        "-bit data (RigOptions::camera.bits), but " + name + " is to deliver " +
        PixelFormatName(format) + " (" + std::to_string(bits) + " bits); make them agree");
  const CameraCapabilities caps = camera.capabilities();
  const core::CameraModelOptions& o = options_.camera;
  if (!caps.has_exposure && o.max_exposures > 1)
    throw std::invalid_argument(name + " has no exposure control; an HDR bracket of " +
                                std::to_string(o.max_exposures) +
                                " exposures would merge identical images. Set "
                                "RigOptions::camera.max_exposures = 1");
  if (caps.has_exposure)
    for (double e : o.Bracket())
      if (e < caps.exposure_min_us || e > caps.exposure_max_us)
        throw std::invalid_argument(
            "the HDR bracket (" + core::ShortNumber(o.exposure_us(o.max_exposures - 1)) + " .. " +
            core::ShortNumber(o.exposure_us(0)) + " us) leaves " + name + "'s exposure range " +
            core::ShortNumber(caps.exposure_min_us) + " .. " + core::ShortNumber(caps.exposure_max_us) +
            " us; change RigOptions::camera.base_exposure_us, bracket_stops or max_exposures");
  const Cfa cfa = PixelFormatCfa(format);
  if (cfa != Cfa::kNone && (caps.width < 2 || caps.height < 2))
    throw std::invalid_argument(name + " is a Bayer camera with frames below 2 x 2 pixels");
  if (format_ != PixelFormat::kUnknown &&
      PixelFormatColourChannels(format) != PixelFormatColourChannels(format_))
    throw std::invalid_argument(name + " delivers " + PixelFormatName(format) +
                                ", but the rig measures " + std::to_string(channels_) +
                                " channel(s); hand it a camera of the same kind");
  // Everything checked: set the camera up.
  if (format != current) camera.set_pixel_format(format);
  if (options_.gain >= 0) camera.set_gain(options_.gain);
  format_ = format;
  cfa_ = cfa;
  camera_width_ = caps.width;
  camera_height_ = caps.height;
  simulated_ = caps.simulated;
}

void Rig::SetCamera(std::shared_ptr<Camera> camera) {
  if (!camera) throw std::invalid_argument("SetCamera needs a camera, got a null pointer");
  SetUpCamera(*camera);
  map_.Check(projector_->width(), projector_->height(), camera_width_, camera_height_);
  camera_ = std::move(camera);
  have_black_ = false;
  have_flood_ = false;
}

void Rig::SetProjector(std::shared_ptr<Projector> projector) {
  if (!projector) throw std::invalid_argument("SetProjector needs a projector, got a null pointer");
  map_.Check(projector->width(), projector->height(), camera_width_, camera_height_);
  projector_ = std::move(projector);
  have_black_ = false;
  have_flood_ = false;
}

std::string Rig::Where() const {
  return "rig: capture " + std::to_string(stats_.captures) + ", " + step_;
}

void Rig::ShowRays(const core::Image& pattern) {
  const core::Image image = map_.ToProjector(pattern, projector_->width(), projector_->height());
  step_ = "showing the pattern on " + projector_->info().id;
  projector_->Show(image, options_.show_timeout_ms);
}

core::Frame Rig::TakeFrame(double exposure_us) {
  const std::string name = "camera '" + camera_->info().id + "'";
  step_ = "frame at " + core::ShortNumber(exposure_us) + " us";
  const double applied = camera_->set_exposure_us(exposure_us);
  for (int i = 0; i < options_.discard_frames_after_exposure_change; ++i) {
    camera_->Snap(options_.frame_timeout_ms);
    ++stats_.frames;
  }
  const Frame f = camera_->Snap(options_.frame_timeout_ms);
  ++stats_.frames;
  const int cols = cfa_ != Cfa::kNone ? 1 : channels_;
  if (f.format != format_)
    throw DeviceError(core::FaultKind::kConfiguration, name,
                      name + " delivered a " + PixelFormatName(f.format) +
                          " frame, but the rig is set up for " + PixelFormatName(format_) +
                          " (its noise model is for " + std::to_string(options_.camera.bits) +
                          "-bit data). Set the camera back to " + PixelFormatName(format_) +
                          ", or change RigOptions::pixel_format and camera.bits, and retry.");
  if (f.width != camera_width_ || f.height != camera_height_ || f.channels != cols)
    throw DeviceError(core::FaultKind::kConfiguration, name,
                      name + " delivered a " + std::to_string(f.width) + " x " +
                          std::to_string(f.height) + " frame of " + std::to_string(f.channels) +
                          " channel(s) instead of " + std::to_string(camera_width_) + " x " +
                          std::to_string(camera_height_) + " x " + std::to_string(cols) +
                          ". Restore its region of interest, or reopen it, and retry.");
  return ToSensorFrame(f, applied);
}

void Rig::ShowProjectorImage(const core::Image& image) {
  step_ = "showing a projector image on " + projector_->info().id;
  try {
    projector_->Show(image, options_.show_timeout_ms);
  } catch (const DeviceError& e) {
    throw DeviceError(e.kind(), e.device(), std::string(e.what()) + " [rig: " + step_ + "]");
  }
  step_.clear();
}

core::Frame Rig::TakeSensorFrame(double exposure_us) {
  DemosaicOff raw(*camera_, cfa_ != Cfa::kNone);
  core::Frame f;
  try {
    f = TakeFrame(exposure_us);
  } catch (const DeviceError& e) {
    throw DeviceError(e.kind(), e.device(), std::string(e.what()) + " [rig: " + step_ + "]");
  }
  step_.clear();
  return f;
}

Rig::Hdr Rig::TakeHdr(const core::ExposurePlan& plan) {
  const core::CameraModelOptions& o = options_.camera;
  Hdr h;
  std::vector<core::Frame> frames;
  auto take = [&](int k) {
    frames.push_back(TakeFrame(o.exposure_us(k)));
    h.exposures_us.push_back(frames.back().exposure_us);
  };
  for (int k : plan.bracket_index) take(k);
  h.planned = int(frames.size());
  int last = plan.bracket_index.back();
  // Brighter than planned: shorter exposures until the shortest has room, or the bracket ends.
  while (last + 1 < o.max_exposures && core::NeedsShorterExposure(frames.back(), o)) {
    take(++last);
    ++h.extended;
  }
  step_ = "merging " + std::to_string(frames.size()) + " exposures";
  try {
    h.image = core::MergeExposures(frames, o);
  } catch (const std::invalid_argument& e) {
    throw DeviceError(core::FaultKind::kConfiguration, "camera '" + camera_->info().id + "'",
                      "camera '" + camera_->info().id + "': its frames could not be merged (" +
                          e.what() + "); check that it applies the exposure times it is given");
  }
  if (simulated_) stats_.device_s += o.HdrSeconds(h.exposures_us);
  return h;
}

Rig::Hdr Rig::TakeMeasuredHdr(const core::ExposurePlan& plan, int repeats) {
  Hdr first = TakeHdr(plan);
  if (repeats < 2) return first;
  // The later repeats take the exposures the first one ended with (it may have added shorter
  // ones), so that all of them measure the same thing.
  core::ExposurePlan same;
  same.bracket_index = plan.bracket_index;
  for (int k = 0; k < first.extended; ++k) same.bracket_index.push_back(same.bracket_index.back() + 1);
  std::vector<core::HdrImage> images;
  images.push_back(std::move(first.image));
  Hdr out = std::move(first);
  for (int r = 1; r < repeats; ++r) {
    Hdr h = TakeHdr(same);
    images.push_back(std::move(h.image));
    out.exposures_us.insert(out.exposures_us.end(), h.exposures_us.begin(), h.exposures_us.end());
    out.extended += h.extended;
  }
  // One DN step, in radiance at the longest exposure taken, squared over 12: the least noise of
  // a value, which repeats that agree (a screen grab's) would otherwise put at 0.
  const core::CameraModelOptions& o = options_.camera;
  const double longest = o.exposure_us(same.bracket_index.front());
  const double step = o.gain_e_per_dn / (o.sensitivity_e_per_unit_us * longest);
  const core::RepeatNoise r = core::MeanOfRepeats(images, step * step / 12);
  out.image = r.image;
  stats_.repeat_measured_variance += r.measured_sum;
  stats_.repeat_model_variance += r.model_sum;
  return out;
}

void Rig::ToRays(const Hdr& hdr, core::Image* value, core::Image* variance) const {
  const double g = 1 / (1 - options_.camera.projector_black_level);
  core::Image v = (hdr.image.value - black_) * g;
  core::Image var = (hdr.image.variance + black_var_) * (g * g);
  if (cfa_ != Cfa::kNone) {
    core::Image rgb, rgb_var;
    DemosaicImage(v, &var, camera_width_, camera_height_, cfa_, &rgb, &rgb_var);
    v = std::move(rgb);
    var = std::move(rgb_var);
  }
  map_.ToRays(v, var, camera_width_, camera_height_, value, variance);
}

void Rig::TakeBlackFrame() {
  const core::CameraModelOptions& o = options_.camera;
  ShowRays(core::Image::Zero(map_.rays(), 1));
  const int64_t n = int64_t(camera_width_) * camera_height_;
  const int cols = cfa_ != Cfa::kNone ? 1 : channels_;
  core::Image sum = core::Image::Zero(n, cols), sum_var = core::Image::Zero(n, cols);
  if (options_.noise_repeats >= 2) {
    // The black-level frame is a mean of repeats already: its variance measured from them.
    const Hdr h = TakeMeasuredHdr(core::FullBracket(o),
                                  std::max(o.black_frame_captures, options_.noise_repeats));
    black_ = h.image.value;
    black_var_ = h.image.variance;
  } else {
    const int m = o.black_frame_captures;
    for (int i = 0; i < m; ++i) {
      const Hdr h = TakeHdr(core::FullBracket(o));
      sum += h.image.value;
      sum_var += h.image.variance;
    }
    // Mean of m independent images: its variance is the sum of theirs over m^2.
    black_ = sum / double(m);
    black_var_ = sum_var / (double(m) * double(m));
  }
  have_black_ = true;
  ++stats_.black_frames_taken;
  // Over the rays, for planning (the black frame is what every capture sits on).
  core::Image v = black_, var = black_var_;
  if (cfa_ != Cfa::kNone) {
    core::Image rgb, rgb_var;
    DemosaicImage(black_, &black_var_, camera_width_, camera_height_, cfa_, &rgb, &rgb_var);
    v = std::move(rgb);
    var = std::move(rgb_var);
  }
  map_.ToRays(v, var, camera_width_, camera_height_, &black_rays_, &black_rays_var_);
}

void Rig::TakeFloodlit() {
  ShowRays(core::Image::Ones(map_.rays(), 1));
  const Hdr h = TakeMeasuredHdr(core::FullBracket(options_.camera), options_.noise_repeats);
  ToRays(h, &flood_, &flood_var_);
  have_flood_ = true;
}

core::ExposurePlan Rig::Plan(const core::Pattern& pattern, const core::Image& p) const {
  const core::CameraModelOptions& o = options_.camera;
  const core::Image& pred = pattern.predicted;
  if (pred.size() == 0 || pred.rows() != map_.rays() ||
      (pred.cols() != 1 && pred.cols() != channels_) || !core::AllFinite(pred))
    return core::FullBracket(o);
  const double b = o.projector_black_level;
  // The predicted signal (black removed, as the engine sees it) and what the camera will see:
  // the signal on top of the black-level frame.
  const core::Image signal = (1 - b) * Broadcast(pred, channels_).cwiseMax(0.0);
  const double signal_max = signal.size() ? signal.maxCoeff() : 0.0;
  if (!(signal_max > 0)) return core::FullBracket(o);
  const core::Image black = black_rays_.cwiseMax(0.0);
  const core::Image seen = signal + black;
  double max_seen = seen.maxCoeff();
  if (b > 0) {
    // A lit ray sees about T 1 = black / b: a bound on what a coarse prediction may
    // underestimate. The black frame less three deviations, so its noise does not pass for
    // light in a dark scene.
    const core::Image lit = Broadcast(p, channels_).cwiseMax(0.0).cwiseMin(1.0);
    const core::Image black_lo = (black_rays_ - 3 * black_rays_var_.cwiseSqrt()).cwiseMax(0.0);
    const core::Image bound = black + ((1 - b) / b) * lit.cwiseProduct(black_lo);
    max_seen = std::max(max_seen, bound.maxCoeff());
  }
  const double floor = o.plan_ignore_below * signal_max;
  double min_seen = std::numeric_limits<double>::infinity();
  for (Eigen::Index c = 0; c < signal.cols(); ++c)
    for (Eigen::Index r = 0; r < signal.rows(); ++r)
      if (signal(r, c) > floor) min_seen = std::min(min_seen, seen(r, c));
  return core::PlanExposures(max_seen, min_seen, o);
}

double Rig::Renormalise(const core::Image& p, core::Image* value, core::Image* variance) {
  double last = 1;
  const double k = options_.renormalise_min_snr;
  for (int c = 0; c < channels_; ++c) {
    const Eigen::Index pc = p.cols() == 1 ? 0 : c;
    const double target = flood_.col(c).dot(p.col(pc));
    const double target_var = flood_var_.col(c).dot(p.col(pc).cwiseAbs2());
    const double measured = value->col(c).sum();
    const double measured_var = variance->col(c).sum();
    // Both sums must stand clear of their noise before one is divided by the other; otherwise
    // the capture is left as measured (scale 1).
    if (!(target > k * std::sqrt(target_var)) || !(measured > k * std::sqrt(measured_var)))
      continue;
    const double s = target / measured;
    value->col(c) *= s;
    variance->col(c) *= s * s;
    ++stats_.renormalised;
    last = s;
  }
  stats_.last_renormalisation = last;
  return last;
}

core::Capture Rig::Acquire(const core::Pattern& pattern) {
  const double t0 = NowSeconds();
  const int64_t n = map_.rays();
  for (const core::Block& b : pattern.lit)
    if (b.w < 0 || b.h < 0 || b.x < 0 || b.y < 0 || b.x + b.w > width() || b.y + b.h > height())
      throw std::invalid_argument("lit block (" + std::to_string(b.x) + ", " + std::to_string(b.y) +
                                  ", " + std::to_string(b.w) + " x " + std::to_string(b.h) +
                                  ") leaves the " + std::to_string(width()) + " x " +
                                  std::to_string(height()) + " ray image");
  const core::Image p = pattern.Rasterize(width(), height());
  if (p.rows() != n || (p.cols() != 1 && p.cols() != channels_))
    throw std::invalid_argument("pattern of " + std::to_string(p.rows()) + " x " +
                                std::to_string(p.cols()) + " does not match the rig's " +
                                std::to_string(n) + " rays x " + std::to_string(channels_) +
                                " channels");
  core::RequireProjectorRange(p);

  const double device_s0 = stats_.device_s;
  core::Capture cap;
  int64_t taken = 0, saturated = 0, extended = 0;
  try {
    DemosaicOff raw(*camera_, cfa_ != Cfa::kNone);
    if (!have_black_) TakeBlackFrame();
    const bool flood = IsFlood(p);
    if (options_.renormalise_to_floodlit && !have_flood_ && !flood) TakeFloodlit();
    ShowRays(p);
    const Hdr h = TakeMeasuredHdr(Plan(pattern, p), options_.noise_repeats);
    ToRays(h, &cap.value, &cap.variance);
    if (h.image.saturated_count > 0) {
      // A ray is saturated when any camera sample it is read from is: the flags go through the
      // same demosaic and map as the image (their weights are non-negative).
      core::Image flags = h.image.saturated.cast<double>();
      if (cfa_ != Cfa::kNone) {
        core::Image rgb;
        DemosaicImage(flags, nullptr, camera_width_, camera_height_, cfa_, &rgb, nullptr);
        flags = std::move(rgb);
      }
      core::Image ray_flags;
      map_.ToRays(flags, flags, camera_width_, camera_height_, &ray_flags, nullptr);
      cap.saturated = (ray_flags.array() > 0).cast<uint8_t>();
    }
    if (options_.renormalise_to_floodlit) {
      if (!have_flood_ && flood) {
        flood_ = cap.value;
        flood_var_ = cap.variance;
        have_flood_ = true;
      }
      Renormalise(p, &cap.value, &cap.variance);
    }
    taken = int64_t(h.exposures_us.size());
    extended = h.extended;
    saturated = h.image.saturated_count;
  } catch (const DeviceError& e) {
    throw DeviceError(e.kind(), e.device(), std::string(e.what()) + " [" + Where() + "]");
  }
  int64_t row = 0;
  int ch = 0;
  if (!core::AllFinite(cap.value, &row, &ch) || !core::AllFinite(cap.variance) ||
      (cap.variance.array() < 0).any())
    throw core::MeasurementError("rig: capture " + std::to_string(stats_.captures) +
                                 " has a non-finite value or variance (ray " + std::to_string(row) +
                                 ", channel " + std::to_string(ch) +
                                 "); check the camera's noise model (RigOptions::camera)");
  ++stats_.captures;
  stats_.exposures_taken += taken;
  // Against the full bracket of each HDR image taken (noise_repeats of them, with repeats).
  const int64_t images = std::max(1, options_.noise_repeats);
  stats_.exposures_skipped += std::max<int64_t>(0, images * options_.camera.max_exposures - taken);
  stats_.exposures_extended += extended;
  stats_.saturated_values += saturated;
  if (!simulated_) stats_.device_s += NowSeconds() - t0;
  cap.simulated_s = stats_.device_s - device_s0;
  step_.clear();
  return cap;
}

}  // namespace sp::hw
