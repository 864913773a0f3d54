#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "core/sensor/camera_model.h"
#include "hw/camera/pixel_format.h"

namespace sp::hw {

// One camera image as linear floating-point values: 0 is a raw value of 0 and 1 is the pixel
// format's full scale (2^bits - 1), so value * (2^bits - 1) gives back the raw value exactly.
// No black level is removed and no gamma is applied. The frame owns its memory and may be
// moved between threads.
//
//   Frame f = camera.Snap(1000);
//   float g = f.at(x, y, 1);          // green of pixel (x, y) of an RGB frame
//   int dn = f.raw(x, y);             // the sensor's value
struct Frame {
  int width = 0;
  int height = 0;
  int channels = 0;           // 1 (mono or raw mosaic) or 3 (R, G, B)
  std::vector<float> pixels;  // width * height * channels, row-major, channels interleaved
  PixelFormat format =
      PixelFormat::kUnknown;  // the device's pixel format the frame was converted from
  int bits = 0;               // significant bits of the raw values; full scale = 2^bits - 1
  Cfa cfa = Cfa::kNone;       // colour filter of a raw mosaic (channels == 1), else kNone
  double exposure_us = 0;     // exposure the device reported for this frame, microseconds
  double gain = 0;            // gain the device reported, in the device's units
  uint64_t sequence = 0;      // frame counter of the device (or of the backend, if it has none)
  int64_t saturated = 0;      // raw samples at full scale (clipped), over all channels
  double received_s = 0;      // steady-clock time the frame was received, seconds

  bool empty() const { return pixels.empty(); }
  size_t index(int x, int y, int c = 0) const {
    return (size_t(y) * size_t(width) + size_t(x)) * size_t(channels) + size_t(c);
  }
  float at(int x, int y, int c = 0) const { return pixels[index(x, y, c)]; }
  // Full scale of the raw values: 2^bits - 1.
  int full_scale() const { return bits > 0 ? (1 << bits) - 1 : 0; }
  // The raw value of a sample, recovered from its linear value.
  int raw(int x, int y, int c = 0) const;
};

// The frame's raw values as core's sensor frame (pixels x channels, DN), exposed for the
// frame's reported exposure, or `exposure_us` when it reports none.
core::Frame ToSensorFrame(const Frame& frame, double exposure_us);

}  // namespace sp::hw
