#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <string>

#include "hw/projector/projector.h"

namespace sp::hw {

// Options of a projector driven as a screen.
struct ScreenProjectorOptions {
  std::string screen;      // the projector's screen: index ("1") or name ("HDMI-1"); required
  double settle_ms = 100;  // wait after a pattern is presented, milliseconds (RunLoopback
                           // measures the display path; add the projector's own latency)
  // Throws std::invalid_argument naming the bad field.
  void Check() const;
};

// A projector connected as a screen: a frameless fullscreen window (QRasterWindow, Qt Gui
// only) on the chosen screen, showing each pattern pixel for pixel (no scaling, no gamma:
// value v becomes the 8-bit level round(255 v) on every channel of a grey pattern).
//
//   ScreenProjectorOptions o;
//   o.screen = "1";
//   ScreenProjector projector(o);      // on the GUI thread
//   projector.Show(pattern);           // on a worker thread: returns when presented + settled
//
// When is a pattern on screen? The window repaints on the next display update (QWindow's
// requestUpdate(), paced by the platform: vsync where the window system reports frames, a
// timer otherwise), flushes to the window system, and counts the pattern as presented at the
// following update, one display tick later; Show() then waits settle_ms more for the
// projector's own processing latency, which no window system reports.
//
// If the screen disappears (unplugged: QGuiApplication::screenRemoved) or the window is moved
// off it, the projector hides its window (so patterns never land on the desktop), reports once
// through the on_disconnected callback, and every later Show() throws DeviceError. It does not
// come back by itself: open a new ScreenProjector and hand it to the rig.
//
// Construct and destroy on the GUI thread. Show() and WaitPresented() block and must be called
// from another thread while the GUI thread runs its event loop; Post() and the accessors may be
// called from any thread.
class ScreenProjector : public Projector {
 public:
  // Opens the window. Throws DeviceError("screen 'HDMI-1' not found; screens: ...") when the
  // screen is not there, std::logic_error without a QGuiApplication or off the GUI thread.
  explicit ScreenProjector(ScreenProjectorOptions options);
  ~ScreenProjector() override;
  ScreenProjector(const ScreenProjector&) = delete;
  ScreenProjector& operator=(const ScreenProjector&) = delete;

  ProjectorInfo info() const override;
  int width() const override { return width_; }
  int height() const override { return height_; }
  void Show(const core::Image& pattern, int timeout_ms = 3000) override;
  double settle_ms() const override;
  void set_settle_ms(double settle_ms) override;
  bool connected() const override;
  uint64_t patterns_shown() const override;

  // Queues a pattern for display without waiting; returns its number (1, 2, ...).
  uint64_t Post(const core::Image& pattern);
  // Waits until pattern `id` (or a later one) is presented; returns the steady-clock time of
  // presentation in seconds (settle_ms not included). Throws DeviceError on timeout or when
  // the screen is gone, std::logic_error on the GUI thread (it would wait for itself).
  double WaitPresented(uint64_t id, int timeout_ms);
  // Called on the GUI thread, once, when the screen disappears; the argument is the sentence
  // Show() throws from then on.
  void set_on_disconnected(std::function<void(const std::string& message)> callback);

  // The screen's name and its index at opening.
  const std::string& screen_name() const { return screen_name_; }
  int screen_index() const { return screen_index_; }

 private:
  struct State;
  class Window;

  ScreenProjectorOptions options_;
  std::shared_ptr<State> state_;
  Window* window_ = nullptr;
  std::string screen_name_;
  int screen_index_ = -1;
  int width_ = 0;
  int height_ = 0;
  double device_pixel_ratio_ = 1;
};

// Opens a ScreenProjector from any thread: it is constructed on the GUI thread (directly when
// called there) and destroyed there when its last owner lets go. Throws what the constructor
// throws (DeviceError "screen 'HDMI-1' not found; screens: ..." while the screen is not back),
// and DeviceError when the GUI thread does not answer within timeout_ms.
std::shared_ptr<ScreenProjector> OpenScreenProjector(const ScreenProjectorOptions& options,
                                                     int timeout_ms = 3000);

}  // namespace sp::hw
