#include "core/lab/virtual_lab.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <utility>

namespace sp::core {

namespace {

// Noise stream kinds (the `stream` key of NoiseStream).
constexpr uint64_t kPatternStream = 0;
constexpr uint64_t kBlackStream = 1;

// A pattern or prediction of 1 column applies to every channel.
Image Broadcast(const Image& p, int channels) {
  if (p.cols() == channels) return p;
  return p.col(0).replicate(1, channels);
}

}  // namespace

VirtualLab::VirtualLab(std::shared_ptr<const SceneTransport> scene, CameraModelOptions options,
                       uint64_t seed)
    : scene_(std::move(scene)), options_(options), seed_(seed) {
  if (!scene_) throw std::invalid_argument("VirtualLab needs a scene, got a null pointer");
  options_.Check();
  if (scene_->channels() != 1 && scene_->channels() != 3)
    throw std::invalid_argument("VirtualLab needs a scene of 1 or 3 channels, got " +
                                std::to_string(scene_->channels()));
  if (scene_->width() < 1 || scene_->height() < 1)
    throw std::invalid_argument("VirtualLab needs a scene of at least 1 x 1 rays");
  if (mosaic() && (scene_->width() < 2 || scene_->height() < 2))
    throw std::invalid_argument("a Bayer sensor needs a scene of at least 2 x 2 rays, got " +
                                std::to_string(scene_->width()) + " x " +
                                std::to_string(scene_->height()));
}

Image VirtualLab::Exact(const Image& pattern) const {
  if (pattern.rows() != scene_->rays() ||
      (pattern.cols() != 1 && pattern.cols() != scene_->channels()))
    throw std::invalid_argument("pattern of " + std::to_string(pattern.rows()) + " x " +
                                std::to_string(pattern.cols()) + " does not match the scene's " +
                                std::to_string(scene_->rays()) + " rays x " +
                                std::to_string(scene_->channels()) + " channels");
  return scene_->Apply(pattern);
}

Image VirtualLab::ToSensor(const Image& radiance) const {
  return mosaic() ? BayerMosaic(radiance, width(), height()) : radiance;
}

Image VirtualLab::black_frame() const {
  if (!have_black_) return Image();
  if (!mosaic()) return black_;
  Image v;
  BayerDemosaic(black_, black_var_, width(), height(), &v, nullptr);
  return v;
}

Image VirtualLab::black_frame_variance() const {
  if (!have_black_) return Image();
  if (!mosaic()) return black_var_;
  Image v;
  BayerDemosaic(black_, black_var_, width(), height(), nullptr, &v);
  return v;
}

Image VirtualLab::Radiance(const Image& p) {
  const double b = options_.projector_black_level;
  // T (b 1 + (1 - b) p) = b T 1 + (1 - b) T p: T 1 is computed once, and block patterns stay
  // sparse.
  Image r = Exact(p);
  if (b > 0) {
    if (flood_.size() == 0) flood_ = Exact(Image::Ones(scene_->rays(), 1));
    r = (1 - b) * r + b * flood_;
  }
  int64_t row = 0;
  int ch = 0;
  if (r.rows() != scene_->rays() || r.cols() != scene_->channels())
    throw MeasurementError("scene '" + scene_->name() + "' returned an image of the wrong size");
  if (!AllFinite(r, &row, &ch))
    throw MeasurementError("scene '" + scene_->name() + "' returned non-finite radiance at ray " +
                           std::to_string(row) + ", channel " + std::to_string(ch));
  return r;
}

void VirtualLab::TakeBlackFrame() {
  const int64_t n = scene_->rays();
  const int sensor_cols = mosaic() ? 1 : scene_->channels();
  black_ = Image::Zero(n, sensor_cols);
  black_var_ = Image::Zero(n, sensor_cols);
  black_frame_s_ = 0;
  if (options_.projector_black_level > 0) {
    // The all-black pattern: the scene under the projector's black level alone.
    const Image sensor = ToSensor(Radiance(Image::Zero(n, 1)));
    const int m = options_.black_frame_captures;
    for (int i = 0; i < m; ++i) {
      const HdrCapture h = CaptureHdr(sensor, FullBracket(options_), options_, [&](int k) {
        return NoiseStream(seed_, kBlackStream, uint64_t(i), uint64_t(k));
      });
      black_ += h.image.value;
      black_var_ += h.image.variance;
      black_frame_s_ += h.simulated_s;
    }
    // Mean of m independent images: its variance is the sum of theirs over m^2.
    black_ /= double(m);
    black_var_ /= double(m) * double(m);
  }
  have_black_ = true;
}

ExposurePlan VirtualLab::Plan(const Pattern& pattern, const Image& p) const {
  const Image& pred = pattern.predicted;
  const int chans = scene_->channels();
  if (pred.size() == 0 || pred.rows() != scene_->rays() ||
      (pred.cols() != 1 && pred.cols() != chans) || !AllFinite(pred))
    return FullBracket(options_);
  const double b = options_.projector_black_level;
  // Predicted signal in the sensor's domain, and the radiance the camera will see with it.
  const Image signal = ToSensor((1 - b) * Broadcast(pred, chans).cwiseMax(0.0));
  const double signal_max = signal.size() ? signal.maxCoeff() : 0.0;
  if (!(signal_max > 0)) return FullBracket(options_);
  const Image black = black_.cwiseMax(0.0);
  const Image seen = signal + black;
  double max_seen = seen.maxCoeff();
  if (b > 0 && options_.plan_flood_bound) {
    // A lit pixel sees about T 1 (the black frame over b): a bound on what a coarse prediction
    // may underestimate (a rank-1 estimate spreads a lit block's direct light). The black frame
    // less three deviations, so that its noise over b does not pass for light in a dark scene.
    const Image lit = ToSensor(Broadcast(p, chans).cwiseMax(0.0).cwiseMin(1.0));
    const Image black_lo = (black_ - 3 * black_var_.cwiseSqrt()).cwiseMax(0.0);
    const Image bound = black + ((1 - b) / b) * lit.cwiseProduct(black_lo);
    max_seen = std::max(max_seen, bound.maxCoeff());
  }
  // The dimmest pixel of interest: where the predicted signal is not negligible.
  const double floor = options_.plan_ignore_below * signal_max;
  double min_seen = std::numeric_limits<double>::infinity();
  for (Eigen::Index c = 0; c < signal.cols(); ++c)
    for (Eigen::Index r = 0; r < signal.rows(); ++r)
      if (signal(r, c) > floor) min_seen = std::min(min_seen, seen(r, c));
  return PlanExposures(max_seen, min_seen, options_);
}

Capture VirtualLab::Acquire(const Pattern& pattern) {
  const int chans = scene_->channels();
  const int64_t n = scene_->rays();
  for (const Block& b : pattern.lit)
    if (b.w < 0 || b.h < 0 || b.x < 0 || b.y < 0 || b.x + b.w > width() || b.y + b.h > height())
      throw std::invalid_argument("lit block (" + std::to_string(b.x) + ", " + std::to_string(b.y) +
                                  ", " + std::to_string(b.w) + " x " + std::to_string(b.h) +
                                  ") leaves the " + std::to_string(width()) + " x " +
                                  std::to_string(height()) + " ray image");
  const Image p = pattern.Rasterize(width(), height());
  if (p.rows() != n || (p.cols() != 1 && p.cols() != chans))
    throw std::invalid_argument("pattern of " + std::to_string(p.rows()) + " x " +
                                std::to_string(p.cols()) + " does not match the lab's " +
                                std::to_string(n) + " rays x " + std::to_string(chans) +
                                " channels");
  RequireProjectorRange(p);

  const bool first = !have_black_;
  if (first) TakeBlackFrame();
  const Image sensor = ToSensor(Radiance(p));
  const ExposurePlan plan = Plan(pattern, p);
  // The engine's capture index keys the noise, so a resumed acquisition sees the same noise.
  const uint64_t k = uint64_t(pattern.sequence >= 0 ? pattern.sequence : captures_);
  const HdrCapture h = CaptureHdr(sensor, plan, options_, [&](int e) {
    return NoiseStream(seed_, kPatternStream, k, uint64_t(e));
  });

  // Remove the projector's black level: (image - black frame) / (1 - b).
  const double gain = 1 / (1 - options_.projector_black_level);
  Image value = (h.image.value - black_) * gain;
  Image variance = (h.image.variance + black_var_) * (gain * gain);
  Capture cap;
  if (mosaic()) {
    BayerDemosaic(value, variance, width(), height(), &cap.value, &cap.variance);
  } else {
    cap.value = std::move(value);
    cap.variance = std::move(variance);
  }
  if (h.image.saturated_count > 0) {
    // Through a mosaic, a colour value is saturated when any sample the demosaic weighs is.
    const Image sat = h.image.saturated.cast<double>();
    Image flags = sat;
    if (mosaic()) BayerDemosaic(sat, sat, width(), height(), &flags, nullptr);
    cap.saturated = (flags.array() > 0).cast<uint8_t>();
  }
  if (!AllFinite(cap.value) || !AllFinite(cap.variance) || (cap.variance.array() < 0).any())
    throw MeasurementError(
        "virtual lab: the HDR merge produced a non-finite value or variance (capture " +
        std::to_string(k) + ")");

  ++captures_;
  exposures_taken_ += int64_t(h.bracket_index.size());
  exposures_skipped_ += std::max(0, options_.max_exposures - int(h.bracket_index.size()));
  exposures_extended_ += h.extended;
  saturated_values_ += h.image.saturated_count;
  simulated_s_ += h.simulated_s;
  cap.simulated_s = h.simulated_s + (first ? black_frame_s_ : 0.0);
  return cap;
}

}  // namespace sp::core
