// Fuzzes ReadCalibration (core/calib/calibration_file.h): the calibration JSON and its two EXR
// maps. The input is up to three parts cut at "\n@@@@\n" (tests/fuzz/fuzz_util.h): the JSON,
// the projector map and the camera map, written to calib.json, calib.projector.exr and
// calib.camera.exr in a scratch directory in memory (a map missing from the input is missing on
// disk). The seeds hold valid maps, so mutating the JSON runs against valid maps beside it, and
// mutating a map runs against its valid JSON. The documented refusal is CalibrationError;
// std::runtime_error from below it is tolerated too; anything else is a finding.

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <stdexcept>

#include "core/calib/calibration_file.h"
#include "tests/fuzz/fuzz_util.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::vector<std::string_view> parts = sp::fuzz::SplitParts(data, size, 3);
  const std::string dir = sp::fuzz::ScratchDir("calibration");
  const char* files[3] = {"/calib.json", "/calib.projector.exr", "/calib.camera.exr"};
  for (size_t k = 0; k < 3; ++k) {
    const std::string path = dir + files[k];
    if (k < parts.size()) {
      sp::fuzz::WriteBytes(path, parts[k]);
    } else {
      std::error_code ec;
      std::filesystem::remove(path, ec);
    }
  }
  try {
    const sp::core::Calibration c = sp::core::ReadCalibration(dir + files[0]);
    c.CheckConsistent("read back");  // what was read must be usable
  } catch (const sp::core::CalibrationError&) {
  } catch (const std::runtime_error&) {
  }
  return 0;
}
