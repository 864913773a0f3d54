#pragma once

#include <string>

#include "core/engine/acquisition.h"

namespace sp::core {

// What was acquired and how, for the report.
struct AcquisitionSetup {
  std::string scene;          // file path or built-in scene name
  std::string method = "symmetric";
  double tolerance = 0;
  double noise_sigma = 0;      // absolute noise added to a dense matrix (0: none or relative)
  double noise_relative = 0;   // noise relative to the brightest floodlit pixel (0: none)
  uint64_t seed = 0;
};

// The JSON report of an acquisition: rays, patterns, brute_force_patterns, ratio, levels (one
// object per level: level, patterns, rank1, empty, pixel, subdivided, unresolved, lit_blocks,
// engine_s, capture_s, cumulative_patterns, cumulative_s, relit_error), storage_bytes,
// relit_error, engine_s, capture_s, complete. relit_error is null without ground truth.
std::string AcquisitionReportJson(const AcquisitionSetup& setup, int width, int height,
                                  int channels, const AcquisitionResult& result);

// One line per level for a terminal: level, patterns, node counts, time and error.
std::string LevelLine(const LevelStats& level);

// The one-line summary: patterns against brute force, storage, relit error, times.
std::string SummaryLine(const AcquisitionResult& result);

}  // namespace sp::core
