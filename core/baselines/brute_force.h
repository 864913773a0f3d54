#pragma once

#include <cstdint>
#include <functional>

#include "core/engine/measurement.h"
#include "core/engine/light_classes.h"

namespace sp::core {

// Options of the brute-force baseline (one pattern per projector ray).
struct BruteForceOptions {
  // false: take one single-ray capture to time it, and report the count n and n times that
  // capture's time, without measuring T (for sizes where n captures are too many to simulate).
  bool measure = true;
  bool evaluate_error = true;  // relit error, when ground truth exists
};

struct BruteForceResult {
  int64_t patterns = 0;       // n: one per projector ray (the honest count, measured or not)
  int64_t captured = 0;       // captures actually taken
  bool measured = false;      // T was measured (and the error is real), not only counted
  int64_t storage_bytes = 0;  // dense n x n x channels, float32
  double engine_s = 0;
  double capture_s = 0;       // simulated capture time of n patterns
  ErrorByClass error;         // by class of light (measured, with ground truth)
  double relit_error = -1;    // its headline
};

// Lights one projector ray per pattern. The columns are not kept: each is accumulated into the
// images of the error probes (core/engine/light_classes.h) as it arrives, so memory stays that of
// the probes.
BruteForceResult AcquireBruteForce(Measurement& measurement, const BruteForceOptions& options,
                                   const std::function<void(int64_t done, int64_t total)>& progress = {});

}  // namespace sp::core
