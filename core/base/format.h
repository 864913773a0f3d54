#pragma once

#include <string>

namespace sp::core {

// printf into a std::string (for report tables and lines; at most 1023 characters).
std::string Format(const char* fmt, ...) __attribute__((format(printf, 1, 2)));
// A number as a person writes it (%g): 5000, 0.25, 1e+07.
std::string ShortNumber(double v);

}  // namespace sp::core
