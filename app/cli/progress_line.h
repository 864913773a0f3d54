#pragma once

#include <chrono>
#include <mutex>
#include <string>

#include "core/run/run_controller.h"

namespace sp::app {

// The live progress of `acquire`, between its level lines: the level, the pattern of the
// level's count, the patterns so far and the time left in the level. On a terminal it is one
// line rewritten in place (at most ten times a second) and erased before any other line is
// printed; elsewhere (a pipe, a log file) it is a plain line at most every `plain_every_s`.
//
//   ProgressLine progress(!args.quiet);
//   callbacks.on_progress = [&](const core::RunProgress& p) { progress.Show(p); };
//   progress.Print(core::LevelLine(stats));   // any other line of the run
//
// Thread-safe: the run's thread shows progress while fault messages come from the same or
// another thread.
class ProgressLine {
 public:
  explicit ProgressLine(bool enabled, double plain_every_s = 10);
  ~ProgressLine();
  ProgressLine(const ProgressLine&) = delete;
  ProgressLine& operator=(const ProgressLine&) = delete;

  void Show(const core::RunProgress& p);
  // Prints `line` (with a newline) to stdout, the progress line erased first.
  void Print(const std::string& line);
  // Erases the progress line, if one is shown.
  void Clear();

  // "level 4: pattern 40 of 152 (612 so far), 12 s left in the level".
  static std::string Text(const core::RunProgress& p);

 private:
  void ClearLocked();

  bool enabled_;
  bool terminal_;
  double plain_every_s_;
  std::mutex mutex_;
  size_t shown_ = 0;  // characters of the line on the terminal, 0 when none
  std::chrono::steady_clock::time_point last_;  // of the last line shown (first: the start)
};

}  // namespace sp::app
