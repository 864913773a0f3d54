#include "core/source/source_spec_json.h"

#include <cmath>
#include <cstdint>
#include <limits>

namespace sp::core {

void WriteSourceJson(const SourceSpec& s, nlohmann::json& o) {
  o["source"] = s.kind == SourceKind::kNpy ? "npy" : "scene";
  o["scene"] = s.scene;
  o["npy"] = s.npy_path;
  o["width"] = s.width;
  o["height"] = s.height;
  o["channels"] = s.channels;
  o["seed"] = static_cast<int64_t>(s.seed);
  o["npy_noise"] = s.npy_noise_relative;
  o["npy_noise_sigma"] = s.npy_noise_sigma;
  o["npy_symmetrize"] = s.npy_symmetrize;
  o["symmetry_tolerance"] = s.symmetry_tolerance;
  o["calibration"] = s.calibration;
  o["rig_seed"] = static_cast<int64_t>(s.rig_seed);
}

SourceSpec ReadSourceJson(const nlohmann::json& o, const std::function<void(const std::string&)>& fail) {
  auto has = [&o](const char* key) { return o.is_object() && o.contains(key); };
  auto text = [&](const char* key, const std::string& fallback) {
    if (!has(key)) return fallback;
    if (!o[key].is_string()) fail(std::string("has a \"") + key + "\" that is not a text");
    return o[key].get<std::string>();
  };
  // A whole number, as an integer or as a double with an integral value, within [lo, hi].
  auto whole = [&](const char* key, int64_t fallback, double lo, double hi, const std::string& what) {
    if (!has(key)) return fallback;
    const nlohmann::json& v = o[key];
    if (v.is_number_integer()) {
      if (v.is_number_unsigned() && v.get<uint64_t>() > uint64_t(std::numeric_limits<int64_t>::max()))
        fail(std::string("has a \"") + key + "\" that is not " + what);
      const int64_t n = v.get<int64_t>();
      if (double(n) < lo || double(n) > hi) fail(std::string("has a \"") + key + "\" that is not " + what);
      return n;
    }
    // Below 2^63 in magnitude, so that the conversion is defined.
    if (!v.is_number_float() || !std::isfinite(v.get<double>()) || v.get<double>() != std::floor(v.get<double>()) ||
        v.get<double>() < lo || v.get<double>() > hi || std::fabs(v.get<double>()) >= 9.2e18)
      fail(std::string("has a \"") + key + "\" that is not " + what);
    return int64_t(v.get<double>());
  };
  auto number = [&](const char* key, double fallback) {
    if (!has(key)) return fallback;
    const nlohmann::json& v = o[key];
    if (!v.is_number() || !std::isfinite(v.get<double>()) || v.get<double>() < 0)
      fail(std::string("has a \"") + key + "\" that is not a finite number >= 0");
    return v.get<double>();
  };
  auto flag = [&](const char* key, bool fallback) {
    if (!has(key)) return fallback;
    if (!o[key].is_boolean()) fail(std::string("has a \"") + key + "\" that is not true or false");
    return o[key].get<bool>();
  };
  constexpr double kInt = double(std::numeric_limits<int>::max());
  SourceSpec s;
  s.kind = text("source", "scene") == "npy" ? SourceKind::kNpy : SourceKind::kScene;
  s.scene = text("scene", "");
  s.npy_path = text("npy", "");
  s.width = int(whole("width", 0, 0, kInt, "a whole number >= 0"));
  s.height = int(whole("height", 0, 0, kInt, "a whole number >= 0"));
  s.channels = int(whole("channels", 3, 0, kInt, "a whole number >= 0"));
  // The seed is written signed: one >= 2^63 reads back negative and is the same seed.
  s.seed = uint64_t(whole("seed", 1, -9223372036854775808.0, 9223372036854775807.0, "a whole number"));
  s.npy_noise_relative = number("npy_noise", s.npy_noise_relative);
  s.npy_noise_sigma = number("npy_noise_sigma", s.npy_noise_sigma);
  s.npy_symmetrize = flag("npy_symmetrize", s.npy_symmetrize);
  s.symmetry_tolerance = number("symmetry_tolerance", s.symmetry_tolerance);
  s.calibration = text("calibration", "");
  s.rig_seed = uint64_t(whole("rig_seed", 1, -9223372036854775808.0, 9223372036854775807.0, "a whole number"));
  return s;
}

}  // namespace sp::core
