// Fuzzes ReadNpyTransport (core/io/npy.h). The first byte of the input chooses the ray image
// (width 1 + b % 4, height 1 + (b / 4) % 4, so n <= 16); the rest is the .npy file, written to
// a scratch file in memory. The documented refusal is std::runtime_error; anything else (a crash,
// a sanitizer report, another exception) is a finding.

#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <string_view>

#include "core/io/npy.h"
#include "tests/fuzz/fuzz_util.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size < 1) return 0;
  const int width = 1 + data[0] % 4, height = 1 + (data[0] / 4) % 4;
  const std::string path = sp::fuzz::ScratchDir("npy") + "/transport.npy";
  sp::fuzz::WriteBytes(path, std::string_view(reinterpret_cast<const char*>(data + 1), size - 1));
  try {
    const sp::core::DenseTransport t = sp::core::ReadNpyTransport(path, width, height);
    if (t.width != width || t.height != height || (t.channels() != 1 && t.channels() != 3))
      __builtin_trap();  // a transport that does not match what was asked for
  } catch (const std::runtime_error&) {
  }
  return 0;
}
