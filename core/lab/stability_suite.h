#pragma once

#include <string>
#include <vector>

namespace sp::core {

// One case of the stability suite: a stiff, extreme or invalid input and what came of it.
struct StabilityOutcome {
  std::string name;       // short name, e.g. "dynamic range 10^6:1"
  std::string input;      // what was measured, e.g. "hdr-extreme 32x32 through the virtual lab"
  bool refused = false;   // the input was refused (with `message`), nothing was acquired
  std::string message;    // the refusal's message, or a note on the outcome
  int64_t patterns = 0;
  int64_t brute_force_patterns = 0;
  double relit_error = -1;   // the headline: the worst class of light but floodlit
  double broad_error = -1;   // the worst broad class (block mosaics, smooth light)
  double point_error = -1;   // single rays
  // Point light against brute force, where the case measures it (else -1 and 0): every ray lit
  // on its own and captured once, as brute force does. The rays whose single capture is closer
  // to their light than black is (error < 100%) are `point_resolved`; over them the RMS error of
  // the captures (`point_capture_error`) and of the tensor (`point_resolved_error`); over the
  // others, the tensor's (`point_unresolved_error`).
  int64_t point_resolved = 0;
  int64_t point_unresolved = 0;
  double point_capture_error = -1;
  double point_resolved_error = -1;
  double point_unresolved_error = -1;
  double dynamic_range = 0;  // floodlit max / min over non-zero pixels, where measured
  // The headline after level 0 (the floodlit image alone), and the largest rise of the headline
  // from one level to the next, relative to the level before (0 when it never rose); -1 where
  // not measured.
  double level0_error = -1;
  double largest_rise = -1;
  int64_t saturated = 0;  // values the engine was told saturated (AcquisitionResult::saturated)
  // Dim light on its own terms (ErrorByClass::dim, bright): pixels below 1e-3 of the brightest
  // floodlit one; -1 where the scene has none.
  double dim_error = -1;
  double bright_error = -1;
  bool tensor_finite = false;  // every stored factor finite and the structure valid
  // The case's own criterion, evaluated: what a user would check (see StabilitySuite).
  bool passed = false;
  std::string criterion;
};

// Runs the stability cases (the user asked for numerical stability on stiff and extreme
// cases): a floodlit dynamic range of at least 10^6:1 (hdr-extreme), signal at the noise floor
// (dark), a single pixel, 1xN images, odd and prime sizes, an asymmetric measurement (a lens ghost),
// an all-zero scene, a saturated sensor, NaN in an input .npy file, and a zero-energy block
// next to a bright one. `scratch_dir` receives the .npy files of the file cases. Deterministic.
std::vector<StabilityOutcome> RunStabilitySuite(const std::string& scratch_dir);

// The outcomes as a Markdown table.
std::string StabilityMarkdown(const std::vector<StabilityOutcome>& outcomes);

}  // namespace sp::core
