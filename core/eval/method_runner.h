#pragma once

#include <functional>
#include <string>

#include "core/baselines/brute_force.h"
#include "core/baselines/lanczos.h"
#include "core/engine/acquisition.h"

namespace sp::core {

// Options of every method; each method reads its own part.
struct MethodOptions {
  Method method = Method::kSymmetric;
  AcquisitionOptions hierarchical;  // symmetric and dual (method field set from `method`)
  LanczosOptions lanczos;
  BruteForceOptions brute;
};

// The outcome of any method in one shape: AcquisitionResult with one LevelStats per step
// (hierarchy level, Lanczos iteration, or the single brute-force sweep). The tensor is set for
// the hierarchical methods only; `lanczos` holds the low-rank model of the Krylov method.
struct MethodRun {
  Method method = Method::kSymmetric;
  AcquisitionResult result;
  LowRankTransport lanczos;
  bool measured = true;  // false for a brute-force run that only counted its patterns
};

// Runs one method on a measurement; `on_step` receives each step's figures as it completes.
MethodRun RunMethod(Measurement& measurement, const MethodOptions& options,
                    const std::function<void(const LevelStats&)>& on_step = {});

}  // namespace sp::core
