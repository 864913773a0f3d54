// symphoto-cli: headless acquisition, relighting and scene export.

#include <cstdio>
#include <exception>

#include "app/cli/commands.h"
#include "app/cli/option_checks.h"
#include "app/version.h"

namespace sp::app {

namespace {
std::string g_command_line;
}

void SetCommandLine(int argc, char** argv) {
  g_command_line = "symphoto-cli";
  for (int i = 1; i < argc; ++i) g_command_line += std::string(" ") + argv[i];
}

const std::string& CommandLine() { return g_command_line; }

}  // namespace sp::app

int main(int argc, char** argv) {
  CLI::App app{"symphoto-cli: measure, relight and export light transport by symmetric photography"};
  app.set_version_flag("--version", std::string("symphoto-cli ") + SP_VERSION);
  app.require_subcommand(1);
  sp::app::AddAcquireCommand(app);
  sp::app::AddRelightCommand(app);
  sp::app::AddSceneCommands(app);
  sp::app::AddBenchCommand(app);
  sp::app::AddLoopbackCommand(app);
  sp::app::AddCalibrateCommand(app);
  sp::app::SetCommandLine(argc, argv);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    if (code != 0) {
      const std::string hint = sp::app::SuggestOptions(app, argc, argv);
      if (!hint.empty()) std::fprintf(stderr, "%s", hint.c_str());
    }
    return code;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "symphoto-cli: %s\n", e.what());
    return 1;
  }
  return 0;
}
