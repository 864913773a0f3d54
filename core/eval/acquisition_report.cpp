#include "core/eval/acquisition_report.h"

#include "core/base/format.h"

#include <cmath>
#include <cstdarg>
#include <cstdio>
#include <nlohmann/json.hpp>

namespace sp::core {

namespace {

nlohmann::json ErrorValue(double e) { return e < 0 ? nlohmann::json(nullptr) : nlohmann::json(e); }

std::string ErrorText(double e) { return e < 0 ? std::string("n/a") : Format("%.3f%%", 100 * e); }

std::string Pct(double e) { return e < 0 ? std::string("-") : Format("%.2f%%", 100 * e); }

// Engine time by phase (EnginePhases), seconds.
nlohmann::json PhasesJson(const EnginePhases& p) {
  return {{"plan", p.plan_s},         {"schedule", p.schedule_s}, {"predict", p.predict_s},
          {"subtract", p.subtract_s}, {"test", p.test_s},         {"missing_light", p.missing_light_s}};
}

}  // namespace

nlohmann::json ErrorJson(const ErrorByClass& e) {
  if (!e.valid()) return nullptr;
  nlohmann::json classes = nlohmann::json::object();
  for (const ClassError& c : e.classes) {
    if (c.patterns == 0 && c.skipped == 0) continue;
    classes[LightClassName(c.cls)] = {
        {"rms", c.rms}, {"worst", c.worst}, {"patterns", c.patterns}, {"skipped", c.skipped}};
  }
  return {{"headline", e.headline},
          {"broad", ErrorValue(e.broad)},
          {"entrywise", ErrorValue(e.entrywise)},
          {"indirect", ErrorValue(e.indirect)},
          {"dim_pixels", e.dim_pixels},
          {"dim", ErrorValue(e.dim)},
          {"bright", ErrorValue(e.bright)},
          {"definition",
           "headline: the largest RMS relative error over the classes of light but floodlit (the "
           "acquisition's own first capture); broad: the largest over block2..block16 and smooth; "
           "dim (bright): under broad and floodlit light, the error over the pixels below (above) "
           "1e-3 of the brightest floodlit pixel, relative to their own energy"},
          {"classes", classes}};
}

nlohmann::json ValidationJson(const ValidationReport& v) {
  nlohmann::json classes = nlohmann::json::object();
  for (const ClassEstimate& c : v.classes)
    classes[LightClassName(c.cls)] = {{"captures", c.captures},
                                      {"below_noise", c.below_noise},
                                      {"unscored_share", c.unscored_share},
                                      {"estimate", ErrorValue(c.estimate)},
                                      {"low", ErrorValue(c.low)},
                                      {"high", ErrorValue(c.high)},
                                      {"noise_floor", ErrorValue(c.noise_floor)},
                                      {"truth", ErrorValue(c.truth)}};
  return {{"captures", v.captures},       {"capture_s", v.capture_s},
          {"estimate", ErrorValue(v.estimate)}, {"low", ErrorValue(v.low)},
          {"high", ErrorValue(v.high)},   {"noise_floor", ErrorValue(v.noise_floor)},
          {"truth", ErrorValue(v.truth)}, {"classes", classes},
          {"noise_check", {{"captures", v.noise_check_captures},
                           {"pixels", v.noise_check_pixels},
                           {"identical", v.noise_check_identical},
                           {"ratio", v.noise_ratio >= 0 ? nlohmann::json(v.noise_ratio) : nlohmann::json(nullptr)}}},
          {"suspect", v.suspect},
          {"suspect_reason", v.suspect_reason}};
}

std::string AcquisitionReportJson(const AcquisitionSetup& setup, int width, int height,
                                  int channels, const AcquisitionResult& r,
                                  const ValidationReport* validation) {
  nlohmann::json j;
  j["scene"] = setup.scene;
  j["method"] = setup.method;
  j["tolerance"] = setup.tolerance;
  j["unlit_child"] = setup.unlit_child;
  j["noise_sigma"] = setup.noise_sigma;
  j["noise_relative"] = setup.noise_relative;
  j["seed"] = setup.seed;
  j["camera_noise"] = setup.camera_noise.empty() ? nlohmann::json(nullptr) : nlohmann::json(setup.camera_noise);
  j["width"] = width;
  j["height"] = height;
  j["channels"] = channels;
  j["rays"] = int64_t(width) * height;
  j["patterns"] = r.patterns;
  j["brute_force_patterns"] = r.brute_force_patterns;
  j["ratio"] = r.patterns > 0 ? double(r.brute_force_patterns) / double(r.patterns) : 0.0;
  j["storage_bytes"] = r.storage_bytes;
  j["relit_error"] = ErrorValue(r.relit_error);
  j["error"] = ErrorJson(r.error);
  j["validation"] = validation ? ValidationJson(*validation) : nlohmann::json(nullptr);
  j["validation_captures"] = validation ? validation->captures : 0;  // apart from `patterns`
  // The tensor is suspect when the engine's guard doubted it, or the validation's noise check
  // found the claimed noise wrong.
  const std::string suspect = SuspectReason(r, validation);
  j["suspect"] = !suspect.empty();
  j["suspect_reason"] = suspect;
  j["guard"] = {{"guarded", r.guarded},
                {"floodlit_noise_ratio", r.floodlit_noise_ratio},
                {"stopped", r.guard_stopped},
                {"reason", r.suspect_reason}};
  j["engine_s"] = r.engine_s;
  j["threads"] = r.threads;
  j["engine_phases_s"] = PhasesJson(r.phases);
  j["capture_s"] = r.capture_s;
  j["complete"] = r.complete;
  j["budget_reached"] = r.budget_reached;
  j["missing_light"] = r.missing_light;
  j["saturated"] = r.saturated;
  // The units of every figure above and in `levels` (the terminal shows errors in percent).
  j["units"] = {{"time", "s (engine_s, capture_s, cumulative_s)"},
                {"error", "fraction of the relit image's norm (0.01 is 1%)"},
                {"storage", "bytes"}};
  nlohmann::json levels = nlohmann::json::array();
  int64_t cumulative_patterns = 0;
  double cumulative_s = 0;
  for (const LevelStats& l : r.levels) {
    cumulative_patterns += l.patterns;
    cumulative_s += l.engine_s + l.capture_s;
    levels.push_back({{"level", l.level},
                      {"patterns", l.patterns},
                      {"lit_blocks", l.lit_blocks},
                      {"derived_blocks", l.derived_blocks},
                      {"tested", l.tested},
                      {"rank1", l.rank1},
                      {"empty", l.empty},
                      {"pruned", l.pruned},
                      {"dim_kept", l.dim_kept},
                      {"pixel", l.pixel},
                      {"subdivided", l.subdivided},
                      {"coarse", l.coarse},
                      {"unresolved", l.unresolved},
                      {"conflict_edges", l.conflict_edges},
                      {"square_edges", l.square_edges},
                      {"clique_bound", l.clique_bound},
                      {"dsatur_colours", l.dsatur_colours},
                      {"storage_bytes", l.storage_bytes},
                      {"missing_light", l.missing_light},
                      {"saturated", l.saturated},
                      {"guarded", l.guarded},
                      {"engine_s", l.engine_s},
                      {"engine_phases_s", PhasesJson(l.phases)},
                      {"capture_s", l.capture_s},
                      {"cumulative_patterns", cumulative_patterns},
                      {"cumulative_s", cumulative_s},
                      {"relit_error", ErrorValue(l.relit_error)},
                      {"error", ErrorJson(l.error)}});
  }
  j["levels"] = levels;
  return j.dump(2) + "\n";
}

std::string LevelLine(const LevelStats& l) {
  return Format("level %2d: %5lld pattern%s | rank-1 %6lld  empty %7lld  pixel %8lld  subdivided %6lld"
                "  left %6lld | engine %7.3f s  capture %8.1f s | relit error %s%s",
                l.level, static_cast<long long>(l.patterns), l.patterns == 1 ? " " : "s", static_cast<long long>(l.rank1),
                static_cast<long long>(l.empty), static_cast<long long>(l.pixel),
                static_cast<long long>(l.subdivided), static_cast<long long>(l.unresolved),
                l.engine_s, l.capture_s, ErrorText(l.relit_error).c_str(),
                l.error.valid() ? Format(" (point %s, line %s, broad %s)", Pct(l.error.of(LightClass::kPoint).rms).c_str(),
                                         Pct(l.error.of(LightClass::kLine).rms).c_str(), Pct(l.error.broad).c_str())
                                      .c_str()
                                : "") +
         (l.saturated > 0 ? Format(" | %lld saturated", static_cast<long long>(l.saturated)) : std::string());
}

std::string ValidationLines(const ValidationReport& v) {
  std::string s = Format("validation: %lld captures (%.1f s), estimated error %s [%s, %s], noise floor %s",
                         static_cast<long long>(v.captures), v.capture_s, Pct(v.estimate).c_str(),
                         Pct(v.low).c_str(), Pct(v.high).c_str(), Pct(v.noise_floor).c_str());
  if (v.truth >= 0) s += Format(", true %s", Pct(v.truth).c_str());
  if (v.noise_ratio >= 0)
    s += Format("\nnoise check: a repeated capture differs by %.2f times the claimed noise (%lld pixel values)",
                std::sqrt(v.noise_ratio), static_cast<long long>(v.noise_check_pixels));
  if (v.noise_check_identical)
    s += Format("\nnoise check: the repeated capture is identical to the first (%lld pixel values): the "
                "measurement repeats exactly, so repeating cannot test its claimed noise",
                static_cast<long long>(v.noise_check_pixels));
  if (v.suspect) s += "\nSUSPECT TENSOR: " + v.suspect_reason;
  s += "\nvalidation by class:";
  for (const ClassEstimate& c : v.classes) {
    s += Format(" %s %s", LightClassName(c.cls), Pct(c.estimate).c_str());
    if (c.truth >= 0) s += Format(" (true %s)", Pct(c.truth).c_str());
    s += Format(" n=%lld", static_cast<long long>(c.captures));
    if (c.below_noise > 0)
      s += Format(" (+%lld below the noise, standing for %.1f%% of the class, not scored)", static_cast<long long>(c.below_noise),
                  100 * c.unscored_share);
    s += ";";
  }
  return s;
}

namespace {

// "12.0x fewer than brute force", "1.3x more than brute force", "as many as brute force".
std::string AgainstBruteForce(int64_t patterns, int64_t brute) {
  if (patterns <= 0 || brute <= 0) return Format("brute force %lld", static_cast<long long>(brute));
  if (patterns == brute) return Format("as many as brute force, %lld", static_cast<long long>(brute));
  if (patterns < brute)
    return Format("brute force %lld, %.1fx fewer", static_cast<long long>(brute), double(brute) / double(patterns));
  return Format("brute force %lld, %.1fx more", static_cast<long long>(brute), double(patterns) / double(brute));
}

// Bytes in the unit that shows them: B, kB or MB (10^3, 10^6).
std::string Bytes(int64_t bytes) {
  if (bytes < 1000) return Format("%lld B", static_cast<long long>(bytes));
  if (bytes < 1000000) return Format("%.1f kB", double(bytes) / 1e3);
  return Format("%.2f MB", double(bytes) / 1e6);
}

// Seconds, with minutes or hours beside them when that is easier to read.
std::string Duration(double s) {
  if (s < 120) return Format("%.1f s", s);
  if (s < 7200) return Format("%.1f s (%.1f min)", s, s / 60);
  return Format("%.1f s (%.2f h)", s, s / 3600);
}

}  // namespace

std::string SuspectReason(const AcquisitionResult& r, const ValidationReport* v) {
  std::string s = r.suspect ? r.suspect_reason : std::string();
  if (v && v->suspect) s += (s.empty() ? "" : "; ") + v->suspect_reason;
  return s;
}

std::string SummaryLine(const AcquisitionResult& r) {
  std::string line =
      Format("%s: %lld pattern%s (%s), storage %s, relit error %s, engine %.2f s, capture %s, "
             "%s of the floodlit light missing",
             r.complete         ? "complete"
             : r.budget_reached ? "stopped at the pattern budget"
             : r.guard_stopped  ? "stopped by the guard"
                                : "stopped",
             static_cast<long long>(r.patterns), r.patterns == 1 ? "" : "s",
             AgainstBruteForce(r.patterns, r.brute_force_patterns).c_str(), Bytes(r.storage_bytes).c_str(),
             ErrorText(r.relit_error).c_str(), r.engine_s, Duration(r.capture_s).c_str(),
             Format("%.3f%%", 100 * r.missing_light).c_str());
  if (r.saturated > 0)
    line += Format(", %lld pixel value%s saturated at every exposure (each replaced by its estimate)",
                   static_cast<long long>(r.saturated), r.saturated == 1 ? "" : "s");
  return line;
}

}  // namespace sp::core
