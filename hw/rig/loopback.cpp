#include "hw/rig/loopback.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <memory>
#include <random>
#include <sstream>
#include <stdexcept>

#include "core/tensor/image.h"
#include "hw/camera/screen_grab_camera.h"
#include "hw/projector/screen_projector.h"
#include "hw/screen/gui_thread.h"

namespace sp::hw {

namespace {

double NowSeconds() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

// Random grey tiles, each channel its own level, over a random one-pixel checker of two more
// levels: tiles catch offsets and scaling, the checker catches filtering.
core::Image MakePattern(int width, int height, int tile, std::mt19937_64& rng) {
  std::uniform_int_distribution<int> level(0, 255);
  const int tx = (width + tile - 1) / tile, ty = (height + tile - 1) / tile;
  std::vector<int> tiles(size_t(tx) * size_t(ty) * 3);
  for (int& t : tiles) t = level(rng);
  const int lo = level(rng), hi = level(rng);
  core::Image p(int64_t(width) * height, 3);
  for (int y = 0; y < height; ++y)
    for (int x = 0; x < width; ++x)
      for (int c = 0; c < 3; ++c) {
        const size_t t = (size_t(y / tile) * size_t(tx) + size_t(x / tile)) * 3 + size_t(c);
        // One pixel in five of each tile row shows the checker.
        const int v = (x % 5 == 0) ? (((x + y) & 1) ? hi : lo) : tiles[t];
        p(int64_t(y) * width + x, c) = v / 255.0;
      }
  return p;
}

// Pixels whose grabbed 8-bit levels differ from the pattern's.
int64_t Mismatch(const Frame& grab, const core::Image& pattern) {
  int64_t bad = 0;
  const int64_t n = int64_t(grab.width) * grab.height;
  for (int64_t i = 0; i < n; ++i)
    for (int c = 0; c < 3; ++c)
      if (std::lround(grab.pixels[size_t(i) * 3 + size_t(c)] * 255.0f) !=
          std::lround(pattern(i, c) * 255.0)) {
        ++bad;
        break;
      }
  return bad;
}

}  // namespace

void LoopbackOptions::Check() const {
  if (screen.empty()) throw std::invalid_argument("no screen given; name the projector's screen by index or name");
  if (patterns < 1 || patterns > 10000)
    throw std::invalid_argument("the number of patterns must be 1 to 10000, got " +
                                std::to_string(patterns));
  if (warmup_patterns < 0 || warmup_patterns > 100)
    throw std::invalid_argument("the number of warm-up patterns must be 0 to 100, got " +
                                std::to_string(warmup_patterns));
  if (tile_px < 1)
    throw std::invalid_argument("the tile size must be at least 1 pixel, got " +
                                std::to_string(tile_px));
  if (!(settle_ms >= 0) || !std::isfinite(settle_ms))
    throw std::invalid_argument("the settle delay must be a finite number of ms >= 0");
  if (timeout_ms < 1)
    throw std::invalid_argument("the timeout must be at least 1 ms, got " +
                                std::to_string(timeout_ms));
}

std::string LoopbackReport::Summary() const {
  std::ostringstream s;
  s.setf(std::ios::fixed);
  s.precision(1);
  s << "loopback on screen " << screen << ": " << exact << " of " << patterns
    << " patterns pixel-exact" << (passed() ? "" : " (FAILED)") << "\n";
  if (worst_pattern >= 0)
    s << "  worst: pattern " << worst_pattern << ", " << worst_mismatch << " pixels differ\n";
  s << "  display-to-capture latency: mean " << latency_mean_ms << " ms, max " << latency_max_ms
    << " ms (grab " << grab_ms << " ms)\n";
  s << "  presented report: mean " << present_mean_ms << " ms, max " << present_max_ms
    << " ms after the request\n";
  // The capture waits for the presented report and then for the settle delay, so the delay
  // needs to cover only what the report does not: the display-to-capture latency above is
  // mostly the report's own wait, which every capture pays anyway.
  s << "  recommended --settle-ms for the display path: " << recommended_settle_ms;
  if (recommended_settle_ms == 0)
    s << " (every pattern was on the screen by the time its presented report came; a capture waits for "
         "that report, so the latency above needs no settle delay)";
  else
    s << " (a pattern was still missing from the screen up to that long after its presented report)";
  s << "; add the projector's own latency, which a screen grab does not see\n";
  return s.str();
}

LoopbackReport RunLoopback(const LoopbackOptions& options) {
  options.Check();
  RequireGuiApplication("the loopback test");
  if (!OnGuiThread())
    throw std::logic_error("RunLoopback must be called on the GUI thread (it opens a window)");

  ScreenProjectorOptions po;
  po.screen = options.screen;
  po.settle_ms = options.settle_ms;
  ScreenProjector projector(po);  // throws "screen 'X' not found; screens: ..."
  ScreenGrabOptions go;
  go.screen = options.screen;
  ScreenGrabCamera camera(go);

  LoopbackReport report;
  report.screen = std::to_string(projector.screen_index()) + " '" + projector.screen_name() + "' " +
                  std::to_string(projector.width()) + " x " + std::to_string(projector.height());
  report.width = projector.width();
  report.height = projector.height();
  report.patterns = options.patterns;

  // The window lives on this thread: the patterns are shown and grabbed from a worker while
  // this thread's event loop runs.
  RunOffGuiThread([&] {
    // Warm-up: the window is mapped and the display and grab paths have run a few times
    // before anything is timed.
    std::mt19937_64 rng(options.seed);
    projector.ShowBlack(options.timeout_ms);
    for (int i = 0; i < options.warmup_patterns; ++i) {
      projector.Show(MakePattern(projector.width(), projector.height(), options.tile_px, rng),
                     options.timeout_ms);
      camera.Snap(options.timeout_ms);
    }
    double grab_total_ms = 0;
    int grabs = 0;
    double settle_needed_s = 0;
    double lat_sum = 0, present_sum = 0;
    int matched = 0;
    for (int i = 0; i < options.patterns; ++i) {
      const core::Image pattern =
          MakePattern(projector.width(), projector.height(), options.tile_px, rng);
      const double t0 = NowSeconds();
      const uint64_t id = projector.Post(pattern);
      // Poll the screen until the pattern is there, or the timeout passes.
      double latency = -1;
      int64_t last_bad = 0;
      double first_match_start = -1, last_miss_start = -1;
      while (NowSeconds() - t0 < options.timeout_ms * 1e-3) {
        const double g0 = NowSeconds();
        const Frame grab = camera.Snap(options.timeout_ms);
        const double g1 = NowSeconds();
        grab_total_ms += (g1 - g0) * 1e3;
        ++grabs;
        last_bad = Mismatch(grab, pattern);
        if (last_bad == 0) {
          latency = (g1 - t0) * 1e3;
          first_match_start = g0;
          break;
        }
        last_miss_start = g0;
      }
      const double presented_s = projector.WaitPresented(id, options.timeout_ms);
      const double present_ms = (presented_s - t0) * 1e3;
      report.present_max_ms = std::max(report.present_max_ms, present_ms);
      present_sum += present_ms;
      report.latency_ms.push_back(latency);
      if (latency >= 0) {
        ++matched;
        lat_sum += latency;
        report.latency_max_ms = std::max(report.latency_max_ms, latency);
        // A grab that started after the presented report and still missed the pattern means
        // the report came early: the display needed until somewhere between that grab's
        // start and the first good grab's start; take the upper bound.
        if (last_miss_start > presented_s)
          settle_needed_s = std::max(settle_needed_s, first_match_start - presented_s);
        ++report.exact;
      } else if (last_bad > report.worst_mismatch) {
        report.worst_mismatch = last_bad;
        report.worst_pattern = i;
      }
    }
    report.present_mean_ms = present_sum / options.patterns;
    report.latency_mean_ms = matched ? lat_sum / matched : 0;
    report.grab_ms = grabs ? grab_total_ms / grabs : 0;
    report.recommended_settle_ms = std::ceil(std::max(0.0, settle_needed_s) * 1e3);
  });
  return report;
}

}  // namespace sp::hw
