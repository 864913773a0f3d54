#pragma once

#include <cstdint>

#include "core/tensor/image.h"

namespace sp::core {

// How the rank-1 test decides.
enum class Rank1TestKind {
  kNoiseAware,  // misfit weighed against the signal (tolerance) and the predicted noise
  kRms,         // the paper's test: RMS misfit against an absolute threshold
};

// Options of the rank-1 test.
struct Rank1TestOptions {
  Rank1TestKind kind = Rank1TestKind::kNoiseAware;
  // Noise-aware: accepted misfit energy relative to the measured energy (dimensionless).
  double tolerance = 0.1;
  // RMS test: accepted RMS misfit per pixel and channel, in units of T.
  double rms_threshold = 0;
  // Significance, in standard deviations, of the noise allowance (chi-square bound).
  double significance = 3.0;
  void Check() const;
};

// Evidence collected for one node: the images of its children's sums, measured and predicted
// by the node's current rank-1 estimate.
struct Rank1Evidence {
  double misfit2 = 0;   // sum of squared (measured - predicted)
  double signal2 = 0;   // sum of squared measured values
  double variance = 0;  // sum of the noise variances of (measured - predicted)
  int64_t count = 0;    // number of compared values

  // Adds an image with its prediction and the variance of their difference.
  void Add(const Image& measured, const Image& predicted, const Image& variance);
};

// True when the node is rank-1 within noise and tolerance. Noise-aware test: accepts when
//   misfit2 <= tolerance^2 * signal2 + (1 + significance * sqrt(2 / count)) * variance,
// i.e. the misfit is a small fraction of the signal, or indistinguishable from noise.
bool Rank1Accepts(const Rank1Evidence& e, const Rank1TestOptions& options);

}  // namespace sp::core
