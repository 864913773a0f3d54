#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <functional>
#include <vector>

#include "core/sensor/camera_model.h"
#include "core/tensor/image.h"

namespace sp::core {

// Exposure bracketing and the HDR merge of the virtual lab's camera.
//
//   ExposurePlan plan = PlanExposures(max_radiance, dimmest_radiance_of_interest, options);
//   auto noise = [&](int k) { return NoiseStream(seed, 0, capture, k); };
//   HdrCapture hdr = CaptureHdr(radiance, plan, options, noise);  // hdr.image.value, .variance
//
// The merge (MergeExposures) is linear in the DN and unbiased: each pixel's radiance is an
// inverse-variance-weighted mean of exposures that are certified unsaturated. The naive merge
// ("use every exposure whose own DN is not saturated, weighted by the noise at its own value")
// is biased near every saturation threshold, because it keeps an exposure only when its noise
// happened to be low and weighs values by themselves. Here the decisions (which exposures to
// use, and their weights) are taken from *pilot* exposures only, and pilot values never enter
// the estimate: given the pilots, the estimate is a fixed linear combination of independent,
// unbiased exposures, so its mean is exactly the radiance.
//   - The first pilot is the shortest exposure (the least informative, the last to saturate).
//     It certifies every longer exposure whose mean, at the pilot's upper bound
//     (value + certify_sigmas deviations), stays certify_sigmas deviations below saturation.
//   - A dim pixel's shortest exposure is too noisy to certify the longest ones; then the
//     certified exposure at most 16x (two steps) longer and at least two frames up becomes the
//     next pilot, and so on. The exposure between the two pilots is certified by the first and
//     keeps the estimate non-empty. Each pilot costs the estimate one short exposure, a few
//     percent of the information at most.
//   - Weights: 1 / RadianceVariance(L, t) from the noise model, at L = the pilots' combined
//     value less one deviation (a dark pixel's pilots cannot tell read-noise-limited from
//     shot-noise-limited; erring dark gives the long exposures their due weight).
//   - Certification keeps a margin, so an exposure within ~10% of saturation is usually not
//     used: near each threshold the merge rests on the next shorter exposure (up to ~4x the
//     variance of an oracle merge there), the price of deciding without looking at it.
//   - A certified exposure that saturates anyway (~1e-4 of the pixels right at a threshold) is
//     dropped.
//   - If the pilot certifies nothing (the pixel is within ~2 stops of saturation even at the
//     shortest exposure taken), the pilot alone is the estimate. PlanExposures adds a pilot
//     exposure one step shorter than the brightest predicted pixel needs, and CaptureHdr adds
//     shorter ones when the image is brighter than predicted, so this happens only at the top
//     of the full bracket (> ~200x white at the defaults).
//   - The one other decision that reads data is that extension: it looks at the brightest pixel
//     of the shortest frame. In an image with many bright pixels it does not depend on any one
//     of them; an isolated pixel right at the trigger level can be biased by ~0.2 deviations.
//   - A pixel saturated at the shortest exposure is reported at that exposure's clip value (a
//     lower bound), flagged, with variance value^2 + noise.
//   Measured (400,000 pixels per level, 1e-5x white up to the shortest exposure's saturation at
//   ~2000x white, each saturation threshold included): every mean within ~2.3 standard errors,
//   where the naive merge is ~70 standard errors off at each threshold (100,000 pixels).
// All functions here are pure (CaptureHdr draws its noise from the given source) and may be
// called from any thread.
//
// The predicted radiance of the engine is not used for the weights on purpose: it may be wrong
// by large factors at coarse levels, and a pilot measured in the same HDR image is always there.

// Which exposures one HDR image takes, as indices into CameraModelOptions::Bracket(), longest
// (smallest index) first, contiguous.
struct ExposurePlan {
  std::vector<int> bracket_index;
  bool full_bracket = false;  // true when nothing was predicted

  // The exposures, microseconds, longest first.
  std::vector<double> exposures_us(const CameraModelOptions& o) const;
  // Exposures of the full bracket this plan leaves out.
  int skipped(const CameraModelOptions& o) const {
    return o.max_exposures - int(bracket_index.size());
  }
};

// Every exposure of the bracket.
ExposurePlan FullBracket(const CameraModelOptions& o);

// The exposures a pattern needs, from the radiance its capture is predicted to have (units of
// T, projector black level included): the longest exposure that keeps the brightest predicted
// pixel below plan_headroom of the usable range, one shorter exposure as the merge's pilot,
// and longer ones only as far as the dimmest pixel of interest needs to collect
// plan_dim_fraction of the range. Leaves out the exposures a pattern does not need: a dim-only
// image skips the short ones, a bright-only image the long ones. When nothing is predicted
// (max not finite or <= 0), the full bracket. A min <= 0 or above max counts as max.
ExposurePlan PlanExposures(double predicted_max_radiance, double predicted_min_radiance_of_interest,
                           const CameraModelOptions& o);

// One merged HDR image.
struct HdrImage {
  Image value;  // radiance, units of T (rows = pixels, cols = channels)
  // Noise variance estimate of value (> 0, finite). The shot-noise term is evaluated at the
  // merged value itself, linearly (not clamped at 0), so that sums over pixels are unbiased.
  Image variance;
  Eigen::Array<uint8_t, Eigen::Dynamic, Eigen::Dynamic>
      saturated;                 // 1: saturated at every exposure
  int64_t saturated_count = 0;   // pixels saturated at every exposure (value is a lower bound)
  int64_t pilot_only_count = 0;  // pixels measured from the shortest exposure alone
  int64_t dropped_count = 0;     // certified exposures that saturated anyway and were dropped
};

// Merges the frames of one pattern (any order, distinct exposures, same size). Throws
// std::invalid_argument for no frames or mismatched sizes. Never returns NaN or Inf.
HdrImage MergeExposures(const std::vector<Frame>& frames, const CameraModelOptions& o);

// True when the frame (the shortest exposure taken) has a pixel above extend_above_fraction of
// the usable range: the image was brighter than predicted and needs a shorter exposure.
bool NeedsShorterExposure(const Frame& shortest, const CameraModelOptions& o);

// The noise of bracket exposure k of one capture.
using NoiseSource = std::function<NoiseStream(int bracket_index)>;

// One HDR capture: the frames taken, the merge, and the simulated time.
struct HdrCapture {
  HdrImage image;
  std::vector<int> bracket_index;  // exposures taken, longest first
  int planned = 0;                 // exposures of the plan
  int extended = 0;        // shorter exposures added because the image was brighter than planned
  double simulated_s = 0;  // CameraModelOptions::HdrSeconds of the exposures taken
};

// Takes the planned exposures of `radiance` (rows = pixels, cols = channels, units of T), adds
// shorter bracket exposures while NeedsShorterExposure says so, and merges them.
HdrCapture CaptureHdr(const Image& radiance, const ExposurePlan& plan, const CameraModelOptions& o,
                      const NoiseSource& noise);

}  // namespace sp::core
