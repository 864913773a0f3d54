#pragma once

#include <cstdint>
#include <functional>

#include "core/engine/measurement.h"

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
  double relit_error = -1;
};

// Lights one projector ray per pattern. The columns are not kept: each is accumulated into the
// renderings of the relit-error test patterns as it arrives, so memory stays O(n).
BruteForceResult AcquireBruteForce(Measurement& measurement, const BruteForceOptions& options,
                                   const std::function<void(int64_t done, int64_t total)>& progress = {});

}  // namespace sp::core
