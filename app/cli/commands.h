#pragma once

#include <CLI/CLI.hpp>
#include <string>

namespace sp::app {

// Each command registers its options on the CLI11 app and its callback does the work. A
// callback throws std::exception with a sentence for the user on any failure.
void AddAcquireCommand(CLI::App& app);
void AddRelightCommand(CLI::App& app);
void AddSceneCommands(CLI::App& app);
void AddBenchCommand(CLI::App& app);
void AddLoopbackCommand(CLI::App& app);

// The command line as typed (for reports), recorded by main().
void SetCommandLine(int argc, char** argv);
const std::string& CommandLine();

}  // namespace sp::app
