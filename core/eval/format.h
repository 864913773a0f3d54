#pragma once

#include <string>

namespace sp::core {

// printf into a std::string (for report tables and lines; at most 1023 characters).
std::string Format(const char* fmt, ...) __attribute__((format(printf, 1, 2)));

}  // namespace sp::core
