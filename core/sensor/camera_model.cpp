#include "core/sensor/camera_model.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <stdexcept>
#include <string>

#include "core/base/check.h"
#include "core/base/format.h"
#include "core/sensor/demosaic.h"

namespace sp::core {

namespace {

// Below this mean the shot noise is drawn from the exact Poisson law; above it from a Gaussian
// of the same mean and variance (the sensor's DN quantisation hides the difference).
constexpr double kExactPoissonBelowE = 30;

bool Finite(double v) { return std::isfinite(v); }

// SplitMix64 finaliser: a good 64-bit mixing function for building stream seeds.
uint64_t Mix(uint64_t z) {
  z += 0x9E3779B97F4A7C15ull;
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

}  // namespace

void CameraModelOptions::Check() const {
  CheckOption(bits >= 8 && bits <= 16, "bits", "between 8 and 16", bits);
  CheckOption(Finite(full_well_e) && full_well_e > 0, "full_well_e",
              "a finite number of electrons > 0", full_well_e);
  CheckOption(Finite(gain_e_per_dn) && gain_e_per_dn > 0, "gain_e_per_dn",
              "finite and > 0 electrons per DN", gain_e_per_dn);
  CheckOption(Finite(read_noise_e) && read_noise_e >= 0, "read_noise_e",
              "finite and >= 0 electrons", read_noise_e);
  CheckOption(Finite(dark_level_dn) && dark_level_dn >= 0 && dark_level_dn < 0.5 * max_dn(),
              "dark_level_dn",
              ">= 0 and below half of the DN range (" + std::to_string(max_dn()) + ")",
              dark_level_dn);
  // Below that, the ADC clips negative noise and biases dim pixels.
  CheckOption(dark_level_dn >= 4 * read_noise_e / gain_e_per_dn, "dark_level_dn",
              "at least 4 read-noise deviations (" + ShortNumber(4 * read_noise_e / gain_e_per_dn) +
                  " DN) above 0, or the ADC clips negative noise",
              dark_level_dn);
  CheckOption(saturation_dn() - dark_level_dn >= 16, "saturation_dn - dark_level_dn",
              "at least 16 DN (full_well_e, read_noise_e and gain_e_per_dn set the saturation)",
              saturation_dn() - dark_level_dn);
  CheckOption(Finite(sensitivity_e_per_unit_us) && sensitivity_e_per_unit_us > 0,
              "sensitivity_e_per_unit_us", "finite and > 0", sensitivity_e_per_unit_us);
  CheckOption(Finite(base_exposure_us) && base_exposure_us > 0, "base_exposure_us",
              "finite and > 0 microseconds", base_exposure_us);
  CheckOption(Finite(bracket_stops) && bracket_stops >= 0.5 && bracket_stops <= 4, "bracket_stops",
              "between 0.5 and 4 stops", bracket_stops);
  CheckOption(max_exposures >= 1 && max_exposures <= 16, "max_exposures", "between 1 and 16",
              max_exposures);
  CheckOption(exposures_above_base >= 0 && exposures_above_base < max_exposures,
              "exposures_above_base",
              "between 0 and max_exposures - 1 (" + std::to_string(max_exposures - 1) + ")",
              exposures_above_base);
  const double shortest_us = exposure_us(max_exposures - 1), longest_us = exposure_us(0);
  CheckOption(Finite(shortest_us) && shortest_us > 0 && Finite(longest_us) && longest_us < 1e9,
              "the exposure bracket",
              "within (0, 1000 s) (base_exposure_us, bracket_stops and exposures_above_base "
              "set it)",
              ShortNumber(shortest_us) + " to " + ShortNumber(longest_us) + " us");
  CheckOption(Finite(overhead_per_exposure_s) && overhead_per_exposure_s >= 0,
              "overhead_per_exposure_s", "finite and >= 0 seconds", overhead_per_exposure_s);
  CheckOption(Finite(overhead_per_hdr_s) && overhead_per_hdr_s >= 0, "overhead_per_hdr_s",
              "finite and >= 0 seconds", overhead_per_hdr_s);
  CheckOption(
      Finite(projector_black_level) && projector_black_level >= 0 && projector_black_level < 0.5,
      "projector_black_level", "a fraction of white in [0, 0.5)", projector_black_level);
  CheckOption(black_frame_captures >= 1 && black_frame_captures <= 1000, "black_frame_captures",
              "between 1 and 1000", black_frame_captures);
  CheckOption(Finite(plan_headroom) && plan_headroom > 0 && plan_headroom <= 1, "plan_headroom",
              "a fraction in (0, 1]", plan_headroom);
  CheckOption(Finite(plan_dim_fraction) && plan_dim_fraction > 0 && plan_dim_fraction < 1,
              "plan_dim_fraction", "a fraction in (0, 1)", plan_dim_fraction);
  CheckOption(Finite(plan_ignore_below) && plan_ignore_below >= 0 && plan_ignore_below < 1,
              "plan_ignore_below", "a fraction in [0, 1)", plan_ignore_below);
  CheckOption(
      Finite(extend_above_fraction) && extend_above_fraction > 0 && extend_above_fraction <= 1,
      "extend_above_fraction", "a fraction in (0, 1]", extend_above_fraction);
  CheckOption(Finite(certify_sigmas) && certify_sigmas >= 1 && certify_sigmas <= 10,
              "certify_sigmas", "between 1 and 10 standard deviations", certify_sigmas);
}

int CameraModelOptions::saturation_dn() const {
  const double full_well_dn = dark_level_dn + (full_well_e - 5 * read_noise_e) / gain_e_per_dn;
  if (!(full_well_dn < max_dn())) return clips ? max_dn() : max_dn() + 1;
  return std::max(0, int(std::floor(full_well_dn)));
}

double CameraModelOptions::usable_e() const {
  return (saturation_dn() - dark_level_dn) * gain_e_per_dn;
}

double CameraModelOptions::exposure_us(int k) const {
  return base_exposure_us * std::exp2(bracket_stops * double(exposures_above_base - k));
}

std::vector<double> CameraModelOptions::Bracket() const {
  std::vector<double> t;
  for (int k = 0; k < max_exposures; ++k) t.push_back(exposure_us(k));
  return t;
}

double CameraModelOptions::HdrSeconds(const std::vector<double>& exposures) const {
  double s = overhead_per_hdr_s;
  for (double t : exposures) s += t * 1e-6 + overhead_per_exposure_s;
  return s;
}

NoiseStream::NoiseStream(uint64_t seed, uint64_t stream, uint64_t capture, uint64_t exposure) {
  uint64_t h = Mix(seed);
  h = Mix(h ^ (stream * 0xD1B54A32D192ED03ull));
  h = Mix(h ^ (capture * 0xAEF17502108EF2D9ull));
  h = Mix(h ^ (exposure * 0xF2B3E4C5A6978877ull));
  engine_.seed(h);
}

double NoiseStream::Uniform() {
  // 53 random bits, offset by half a step so that 0 and 1 never occur.
  return (double(engine_() >> 11) + 0.5) * 0x1.0p-53;
}

double NoiseStream::Normal() {
  if (has_spare_) {
    has_spare_ = false;
    return spare_;
  }
  double u, v, s;
  do {
    u = 2 * Uniform() - 1;
    v = 2 * Uniform() - 1;
    s = u * u + v * v;
  } while (s >= 1 || s == 0);
  const double f = std::sqrt(-2 * std::log(s) / s);
  spare_ = v * f;
  has_spare_ = true;
  return u * f;
}

double NoiseStream::Poisson(double mean) {
  if (!(mean > 0)) return 0;
  // Inversion by sequential search: exact, about mean + 1 steps.
  const double u = Uniform();
  double p = std::exp(-mean), cdf = p;
  int k = 0;
  while (u > cdf && k < 1000) {
    ++k;
    p *= mean / k;
    cdf += p;
    if (p == 0 && k > mean) break;  // the tail is exhausted in double precision
  }
  return k;
}

double MeanElectrons(double radiance, double exposure_us, const CameraModelOptions& o) {
  return std::max(radiance, 0.0) * o.sensitivity_e_per_unit_us * exposure_us;
}

double ElectronVariance(double mean_e, const CameraModelOptions& o) {
  return std::max(mean_e, 0.0) + o.read_noise_e * o.read_noise_e +
         o.gain_e_per_dn * o.gain_e_per_dn / 12;
}

double ExpectedDn(double mean_e, const CameraModelOptions& o) {
  return o.dark_level_dn + std::max(mean_e, 0.0) / o.gain_e_per_dn;
}

double DnVariance(double mean_e, const CameraModelOptions& o) {
  return ElectronVariance(mean_e, o) / (o.gain_e_per_dn * o.gain_e_per_dn);
}

double DnToRadiance(double dn, double exposure_us, const CameraModelOptions& o) {
  return (dn - o.dark_level_dn) * o.gain_e_per_dn / (o.sensitivity_e_per_unit_us * exposure_us);
}

double RadianceVariance(double radiance, double exposure_us, const CameraModelOptions& o) {
  const double k = o.sensitivity_e_per_unit_us * exposure_us;  // electrons per unit radiance
  return ElectronVariance(MeanElectrons(radiance, exposure_us, o), o) / (k * k);
}

Frame SimulateExposure(const Image& radiance, double exposure_us, const CameraModelOptions& o,
                       NoiseStream& noise) {
  if (!(exposure_us > 0) || !std::isfinite(exposure_us))
    throw std::invalid_argument("exposure_us must be finite and > 0, got " + ShortNumber(exposure_us));
  Frame f;
  f.exposure_us = exposure_us;
  f.dn.resize(radiance.rows(), radiance.cols());
  const double full_well = o.full_well_e, read = o.read_noise_e, read2 = read * read;
  const double inv_gain = 1 / o.gain_e_per_dn, max_dn = o.max_dn();
  for (Eigen::Index c = 0; c < radiance.cols(); ++c) {
    for (Eigen::Index r = 0; r < radiance.rows(); ++r) {
      const double l = radiance(r, c);
      if (!std::isfinite(l))
        throw std::invalid_argument("radiance at pixel " + std::to_string(r) + ", channel " +
                                    std::to_string(c) + " is not finite (" + ShortNumber(l) + ")");
      const double mean = MeanElectrons(l, exposure_us, o);
      double e;
      if (mean < kExactPoissonBelowE) {
        e = std::min(noise.Poisson(mean), full_well) + read * noise.Normal();
      } else if (mean + 6 * std::sqrt(mean) < full_well) {
        // Far from the full well: shot and read noise are one Gaussian of summed variance.
        e = mean + std::sqrt(mean + read2) * noise.Normal();
      } else {
        e = std::min(mean + std::sqrt(mean) * noise.Normal(), full_well) + read * noise.Normal();
      }
      const double dn = std::floor(e * inv_gain + o.dark_level_dn + 0.5);
      f.dn(r, c) = uint16_t(std::clamp(dn, 0.0, max_dn));
    }
  }
  return f;
}

Image BayerMosaic(const Image& rgb, int width, int height) {
  if (rgb.cols() != 3 || rgb.rows() != int64_t(width) * height)
    throw std::invalid_argument("BayerMosaic needs a width * height x 3 image");
  Image m(rgb.rows(), 1);
  for (int y = 0; y < height; ++y)
    for (int x = 0; x < width; ++x) {
      const int64_t i = int64_t(y) * width + x;
      m(i, 0) = rgb(i, BayerChannel(x, y));
    }
  return m;
}

void BayerDemosaic(const Image& mosaic, const Image& mosaic_variance, int width, int height,
                   Image* rgb, Image* rgb_variance) {
  const int64_t n = int64_t(width) * height;
  if (width < 2 || height < 2)
    throw std::invalid_argument("BayerDemosaic needs at least 2 x 2 pixels, got " +
                                std::to_string(width) + " x " + std::to_string(height));
  if (mosaic.rows() != n || mosaic.cols() != 1)
    throw std::invalid_argument("BayerDemosaic needs a width * height x 1 mosaic");
  const bool want_var = rgb_variance != nullptr;
  if (want_var && (mosaic_variance.rows() != n || mosaic_variance.cols() != 1))
    throw std::invalid_argument("BayerDemosaic needs a width * height x 1 mosaic variance");
  Image out(n, 3), out_var;
  if (want_var) out_var.resize(n, 3);
  BilinearDemosaic(
      width, height, BayerChannel, [&](int64_t q) { return mosaic(q, 0); },
      [&](int64_t q) { return want_var ? mosaic_variance(q, 0) : 0.0; },
      [&](int64_t i, int c, double v, double var) {
        out(i, c) = v;
        if (want_var) out_var(i, c) = var;
      });
  if (rgb) *rgb = std::move(out);
  if (rgb_variance) *rgb_variance = std::move(out_var);
}

}  // namespace sp::core
