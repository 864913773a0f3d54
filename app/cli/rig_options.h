#pragma once

#include <CLI/CLI.hpp>
#include <QGuiApplication>
#include <memory>
#include <string>

#include "hw/rig/rig_setup.h"

namespace sp::app {

// The options that name a rig's devices and its camera settings (--camera, --projector-screen,
// --pixel-format, --exposure-us, --exposures, --settle-ms), as acquire and calibrate take them.
// `what` says what the camera is for ("Acquire on a rig instead of --scene").
void AddRigOptions(CLI::App* cmd, hw::RigSetup* setup, const std::string& what);

// The application a projector window needs when `setup` names a screen (null otherwise); it
// must outlive the rig. Throws std::runtime_error when there is no display.
std::unique_ptr<QGuiApplication> GuiForProjector(const hw::RigSetup& setup);

}  // namespace sp::app
