#pragma once

#include <CLI/CLI.hpp>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>

#include "app/cli/scene_source.h"
#include "core/engine/measurement.h"

namespace sp::app {

// Each command registers its options on the CLI11 app and its callback does the work. A
// callback throws std::exception with a sentence for the user on any failure.
void AddAcquireCommand(CLI::App& app);
void AddRelightCommand(CLI::App& app);
void AddSceneCommands(CLI::App& app);
void AddBenchCommand(CLI::App& app);
void AddLoopbackCommand(CLI::App& app);
void AddCalibrateCommand(CLI::App& app);

// Measurements of a built-in mirror-array scene through the virtual lab's raw devices and the
// calibration file `calibration` (read and checked against the rig at once; throws a sentence
// when it is stale, damaged or made for another rig).
std::function<std::unique_ptr<core::Measurement>()> CalibratedMeasurementFactory(const SceneSpec& spec,
                                                                                 const std::string& calibration,
                                                                                 uint64_t seed);

// The command line as typed (for reports), recorded by main().
void SetCommandLine(int argc, char** argv);
const std::string& CommandLine();

}  // namespace sp::app
