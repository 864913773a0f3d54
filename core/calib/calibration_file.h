#pragma once

#include <string>

#include "core/calib/calibration.h"

namespace sp::core {

// The calibration file: a JSON document (format "symphoto-calibration", version, rig identity,
// ray space, exposure, dark and black levels, projector response, the views with their tiles,
// homographies and camera quads, the checks' figures) and two EXR maps beside it,
// "<stem>.projector.exr" and "<stem>.camera.exr" (stem: the path without ".json"), one pixel per
// ray holding (x, y, view + 1) of the ray's centre on that device (view 0: no view, x = y = -1).
// The JSON records each map's file name and a hash of its values. Reading looks for a map in
// the JSON's own directory, under its recorded name and then under the name the JSON's current
// stem gives, and takes the first whose hash matches: a JSON renamed or moved with its maps, or
// renamed alone, still finds them.
//
//   WriteCalibration("calib.json", calibration);      // maps first, then the JSON, atomically
//   Calibration c = ReadCalibration("calib.json");      // throws CalibrationError
//   c.CheckFits(rig.identity(), "calib.json");          // refuses another camera or resolution
//
// Reading refuses, with a sentence naming the file and the fault: a file that is missing or not
// JSON, another format or version (stale), a missing or malformed field, non-finite numbers,
// inconsistent views (see Calibration::CheckConsistent), a missing map (naming where it looked),
// a map of the wrong size, a map whose values do not match its recorded hash (damaged or from
// another calibration), and a map that disagrees with the homographies by more than 0.01 pixel.
void WriteCalibration(const std::string& path, const Calibration& calibration);
Calibration ReadCalibration(const std::string& path);

// The current time as ISO 8601 UTC (for Calibration::created_utc).
std::string UtcNow();

}  // namespace sp::core
