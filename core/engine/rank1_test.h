#pragma once

#include <cstdint>
#include <vector>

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
  double tolerance = 0.25;
  // RMS test: accepted RMS misfit per pixel and channel, in units of T.
  double rms_threshold = 0;
  // Significance, in standard deviations, of the noise allowance (chi-square bound).
  double significance = 3.0;
  // The noise allowance as a chi-square quantile (Wilson-Hilferty) whose false-alarm rate is
  // that of one test at `significance` per node, however many images the node is judged on
  // (each of m images at the upper-tail probability Q(significance) / m); false: each image at
  // count * (1 + significance * sqrt(2 / count)), the normal approximation without correction.
  bool corrected = true;
  // Noise-aware: judge every observed image (one per lit child) on its own, so that a child
  // whose light the estimate misses is not averaged away by the children it fits; false: pool
  // all of a node's images into one test.
  bool per_child = true;
  void Check() const;
};

// Evidence collected for one node: the images of its children's sums, measured and predicted
// by the node's current rank-1 estimate.
struct Rank1Evidence {
  double misfit2 = 0;  // sum of w (measured - predicted)^2
  double signal2 = 0;  // sum of w measured^2
  double chi2 = 0;     // sum of (measured - predicted)^2 / variance
  int64_t count = 0;   // number of compared values

  // Adds an image with its prediction, the noise variance of their difference, and per-pixel
  // weights w (same size, or empty for w = 1). Values where `exclude` (same size, or empty)
  // is non-zero are left out: they were not measured (saturated).
  void Add(const Image& measured, const Image& predicted, const Image& variance,
           const Image& weight = Image(), const Image& exclude = Image());
  // The same for the prediction profile * diag(frac) (each channel k of `profile` scaled by
  // frac[k]) with the variance variance + profile_variance * diag(frac^2), without forming
  // either image: the same sums, value for value.
  void AddScaled(const Image& measured, const Image& variance, const Image& profile, const Image& profile_variance,
                 const Eigen::RowVectorXd& frac, const Image& weight = Image(), const Image& exclude = Image());
};

// The verdict of the test on one piece of evidence. Noise-aware test: accepts when
//   misfit2 <= tolerance^2 * signal2                          (a small fraction of the signal)
//   or chi2 <= ChiSquareBound(count, z)                        (indistinguishable from noise),
// z = significance for evidence judged alone (see Rank1TestOptions::corrected).
// The engine weighs each pixel by 1 / (its floodlit value)^2, so that misfit and signal are
// compared as contrasts: a bright specular spot cannot hide the misfit of the dim pixels, and
// the noise test weighs every pixel by its own variance for the same reason. The verdict says
// whether it accepted, whether because the misfit is indistinguishable from noise (more
// patterns cannot improve such a node), and the relative misfit sqrt(misfit2 / signal2) (RMS
// test: the RMS misfit).
struct Rank1Verdict {
  bool accept = false;
  bool within_noise = false;
  double misfit = 0;
};
Rank1Verdict Rank1Judge(const Rank1Evidence& e, const Rank1TestOptions& options);
// The noise allowance on chi2 for `count` values at `z` standard deviations: the chi-square
// quantile of upper tail Q(z) by Wilson-Hilferty, or (corrected = false) count * (1 + z *
// sqrt(2 / count)).
double ChiSquareBound(int64_t count, double z, bool corrected);
// The z whose upper tail is Q(significance) / images: one test's false-alarm rate shared out
// over `images` tests. images <= 1 gives significance.
double SharedSignificance(double significance, int64_t images);
// The verdict on a node from the evidence of each of its observed images: with per_child (and
// the noise-aware test), every image must pass on its own (misfit: the largest; within noise:
// every image passed by the noise bound); otherwise the evidence is pooled.
Rank1Verdict Rank1JudgeAll(const std::vector<Rank1Evidence>& per_image, const Rank1TestOptions& options);

}  // namespace sp::core
