#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

#include "core/engine/measurement.h"

namespace sp::core {

// A dense transport matrix per channel (n x n, n = width * height, ray index y * width + x).
struct DenseTransport {
  int width = 0;
  int height = 0;
  std::vector<Eigen::MatrixXf> channel;  // 1 or 3 matrices

  int64_t rays() const { return int64_t(width) * height; }
  int channels() const { return int(channel.size()); }
  // The largest |T_ij - T_ji| over all channels, where it is, and max |T| for scale.
  struct Asymmetry {
    double worst = 0;
    double max_abs = 0;
    int64_t i = 0, j = 0;
    int channel = 0;
  };
  Asymmetry MeasureAsymmetry() const;
  // Replaces T by (T + T^T) / 2.
  void Symmetrize();
};

// The largest |T_ij - T_ji| taken as reciprocity, relative to max |T|: float32 rounding of a
// symmetric matrix stays far below it. The default of the command line and the GUI.
inline constexpr double kSymmetryTolerance = 1e-5;

// Where `t` is not symmetric within `tolerance` (relative to max |T|): a sentence naming
// `name`, the worst pair of rays (indices and pixels), its difference and its share of max |T|;
// empty when `t` is symmetric within it. The command line and the GUI refuse such a transport,
// or symmetrize it when asked.
std::string AsymmetryText(const DenseTransport& t, const std::string& name, double tolerance);

// Options of the dense measurement's noise model.
struct DenseMeasurementOptions {
  double noise_sigma = 0;      // standard deviation of additive Gaussian noise, units of T
  uint64_t seed = 1;           // noise generator seed
  double seconds_per_capture = 0;  // simulated capture time reported per image
  void Check() const;
};

// The measurement interface over a dense matrix: capture = T p + Gaussian noise. Used for tests
// and for external scenes given as .npy files. Summing only the lit columns keeps block patterns
// cheap.
class DenseMeasurement : public Measurement {
 public:
  DenseMeasurement(DenseTransport transport, DenseMeasurementOptions options);
  int width() const override { return t_.width; }
  int height() const override { return t_.height; }
  int channels() const override { return t_.channels(); }
  Capture Acquire(const Pattern& pattern) override;
  bool has_ground_truth() const override { return true; }
  Image Exact(const Image& pattern) const override;
  const DenseTransport& transport() const { return t_; }
  int64_t captures() const { return captures_; }

 private:
  DenseTransport t_;
  DenseMeasurementOptions options_;
  int64_t captures_ = 0;
};

}  // namespace sp::core
