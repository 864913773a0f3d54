#include "core/base/format.h"

#include <cstdarg>
#include <cstdio>

namespace sp::core {

std::string Format(const char* fmt, ...) {
  char buf[1024];
  va_list args;
  va_start(args, fmt);
  std::vsnprintf(buf, sizeof buf, fmt, args);
  va_end(args);
  return buf;
}

std::string ShortNumber(double v) { return Format("%g", v); }

}  // namespace sp::core
