#include "core/engine/dense_measurement.h"

#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <string>

#include "core/base/check.h"
#include "core/sensor/camera_model.h"

namespace sp::core {

std::string AsymmetryText(const DenseTransport& t, const std::string& name, double tolerance) {
  const DenseTransport::Asymmetry a = t.MeasureAsymmetry();
  if (a.worst <= tolerance * a.max_abs) return {};
  const auto ll = [](int64_t v) { return static_cast<long long>(v); };
  char buf[512];
  std::snprintf(buf, sizeof buf,
                "%s is not symmetric: |T[%lld][%lld] - T[%lld][%lld]| = %.6g in channel %d (rays "
                "%lld = pixel (%lld, %lld) and %lld = pixel (%lld, %lld)), %.3g of max |T| = "
                "%.6g, above the tolerance %.3g",
                name.c_str(), ll(a.i), ll(a.j), ll(a.j), ll(a.i), a.worst, a.channel, ll(a.i),
                ll(a.i % t.width), ll(a.i / t.width), ll(a.j), ll(a.j % t.width), ll(a.j / t.width),
                a.max_abs > 0 ? a.worst / a.max_abs : 0.0, a.max_abs, tolerance);
  return buf;
}

DenseTransport::Asymmetry DenseTransport::MeasureAsymmetry() const {
  Asymmetry a;
  const int64_t n = rays();
  for (int c = 0; c < channels(); ++c) {
    const Eigen::MatrixXf& m = channel[size_t(c)];
    a.max_abs = std::max(a.max_abs, double(m.cwiseAbs().maxCoeff()));
    for (int64_t j = 0; j < n; ++j) {
      for (int64_t i = j + 1; i < n; ++i) {
        const double d = std::abs(double(m(i, j)) - double(m(j, i)));
        if (d > a.worst) {
          a.worst = d;
          a.i = i;
          a.j = j;
          a.channel = c;
        }
      }
    }
  }
  return a;
}

void DenseTransport::Symmetrize() {
  for (Eigen::MatrixXf& m : channel) {
    const Eigen::MatrixXf t = m.transpose();
    m = (0.5f * (m + t)).eval();
  }
}

void DenseMeasurementOptions::Check() const {
  CheckOption(noise_sigma >= 0 && std::isfinite(noise_sigma), "noise_sigma", "a finite value >= 0",
              noise_sigma);
  CheckOption(seconds_per_capture >= 0 && std::isfinite(seconds_per_capture), "seconds_per_capture",
              "a finite value >= 0", seconds_per_capture);
}

DenseMeasurement::DenseMeasurement(DenseTransport transport, DenseMeasurementOptions options)
    : t_(std::move(transport)), options_(options) {
  options_.Check();
  if (t_.channels() != 1 && t_.channels() != 3)
    throw std::invalid_argument("a dense transport needs 1 or 3 channels");
  for (const auto& m : t_.channel)
    if (m.rows() != t_.rays() || m.cols() != t_.rays())
      throw std::invalid_argument("dense transport matrix is not rays x rays");
}

Image DenseMeasurement::Exact(const Image& pattern) const {
  const int64_t n = t_.rays();
  if (pattern.rows() != n || (pattern.cols() != 1 && pattern.cols() != t_.channels()))
    throw std::invalid_argument("pattern size does not match the transport");
  Image out = Image::Zero(n, t_.channels());
  for (int c = 0; c < t_.channels(); ++c) {
    const int pc = pattern.cols() == 1 ? 0 : c;
    const Eigen::MatrixXf& m = t_.channel[size_t(c)];
    Eigen::VectorXd acc = Eigen::VectorXd::Zero(n);
    for (int64_t j = 0; j < n; ++j) {
      const double pj = pattern(j, pc);
      if (pj != 0) acc += pj * m.col(j).cast<double>();
    }
    out.col(c) = acc;
  }
  return out;
}

Capture DenseMeasurement::Acquire(const Pattern& pattern) {
  Capture cap;
  cap.value = Exact(pattern.Rasterize(t_.width, t_.height));
  const double var = options_.noise_sigma * options_.noise_sigma;
  if (options_.noise_sigma > 0) {
    // The engine's capture index keys the noise (as the virtual lab's), so that a resumed
    // acquisition, which replays its first captures from a journal, sees the same noise after them.
    NoiseStream noise(options_.seed, 0, uint64_t(pattern.sequence >= 0 ? pattern.sequence : captures_), 0);
    for (int c = 0; c < cap.value.cols(); ++c)
      for (int64_t r = 0; r < cap.value.rows(); ++r) cap.value(r, c) += options_.noise_sigma * noise.Normal();
  }
  cap.variance = Image::Constant(cap.value.rows(), cap.value.cols(), var);
  cap.simulated_s = options_.seconds_per_capture;
  ++captures_;
  return cap;
}

}  // namespace sp::core
