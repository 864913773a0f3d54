#pragma once

#include <atomic>
#include <cstdint>
#include <mutex>
#include <string>

#include "core/tensor/image.h"
#include "hw/projector/projector.h"

namespace sp::hw {

// The virtual lab's projector: holds the pattern it shows for a VirtualCamera to render the
// scene under. Its pixels are the scene's rays (a coaxial rig). It emits b + (1 - b) p for a
// pattern p, b = black_level (the light a real projector leaks for black), like core::VirtualLab.
//
//   auto projector = std::make_shared<VirtualProjector>(64, 64, 0.003);
//   VirtualCamera camera(scene, projector, {});
//   projector->Show(pattern);  Frame f = camera.Snap(1000);
//
// Show() returns at once (the pattern is "on screen" when it is stored). All methods may be
// called from any thread. SetConnected(false) simulates an unplugged display for fault tests.
class VirtualProjector : public Projector {
 public:
  // Throws std::invalid_argument for a size below 1 x 1 or a black level outside [0, 1).
  VirtualProjector(int width, int height, double black_level = 0.003);

  ProjectorInfo info() const override;
  int width() const override { return width_; }
  int height() const override { return height_; }
  void Show(const core::Image& pattern, int timeout_ms = 3000) override;
  double settle_ms() const override { return settle_ms_; }
  void set_settle_ms(double settle_ms) override;
  bool connected() const override { return connected_; }
  uint64_t patterns_shown() const override { return shown_; }

  // The pattern shown now (pixels x 1 or 3; black before the first Show).
  core::Image pattern() const;
  double black_level() const { return black_level_; }
  // Simulates unplugging (false) and plugging back (true) the display.
  void SetConnected(bool connected) { connected_ = connected; }

 private:
  int width_;
  int height_;
  double black_level_;
  std::atomic<double> settle_ms_{0};
  std::atomic<bool> connected_{true};
  std::atomic<uint64_t> shown_{0};
  mutable std::mutex mutex_;
  core::Image pattern_;
};

}  // namespace sp::hw
