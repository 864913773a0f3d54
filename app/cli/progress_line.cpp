#include "app/cli/progress_line.h"

#include <unistd.h>

#include <algorithm>
#include <cstdio>

namespace sp::app {

ProgressLine::ProgressLine(bool enabled, double plain_every_s)
    : enabled_(enabled),
      terminal_(::isatty(STDOUT_FILENO) == 1),
      plain_every_s_(plain_every_s),
      last_(std::chrono::steady_clock::now()) {}

ProgressLine::~ProgressLine() { Clear(); }

std::string ProgressLine::Text(const core::RunProgress& p) {
  char text[160];
  const char* what = p.validating ? "validation" : "level";
  int n = 0;
  if (p.validating)
    n = std::snprintf(text, sizeof text, "%s: capture %lld of %lld", what,
                      static_cast<long long>(p.pattern), static_cast<long long>(p.level_patterns));
  else if (p.level_patterns > 0)
    n = std::snprintf(text, sizeof text, "%s %d: pattern %lld of %lld (%lld so far)", what, p.level,
                      static_cast<long long>(p.pattern), static_cast<long long>(p.level_patterns),
                      static_cast<long long>(p.patterns_so_far));
  else
    n = std::snprintf(text, sizeof text, "%s %d: pattern %lld (%lld so far)", what, p.level,
                      static_cast<long long>(p.pattern), static_cast<long long>(p.patterns_so_far));
  std::string s(text, size_t(std::max(0, std::min<int>(n, int(sizeof text) - 1))));
  if (p.eta_s >= 0) {
    std::snprintf(text, sizeof text,
                  p.eta_s < 10 ? ", %.1f s left in the %s" : ", %.0f s left in the %s", p.eta_s,
                  p.validating ? "validation" : "level");
    s += text;
  }
  return s;
}

void ProgressLine::Show(const core::RunProgress& p) {
  if (!enabled_) return;
  std::lock_guard<std::mutex> lock(mutex_);
  const auto now = std::chrono::steady_clock::now();
  const double since = std::chrono::duration<double>(now - last_).count();
  const bool last_of_level = p.level_patterns > 0 && p.pattern >= p.level_patterns;
  if (terminal_) {
    if (since < 0.1 && !last_of_level) return;
    const std::string s = Text(p);
    // Over the previous line; spaces erase what the shorter new one leaves.
    std::printf("\r%s%s", s.c_str(),
                std::string(shown_ > s.size() ? shown_ - s.size() : 0, ' ').c_str());
    if (shown_ > s.size()) std::printf("\r%s", s.c_str());
    shown_ = s.size();
  } else {
    if (since < plain_every_s_) return;
    std::printf("progress: %s\n", Text(p).c_str());
  }
  std::fflush(stdout);
  last_ = now;
}

void ProgressLine::ClearLocked() {
  if (shown_ == 0) return;
  std::printf("\r%s\r", std::string(shown_, ' ').c_str());
  std::fflush(stdout);
  shown_ = 0;
}

void ProgressLine::Clear() {
  std::lock_guard<std::mutex> lock(mutex_);
  ClearLocked();
}

void ProgressLine::Print(const std::string& line) {
  std::lock_guard<std::mutex> lock(mutex_);
  ClearLocked();
  std::printf("%s\n", line.c_str());
  std::fflush(stdout);
}

}  // namespace sp::app
