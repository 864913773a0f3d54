#include "core/eval/acquisition_report.h"

#include "core/eval/format.h"

#include <cstdarg>
#include <cstdio>
#include <nlohmann/json.hpp>

namespace sp::core {

namespace {

nlohmann::json ErrorValue(double e) { return e < 0 ? nlohmann::json(nullptr) : nlohmann::json(e); }

std::string ErrorText(double e) { return e < 0 ? std::string("n/a") : Format("%.3f%%", 100 * e); }

}  // namespace

std::string AcquisitionReportJson(const AcquisitionSetup& setup, int width, int height,
                                  int channels, const AcquisitionResult& r) {
  nlohmann::json j;
  j["scene"] = setup.scene;
  j["method"] = setup.method;
  j["tolerance"] = setup.tolerance;
  j["noise_sigma"] = setup.noise_sigma;
  j["noise_relative"] = setup.noise_relative;
  j["seed"] = setup.seed;
  j["width"] = width;
  j["height"] = height;
  j["channels"] = channels;
  j["rays"] = int64_t(width) * height;
  j["patterns"] = r.patterns;
  j["brute_force_patterns"] = r.brute_force_patterns;
  j["ratio"] = r.patterns > 0 ? double(r.brute_force_patterns) / double(r.patterns) : 0.0;
  j["storage_bytes"] = r.storage_bytes;
  j["relit_error"] = ErrorValue(r.relit_error);
  j["engine_s"] = r.engine_s;
  j["capture_s"] = r.capture_s;
  j["complete"] = r.complete;
  j["budget_reached"] = r.budget_reached;
  nlohmann::json levels = nlohmann::json::array();
  int64_t cumulative_patterns = 0;
  double cumulative_s = 0;
  for (const LevelStats& l : r.levels) {
    cumulative_patterns += l.patterns;
    cumulative_s += l.engine_s + l.capture_s;
    levels.push_back({{"level", l.level},
                      {"patterns", l.patterns},
                      {"lit_blocks", l.lit_blocks},
                      {"tested", l.tested},
                      {"rank1", l.rank1},
                      {"empty", l.empty},
                      {"pixel", l.pixel},
                      {"subdivided", l.subdivided},
                      {"coarse", l.coarse},
                      {"unresolved", l.unresolved},
                      {"conflict_edges", l.conflict_edges},
                      {"square_edges", l.square_edges},
                      {"storage_bytes", l.storage_bytes},
                      {"engine_s", l.engine_s},
                      {"capture_s", l.capture_s},
                      {"cumulative_patterns", cumulative_patterns},
                      {"cumulative_s", cumulative_s},
                      {"relit_error", ErrorValue(l.relit_error)}});
  }
  j["levels"] = levels;
  return j.dump(2) + "\n";
}

std::string LevelLine(const LevelStats& l) {
  return Format("level %2d: %5lld patterns | rank-1 %6lld  empty %7lld  pixel %8lld  subdivided %6lld"
                "  left %6lld | engine %7.3f s  capture %8.1f s | relit error %s",
                l.level, static_cast<long long>(l.patterns), static_cast<long long>(l.rank1),
                static_cast<long long>(l.empty), static_cast<long long>(l.pixel),
                static_cast<long long>(l.subdivided), static_cast<long long>(l.unresolved),
                l.engine_s, l.capture_s, ErrorText(l.relit_error).c_str());
}

std::string SummaryLine(const AcquisitionResult& r) {
  const double ratio = r.patterns > 0 ? double(r.brute_force_patterns) / double(r.patterns) : 0.0;
  return Format("%s: %lld patterns (brute force %lld, %.1fx fewer), storage %.2f MB, relit error %s, "
                "engine %.2f s, capture %.1f min",
                r.complete ? "complete" : r.budget_reached ? "stopped at the pattern budget" : "stopped", static_cast<long long>(r.patterns),
                static_cast<long long>(r.brute_force_patterns), ratio, double(r.storage_bytes) / 1e6,
                ErrorText(r.relit_error).c_str(), r.engine_s, r.capture_s / 60.0);
}

}  // namespace sp::core
