#include "hw/camera/raw_conversion.h"

#include <cstdint>
#include <cstring>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <stdexcept>
#include <string>

#include "hw/camera/demosaic.h"

namespace sp::hw {

namespace {

// Unpacks 12-bit packed rows (two pixels in three bytes) into 16-bit samples.
void Unpack12(const uint8_t* row, int width, bool gige, uint16_t* out) {
  for (int x = 0; x < width; x += 2) {
    const uint8_t b0 = row[0], b1 = row[1], b2 = (x + 1 < width) ? row[2] : 0;
    if (gige) {  // Mono12Packed: high 8 bits of each pixel in b0 / b2, low nibbles in b1
      out[x] = uint16_t((b0 << 4) | (b1 & 0x0F));
      if (x + 1 < width) out[x + 1] = uint16_t((b2 << 4) | (b1 >> 4));
    } else {  // Mono12p: a little-endian bit stream
      out[x] = uint16_t(b0 | ((b1 & 0x0F) << 8));
      if (x + 1 < width) out[x + 1] = uint16_t((b1 >> 4) | (b2 << 4));
    }
    row += 3;
  }
}

}  // namespace

Frame ConvertRaw(const RawImage& raw, bool demosaic) {
  const std::string name = PixelFormatName(raw.format);
  if (raw.format == PixelFormat::kUnknown)
    throw std::invalid_argument("cannot convert a frame of unknown pixel format; supported: " +
                                SupportedPixelFormatNames());
  if (raw.width <= 0 || raw.height <= 0)
    throw std::invalid_argument("cannot convert a " + std::to_string(raw.width) + " x " +
                                std::to_string(raw.height) + " frame");
  const size_t min_row = PixelFormatRowBytes(raw.format, raw.width);
  const size_t stride = raw.row_bytes ? raw.row_bytes : min_row;
  if (stride < min_row)
    throw std::invalid_argument(name + " row stride of " + std::to_string(stride) +
                                " bytes is below the " + std::to_string(min_row) +
                                " bytes a row of " + std::to_string(raw.width) + " pixels needs");
  const size_t needed = stride * size_t(raw.height - 1) + min_row;
  if (!raw.data || raw.size < needed)
    throw std::invalid_argument(name + " frame of " + std::to_string(raw.width) + " x " +
                                std::to_string(raw.height) + " needs " + std::to_string(needed) +
                                " bytes, the buffer has " + std::to_string(raw.size));

  const int bits = PixelFormatBits(raw.format);
  const int samples = PixelFormatSamples(raw.format);
  const int full = (1 << bits) - 1;
  Frame f;
  f.width = raw.width;
  f.height = raw.height;
  f.channels = samples;
  f.format = raw.format;
  f.bits = bits;
  f.cfa = PixelFormatCfa(raw.format);
  f.pixels.resize(size_t(raw.width) * size_t(raw.height) * size_t(samples));

  const int cols = raw.width * samples;
  cv::Mat src;
  std::vector<uint16_t> unpacked;
  const auto* bytes = static_cast<const uint8_t*>(raw.data);
  if (raw.format == PixelFormat::kMono12Packed || raw.format == PixelFormat::kMono12p) {
    unpacked.resize(size_t(raw.width) * size_t(raw.height));
    for (int y = 0; y < raw.height; ++y)
      Unpack12(bytes + size_t(y) * stride, raw.width, raw.format == PixelFormat::kMono12Packed,
               unpacked.data() + size_t(y) * size_t(raw.width));
    src = cv::Mat(raw.height, cols, CV_16U, unpacked.data());
  } else {
    // OpenCV only reads through the header; the const_cast never leads to a write.
    src = cv::Mat(raw.height, cols, bits > 8 ? CV_16U : CV_8U, const_cast<uint8_t*>(bytes), stride);
  }
  f.saturated = cv::countNonZero(src >= full);
  cv::Mat dst(raw.height, cols, CV_32F, f.pixels.data());
  src.convertTo(dst, CV_32F, 1.0 / full);
  if (bits != 8 && bits != 16) cv::min(dst, 1.0, dst);  // stray bits above the format's range
  if (raw.format == PixelFormat::kBGR8) {
    cv::Mat rgb(raw.height, raw.width, CV_32FC3, f.pixels.data());
    cv::cvtColor(rgb, rgb, cv::COLOR_BGR2RGB);
  }
  if (demosaic && f.cfa != Cfa::kNone) {
    const int64_t saturated = f.saturated;
    f = Demosaic(f);
    f.saturated = saturated;
  }
  return f;
}

}  // namespace sp::hw
