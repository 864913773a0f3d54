#pragma once

#include <CLI/CLI.hpp>

namespace sp::app {

// Each command registers its options on the CLI11 app and its callback does the work. A
// callback throws std::exception with a sentence for the user on any failure.
void AddAcquireCommand(CLI::App& app);
void AddRelightCommand(CLI::App& app);
void AddSceneCommands(CLI::App& app);

}  // namespace sp::app
