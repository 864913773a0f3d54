#pragma once

#include <cstdint>
#include <string>
#include <string_view>

namespace sp::core {

// The one message of a refused option: "<field> must be <must>, not <value>", e.g.
//   OptionMessage("tolerance", "a finite value >= 0", -1.0)
//     == "tolerance must be a finite value >= 0, not -1"
// `field` is the option's C++ field name (a nested one with its path: "noise.max_points").
// A double is written as ShortNumber writes it (0.25, 1e+07, nan, inf), an integer as an
// integer, a text as it is (an empty one as '').
std::string OptionMessage(std::string_view field, std::string_view must, double value);
std::string OptionMessage(std::string_view field, std::string_view must, int64_t value);
std::string OptionMessage(std::string_view field, std::string_view must, const std::string& value);
inline std::string OptionMessage(std::string_view field, std::string_view must, int value) {
  return OptionMessage(field, must, int64_t{value});
}

// Throws std::invalid_argument(OptionMessage(field, must, value)) unless `ok`, e.g.
//   CheckOption(max_levels >= -1, "max_levels", "-1 (no limit) or >= 0", max_levels);
void CheckOption(bool ok, std::string_view field, std::string_view must, double value);
void CheckOption(bool ok, std::string_view field, std::string_view must, int64_t value);
void CheckOption(bool ok, std::string_view field, std::string_view must, const std::string& value);
inline void CheckOption(bool ok, std::string_view field, std::string_view must, int value) {
  CheckOption(ok, field, must, int64_t{value});
}

}  // namespace sp::core
