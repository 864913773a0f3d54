#pragma once

#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

#include "core/tensor/image.h"
#include "core/tensor/ray_space.h"

namespace sp::core {

// A projector pattern: either a set of disjoint lit blocks (white, value 1) or a full image
// (rays x 1 for white light, or rays x channels), values in [0, 1].
struct Pattern {
  std::vector<Block> lit;  // used when `image` is empty
  Image image;
  // What the engine's current approximation predicts the capture will be (rays x channels), or
  // empty. Filled only for measurements whose wants_prediction() is true; a rig uses it to pick
  // the exposures this pattern needs.
  Image predicted;
  // Position of this capture in the acquisition (0 = the first), set by the engine, or -1.
  // Simulations key their noise on it, so a resumed acquisition sees the same noise.
  int64_t sequence = -1;

  static Pattern Blocks(std::vector<Block> blocks) { return Pattern{std::move(blocks), Image(), Image(), -1}; }
  static Pattern Full(Image image) { return Pattern{{}, std::move(image), Image(), -1}; }
  bool is_blocks() const { return image.size() == 0; }
  // The pattern as an image over the ray space (rays x 1 for block patterns).
  Image Rasterize(int width, int height) const;
};

// One captured image over the ray space, black level removed, in units of T.
struct Capture {
  Image value;     // rays x channels
  Image variance;  // rays x channels: noise variance estimate of each value (>= 0)
  // rays x channels, 1 where the value saturated at every exposure taken (it is only a lower
  // bound), else 0; empty when nothing saturated. The engine keeps flagged values out of its
  // sums, tests and leaves.
  Eigen::Array<uint8_t, Eigen::Dynamic, Eigen::Dynamic> saturated;
  double simulated_s = 0;  // time this capture takes on the (real or simulated) rig
};

// A device or simulation failed to deliver a usable capture. The message says what and where.
class MeasurementError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// What the acquisition engine drives: show a pattern, return the image and its noise. Real
// rigs, the virtual lab and dense matrices implement it. Called from the engine's thread only.
class Measurement {
 public:
  virtual ~Measurement() = default;
  virtual int width() const = 0;
  virtual int height() const = 0;
  virtual int channels() const = 0;
  // Captures the image under `pattern`. Throws MeasurementError on failure.
  virtual Capture Acquire(const Pattern& pattern) = 0;
  // Exposures taken so far, and exposures of the full HDR bracket left out because the
  // pattern did not need them; -1 where the measurement has no exposures (dense matrices).
  virtual int64_t exposures_taken() const { return -1; }
  virtual int64_t exposures_skipped() const { return -1; }
  // True when the measurement uses Pattern::predicted (exposure planning); costs a rendering.
  virtual bool wants_prediction() const { return false; }
  // True when Exact() gives the noise-free T p (simulations); real rigs return false.
  virtual bool has_ground_truth() const { return false; }
  // The exact, noise-free T p (rays x channels) for any pattern (rays x 1 or rays x channels).
  virtual Image Exact(const Image& pattern) const;
};

}  // namespace sp::core
