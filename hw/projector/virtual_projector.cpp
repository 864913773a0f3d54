#include "hw/projector/virtual_projector.h"

#include <cmath>
#include <stdexcept>
#include <string>

namespace sp::hw {

VirtualProjector::VirtualProjector(int width, int height, double black_level)
    : width_(width), height_(height), black_level_(black_level) {
  if (width < 1 || height < 1)
    throw std::invalid_argument("a virtual projector needs at least 1 x 1 pixels, got " +
                                std::to_string(width) + " x " + std::to_string(height));
  if (!(black_level >= 0 && black_level < 1))
    throw std::invalid_argument("black_level must be in [0, 1), got " +
                                std::to_string(black_level));
  pattern_ = core::Image::Zero(int64_t(width) * height, 1);
}

ProjectorInfo VirtualProjector::info() const {
  return {"virtual",
          "virtual lab projector " + std::to_string(width_) + " x " + std::to_string(height_),
          "virtual"};
}

void VirtualProjector::Show(const core::Image& pattern, int) {
  if (!connected_)
    throw DeviceError(core::FaultKind::kDisconnected, "projector 'virtual'",
                      "projector 'virtual' is disconnected; reconnect it and retry");
  CheckPattern(pattern, width_, height_, "projector 'virtual'");
  {
    std::lock_guard<std::mutex> lock(mutex_);
    pattern_ = pattern;
  }
  ++shown_;
}

void VirtualProjector::set_settle_ms(double settle_ms) {
  if (!(settle_ms >= 0) || !std::isfinite(settle_ms))
    throw std::invalid_argument("the projector settle delay must be a finite number of ms >= 0, got " +
                                std::to_string(settle_ms));
  settle_ms_ = settle_ms;
}

core::Image VirtualProjector::pattern() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return pattern_;
}

}  // namespace sp::hw
