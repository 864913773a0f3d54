#include <QEventLoop>
#include <QGuiApplication>
#include <QTimer>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <stdexcept>

#include "app/cli/commands.h"
#include "app/cli/option_checks.h"
#include "hw/device_error.h"
#include "hw/rig/loopback.h"
#include "hw/screen/screens.h"

namespace sp::app {

namespace {

// Waits, with the event loop running (so that Qt sees screens come and go), until the screen
// `spec` is there again or `wait_s` seconds have passed (< 0: no limit); true when it is back.
bool WaitForScreen(const std::string& spec, double wait_s) {
  const auto start = std::chrono::steady_clock::now();
  for (;;) {
    QEventLoop loop;
    QTimer::singleShot(1000, &loop, &QEventLoop::quit);
    loop.exec();
    try {
      hw::FindScreen(spec);
      return true;
    } catch (const hw::DeviceError&) {
    }
    const double waited = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    if (wait_s >= 0 && waited >= wait_s) return false;
  }
}

void RunLoopbackCommand(const hw::LoopbackOptions& o, double device_wait_s) {
  o.Check();
  if (!std::getenv("DISPLAY") && !std::getenv("WAYLAND_DISPLAY"))
    throw std::runtime_error(
        "loopback: no display. It shows patterns on a second screen and grabs that screen; run it on a "
        "desktop with two screens, or under Xvfb: Xvfb :99 -screen 0 1280x800x24 -screen 1 1024x768x24 & "
        "DISPLAY=:99 symphoto-cli loopback");
  static int argc = 1;
  static char name[] = "symphoto-cli";
  static char* argv[] = {name, nullptr};
  QGuiApplication app(argc, argv);
  hw::FindScreen(o.screen);  // a screen that is not there at the start is refused at once
  hw::LoopbackReport r;
  for (;;) {
    try {
      r = hw::RunLoopback(o);
      break;
    } catch (const hw::DeviceError& e) {
      // The screen went away (unplugged, switched off): the test starts again once it is back.
      if (e.kind() == core::FaultKind::kConfiguration || device_wait_s == 0) throw;
      std::printf("loopback: %s\n", e.what());
      std::printf("loopback: waiting for screen '%s' to come back, checking every second%s (Ctrl-C to stop); "
                  "the test then starts again\n",
                  o.screen.c_str(), device_wait_s < 0 ? "" : (" for up to " + std::to_string(int(device_wait_s)) + " s").c_str());
      std::fflush(stdout);
      if (!WaitForScreen(o.screen, device_wait_s))
        throw std::runtime_error(std::string(e.what()) + " (gave up after waiting " + std::to_string(int(device_wait_s)) +
                                 " s for screen '" + o.screen + "')");
      std::printf("loopback: screen '%s' is back; starting again\n", o.screen.c_str());
    }
  }
  std::printf("%s\n", r.Summary().c_str());
  if (!r.passed()) throw std::runtime_error("loopback: the screen did not show every pattern pixel for pixel");
}

}  // namespace

void AddLoopbackCommand(CLI::App& app) {
  auto o = std::make_shared<hw::LoopbackOptions>();
  auto device_wait_s = std::make_shared<double>(300);
  CLI::App* cmd = app.add_subcommand(
      "loopback",
      "Show patterns in the projector window on a screen and grab that screen: proves the display path "
      "pixel for pixel and measures its latency (the settle delay to use)");
  cmd->add_option("--screen", o->screen, "The projector's screen: index or name")->capture_default_str();
  cmd->add_option("--patterns", o->patterns, "Patterns to show (1 to 10000)")
      ->check(CLI::Range(1, 10000))
      ->capture_default_str();
  cmd->add_option("--tile", o->tile_px, "Tile size of the random patterns, pixels")
      ->check(kPositive)
      ->capture_default_str();
  cmd->add_option("--settle-ms", o->settle_ms, "Projector settle delay during the test, ms")
      ->check(kNonNegative)
      ->capture_default_str();
  cmd->add_option("--timeout-ms", o->timeout_ms, "Longest wait for a pattern to appear, ms")
      ->check(kPositive)
      ->capture_default_str();
  cmd->add_option("--seed", o->seed, "Pattern seed")->capture_default_str();
  cmd->add_option("--device-wait", *device_wait_s,
                  "When the screen goes away, wait this long for it, seconds, then stop (-1: wait forever, 0: stop at once)")
      ->capture_default_str();
  cmd->callback([o, device_wait_s] { RunLoopbackCommand(*o, *device_wait_s); });
}

}  // namespace sp::app
