#pragma once

// Helpers shared by the fuzz targets: a scratch directory of this process in memory (/dev/shm),
// whole-file writes, and the split of one input into parts.

#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

namespace sp::fuzz {

// Separates the parts of an input that stands for several files (a calibration JSON and its
// maps, a session's manifest, journal and frames). In the dictionaries as "\n@@@@\n".
inline constexpr std::string_view kPartSeparator = "\n@@@@\n";

// A directory of this process, created on first use and removed at exit: /dev/shm/symphoto-
// fuzz-PID-NAME (or under TMPDIR when /dev/shm is missing), so that per-run files cost no disk.
inline const std::string& ScratchDir(const char* name) {
  // Never destroyed, so that the exit handler that removes it can still read it.
  static const std::string* const dir = [name] {
    std::filesystem::path base = "/dev/shm";
    if (!std::filesystem::is_directory(base)) {
      const char* tmp = std::getenv("TMPDIR");
      base = tmp ? tmp : "/tmp";
    }
    const std::filesystem::path d =
        base / ("symphoto-fuzz-" + std::to_string(long(::getpid())) + "-" + name);
    std::filesystem::create_directories(d);
    std::atexit([] {
      std::error_code ec;
      std::filesystem::remove_all(ScratchDir(""), ec);
    });
    return new std::string(d.string());
  }();
  return *dir;
}

// Writes `bytes` to `path`, replacing it; aborts if it cannot (the fuzzer's own fault).
inline void WriteBytes(const std::string& path, std::string_view bytes) {
  std::FILE* f = std::fopen(path.c_str(), "wb");
  if (!f || std::fwrite(bytes.data(), 1, bytes.size(), f) != bytes.size() || std::fclose(f) != 0) {
    std::perror(path.c_str());
    std::abort();
  }
}

// The input cut at each kPartSeparator, at most `max_parts` parts (the last takes the rest).
inline std::vector<std::string_view> SplitParts(const uint8_t* data, size_t size,
                                                size_t max_parts) {
  std::string_view rest(reinterpret_cast<const char*>(data), size);
  std::vector<std::string_view> parts;
  while (parts.size() + 1 < max_parts) {
    const size_t at = rest.find(kPartSeparator);
    if (at == std::string_view::npos) break;
    parts.push_back(rest.substr(0, at));
    rest.remove_prefix(at + kPartSeparator.size());
  }
  parts.push_back(rest);
  return parts;
}

}  // namespace sp::fuzz
