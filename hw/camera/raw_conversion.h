#pragma once

#include <cstddef>

#include "hw/camera/frame.h"
#include "hw/camera/pixel_format.h"

namespace sp::hw {

// A raw image buffer as a device delivers it (not owned).
struct RawImage {
  const void* data = nullptr;
  size_t size = 0;  // bytes available at data
  int width = 0;    // pixels
  int height = 0;   // pixels
  PixelFormat format = PixelFormat::kUnknown;
  size_t row_bytes = 0;  // bytes from one row to the next; 0: rows without padding
};

// Converts a raw buffer to a linear frame (see Frame): values raw / (2^bits - 1), clipped to 1
// for 16-bit containers holding stray high bits; `saturated` counts samples at or above full
// scale. BGR8 is reordered to R, G, B. A Bayer mosaic is demosaiced bilinearly (Demosaic) when
// `demosaic` is true, else kept as a 1-channel frame with its `cfa`. Multi-byte samples are
// little-endian (GenICam's default). Only the image fields are set; exposure, gain, sequence
// and time are the caller's. Throws std::invalid_argument for an unknown format, a size of 0,
// or a buffer too small for the image. Pure; callable from any thread.
Frame ConvertRaw(const RawImage& raw, bool demosaic);

}  // namespace sp::hw
