#include "core/engine/forwarding_measurement.h"

#include <chrono>
#include <cmath>
#include <stdexcept>
#include <thread>

namespace sp::core {

PacedMeasurement::PacedMeasurement(Measurement& inner, double factor)
    : ForwardingMeasurement(inner), factor_(factor) {
  if (!(factor >= 0) || !std::isfinite(factor))
    throw std::invalid_argument("the pace factor must be a finite value >= 0");
}

Capture PacedMeasurement::Acquire(const Pattern& pattern) {
  Capture c = ForwardingMeasurement::Acquire(pattern);
  if (factor_ > 0) std::this_thread::sleep_for(std::chrono::duration<double>(c.simulated_s * factor_));
  return c;
}

}  // namespace sp::core
