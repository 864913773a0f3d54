#pragma once

#include <functional>
#include <nlohmann/json.hpp>
#include <string>

#include "core/source/acquisition_source.h"

namespace sp::core {

// A SourceSpec as JSON fields of an object, the one codec of a source: the tensor sidecar and a
// GUI run's record (ui/session) keep it so. Fields: "source" ("scene" or "npy"), "scene", "npy",
// "width", "height", "channels", "seed" (written as a signed 64-bit number: a seed >= 2^63
// reads back as the same unsigned value), "npy_noise", "npy_noise_sigma", "npy_symmetrize",
// "symmetry_tolerance", "calibration", "rig_seed" (signed, as the seed).
void WriteSourceJson(const SourceSpec& spec, nlohmann::json& object);

// Reads what WriteSourceJson wrote. A missing field reads as "" (texts), 0 (width, height),
// 3 (channels), 1 (seed) or SourceSpec's default. A field of the wrong type calls `fail` (which
// must throw) with the fault as a phrase: 'has a "width" that is not a whole number >= 0'.
SourceSpec ReadSourceJson(const nlohmann::json& object,
                          const std::function<void(const std::string&)>& fail);

}  // namespace sp::core
