#pragma once

#include <nlohmann/json.hpp>
#include <string>

#include "core/engine/acquisition.h"
#include "core/eval/self_validation.h"

namespace sp::core {

// What was acquired and how, for the report.
struct AcquisitionSetup {
  std::string scene;          // file path or built-in scene name
  std::string method = "symmetric";
  double tolerance = 0;
  double noise_sigma = 0;      // absolute noise added to a dense matrix (0: none or relative)
  double noise_relative = 0;   // noise relative to the brightest floodlit pixel (0: none)
  uint64_t seed = 0;
  // On a rig, how its camera's noise is known ("measured (rig.json)", "nominal", ...); empty
  // elsewhere (the JSON's camera_noise is then null).
  std::string camera_noise;
  std::string unlit_child = "never";  // AcquisitionOptions::unlit_child, as --unlit-child names it
};

// The JSON report of an acquisition (keys in docs/ENGINE.md, "The report"): rays, patterns,
// brute_force_patterns, ratio, levels (one object per level: level, patterns, rank1, empty,
// pixel, subdivided, unresolved, lit_blocks, engine_s, capture_s, cumulative_patterns,
// cumulative_s, relit_error, error), storage_bytes, relit_error, error, validation, engine_s,
// capture_s, complete. `error` holds the error by class of light; relit_error is its headline;
// both are null without ground truth. `validation` is null when no validation ran.
std::string AcquisitionReportJson(const AcquisitionSetup& setup, int width, int height,
                                  int channels, const AcquisitionResult& result,
                                  const ValidationReport* validation = nullptr);

// The error by class of light as JSON: {"headline", "broad", "entrywise", "indirect",
// "definition", "classes": {"point": {"rms", "worst", "patterns"}, ...}}; null when invalid.
nlohmann::json ErrorJson(const ErrorByClass& error);
// A validation report as JSON: captures, capture_s, estimate, low, high, noise_floor, truth,
// classes: {"point": {captures, estimate, low, high, noise_floor, truth}, ...}.
nlohmann::json ValidationJson(const ValidationReport& validation);

// One line per level for a terminal: level, patterns, node counts, time and error (headline,
// then point, line and broad light).
std::string LevelLine(const LevelStats& level);

// The one-line summary: patterns against brute force, storage, relit error, times.
std::string SummaryLine(const AcquisitionResult& result);

// The validation in two lines for a terminal: the estimate with its interval, noise floor and
// captures, and per class estimate (and truth where known).
std::string ValidationLines(const ValidationReport& validation);

// Why the tensor is suspect: the engine's guard (AcquisitionResult::suspect_reason) and the
// validation's noise check, joined; empty when neither doubts it.
std::string SuspectReason(const AcquisitionResult& result, const ValidationReport* validation);

}  // namespace sp::core
