#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace sp::hw {

// Options of the display loopback test.
struct LoopbackOptions {
  std::string screen = "1";  // the projector's screen: index or name (default: the second)
  int patterns = 10;         // patterns shown and checked
  int warmup_patterns = 3;   // shown first and not timed: the first frames pay for buffers the
                             // window system allocates (several times the steady latency)
  int tile_px = 16;          // patterns: random grey tiles of this size over a random checker
  double settle_ms = 0;      // settle delay of the projector during the test, milliseconds
  int timeout_ms = 3000;     // per pattern: longest wait for the screen to show it
  uint64_t seed = 1;         // pattern generator seed
  // Throws std::invalid_argument naming the bad field.
  void Check() const;
};

// What the loopback test found.
struct LoopbackReport {
  std::string screen;  // the screen used: "1 'HDMI-1' 1280 x 800"
  int width = 0;       // its size in device pixels
  int height = 0;
  int patterns = 0;            // patterns shown
  int exact = 0;               // patterns the screen grab showed pixel for pixel
  int64_t worst_mismatch = 0;  // most pixels differing in a pattern that never matched
  int worst_pattern = -1;      // which one (-1: none failed)
  // Display-to-capture latency: from the request to show a pattern to the end of the first
  // grab that contains it exactly, milliseconds (an upper bound, within one grab's duration).
  double latency_mean_ms = 0;
  double latency_max_ms = 0;
  // From the request to the projector's own report that the pattern is presented, ms.
  double present_mean_ms = 0;
  double present_max_ms = 0;
  double grab_ms = 0;  // mean duration of one grab: the resolution of the figures above
  // The settle delay the display path needs: how long after its "presented" report a pattern
  // could still be missing from the screen (rounded up to whole ms; 0 when it never was).
  // Add the projector's own latency (not seen by a screen grab) for a real projector.
  double recommended_settle_ms = 0;
  std::vector<double> latency_ms;  // per pattern (-1 where it never matched)

  bool passed() const { return patterns > 0 && exact == patterns; }
  // A few lines for the command line.
  std::string Summary() const;
};

// Proves the display-to-capture path: opens a ScreenProjector and a ScreenGrabCamera on the
// same screen, shows `patterns` random patterns, checks that each grab equals its pattern
// pixel for pixel, and measures the latency from which the settle delay should be set.
//
//   LoopbackReport r = RunLoopback(LoopbackOptions{});   // in main(), with a QGuiApplication
//   std::cout << r.Summary();
//
// Call from the GUI thread of a QGuiApplication (the command line's main): the window and the
// grabs live there, so this runs a local event loop while a worker thread shows and grabs.
// Throws DeviceError when the screen is not there ("screen 'X' not found; screens: ...") or
// vanishes, std::logic_error off the GUI thread.
LoopbackReport RunLoopback(const LoopbackOptions& options);

}  // namespace sp::hw
