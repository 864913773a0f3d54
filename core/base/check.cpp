#include "core/base/check.h"

#include <stdexcept>

#include "core/base/format.h"

namespace sp::core {

namespace {

std::string Message(std::string_view field, std::string_view must, std::string_view value) {
  std::string s;
  s.reserve(field.size() + must.size() + value.size() + 16);
  s.append(field).append(" must be ").append(must).append(", not ");
  s.append(value.empty() ? std::string_view("''") : value);
  return s;
}

}  // namespace

std::string OptionMessage(std::string_view field, std::string_view must, double value) {
  return Message(field, must, ShortNumber(value));
}

std::string OptionMessage(std::string_view field, std::string_view must, int64_t value) {
  return Message(field, must, std::to_string(value));
}

std::string OptionMessage(std::string_view field, std::string_view must, const std::string& value) {
  return Message(field, must, value);
}

void CheckOption(bool ok, std::string_view field, std::string_view must, double value) {
  if (!ok) throw std::invalid_argument(OptionMessage(field, must, value));
}

void CheckOption(bool ok, std::string_view field, std::string_view must, int64_t value) {
  if (!ok) throw std::invalid_argument(OptionMessage(field, must, value));
}

void CheckOption(bool ok, std::string_view field, std::string_view must, const std::string& value) {
  if (!ok) throw std::invalid_argument(OptionMessage(field, must, value));
}

}  // namespace sp::core
