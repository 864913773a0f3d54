#include <QGuiApplication>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <stdexcept>

#include "app/cli/commands.h"
#include "hw/rig/loopback.h"

namespace sp::app {

namespace {

void RunLoopbackCommand(const hw::LoopbackOptions& o) {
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
  const hw::LoopbackReport r = hw::RunLoopback(o);
  std::printf("%s\n", r.Summary().c_str());
  if (!r.passed()) throw std::runtime_error("loopback: the screen did not show every pattern pixel for pixel");
}

}  // namespace

void AddLoopbackCommand(CLI::App& app) {
  auto o = std::make_shared<hw::LoopbackOptions>();
  CLI::App* cmd = app.add_subcommand(
      "loopback",
      "Show patterns in the projector window on a screen and grab that screen: proves the display path "
      "pixel for pixel and measures its latency (the settle delay to use)");
  cmd->add_option("--screen", o->screen, "The projector's screen: index or name")->capture_default_str();
  cmd->add_option("--patterns", o->patterns, "Patterns to show")->capture_default_str();
  cmd->add_option("--tile", o->tile_px, "Tile size of the random patterns, pixels")->capture_default_str();
  cmd->add_option("--settle-ms", o->settle_ms, "Projector settle delay during the test, ms")->capture_default_str();
  cmd->add_option("--timeout-ms", o->timeout_ms, "Longest wait for a pattern to appear, ms")->capture_default_str();
  cmd->add_option("--seed", o->seed, "Pattern seed")->capture_default_str();
  cmd->callback([o] { RunLoopbackCommand(*o); });
}

}  // namespace sp::app
