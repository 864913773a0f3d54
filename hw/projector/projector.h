#pragma once

#include <cstdint>
#include <string>

#include "core/tensor/image.h"
#include "hw/device_error.h"

namespace sp::hw {

// What identifies a projector.
struct ProjectorInfo {
  std::string id;       // "screen:1", "virtual"
  std::string name;     // a human-readable name: the screen's name, model and size
  std::string backend;  // "screen", "virtual"
};

// A projector: shows a pattern and says when it is on screen. Backends: a fullscreen window on
// a chosen screen (ScreenProjector) and the virtual lab's projector (VirtualProjector).
//
//   projector.Show(pattern);          // returns once the pattern is displayed and settled
//   Frame f = camera.Snap(1000);      // so the frame sees this pattern, not the last one
//
// Patterns are images over the projector's pixels: width() * height() rows in row-major order
// (pixel index y * width + x), 1 column (grey) or 3 (R, G, B), values in [0, 1] as drive
// levels (a screen shows round(255 v)). Show() blocks; call it from a worker thread (the
// engine's), not from the GUI thread a window projector lives on. It throws DeviceError
// when the display is gone or does not present the pattern within timeout_ms, and
// std::invalid_argument for a pattern of the wrong size or with values outside [0, 1].
class Projector {
 public:
  virtual ~Projector() = default;

  virtual ProjectorInfo info() const = 0;
  // Size in device pixels.
  virtual int width() const = 0;
  virtual int height() const = 0;
  int64_t pixels() const { return int64_t(width()) * height(); }

  // Shows the pattern and returns when it is on screen and settle_ms() has passed since.
  virtual void Show(const core::Image& pattern, int timeout_ms = 3000) = 0;
  void ShowBlack(int timeout_ms = 3000);
  void ShowWhite(int timeout_ms = 3000);

  // Wait after the display reports a new frame, for the projector's own processing and light
  // to settle, milliseconds (the loopback test measures what it should be).
  virtual double settle_ms() const = 0;
  virtual void set_settle_ms(double settle_ms) = 0;

  // False once the display is gone (screen unplugged); reopen it and hand it to the rig.
  virtual bool connected() const = 0;
  // Patterns shown so far.
  virtual uint64_t patterns_shown() const = 0;
};

// Throws std::invalid_argument unless `pattern` fits a width x height projector (rows, 1 or 3
// columns, finite values in [0, 1]); `who` names the projector in the message.
void CheckPattern(const core::Image& pattern, int width, int height, const std::string& who);

}  // namespace sp::hw
