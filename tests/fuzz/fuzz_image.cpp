// Fuzzes ReadImageFile (core/io/image_file.h). The first byte of the input chooses the format
// (even: PNG, odd: OpenEXR); the rest is the file, written to a scratch file in memory with that
// extension. The documented refusal is std::runtime_error; anything else is a finding, and so
// is an image that does not hold width * height finite pixels of 1 or 3 channels.

#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <string_view>

#include "core/io/image_file.h"
#include "tests/fuzz/fuzz_util.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size < 1) return 0;
  const bool exr = data[0] & 1;
  const std::string path = sp::fuzz::ScratchDir("image") + (exr ? "/image.exr" : "/image.png");
  sp::fuzz::WriteBytes(path, std::string_view(reinterpret_cast<const char*>(data + 1), size - 1));
  try {
    const sp::core::ImageFile image = sp::core::ReadImageFile(path);
    if (image.width < 1 || image.height < 1 ||
        image.pixels.rows() != int64_t(image.width) * image.height ||
        (image.pixels.cols() != 1 && image.pixels.cols() != 3) || !image.pixels.allFinite())
      __builtin_trap();
  } catch (const std::runtime_error&) {
  }
  return 0;
}
