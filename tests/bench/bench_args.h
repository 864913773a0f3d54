#pragma once

// The "--key value" options of the benchmark programs.

#include <cstdio>
#include <functional>
#include <map>
#include <stdexcept>
#include <string>

namespace sp::bench {

using Setters = std::map<std::string, std::function<void(const std::string& value)>>;

// Applies each "--key value" pair of argv to its setter. False on an unknown key, a key without
// a value, or a value its setter refuses (by throwing).
inline bool ParseArgs(int argc, char** argv, const Setters& setters) {
  for (int i = 1; i < argc; i += 2) {
    if (i + 1 >= argc) return false;
    const auto it = setters.find(argv[i]);
    if (it == setters.end()) return false;
    try {
      it->second(argv[i + 1]);
    } catch (const std::exception&) {
      return false;
    }
  }
  return true;
}

// "WxH" into width and height; throws std::invalid_argument otherwise.
inline void ParseSize(const std::string& value, int& width, int& height) {
  if (std::sscanf(value.c_str(), "%dx%d", &width, &height) != 2 || width < 1 || height < 1)
    throw std::invalid_argument("size " + value);
}

}  // namespace sp::bench
