#pragma once

#include <string>

#include "core/tensor/image.h"

namespace sp::core {

// A linear image read from a file, with its size.
struct ImageFile {
  int width = 0;
  int height = 0;
  Image pixels;  // width * height rows (row-major), 1 or 3 channels
};

// Reads an OpenEXR (.exr: R, G, B or Y channels, half or float, linear values) or PNG (.png:
// 8 or 16 bit, grey or RGB, alpha ignored; values v / max taken as linear projector drive levels
// in [0, 1]) file, chosen by extension. Throws std::runtime_error naming the file and the fault;
// NaN or Inf pixel values are refused.
// EXR: the data window gives the size; R, G, B are read if all present, else Y; other channels
// (A, ...) are ignored. PNG: samples are taken exactly as stored, whatever colour-space chunks
// (gAMA, sRGB, iCCP, cHRM) say: 8-bit v / 255, 16-bit v / 65535, palette entries / 255,
// sub-byte grey v / (2^depth - 1). A 16-bit PNG with a transparent or translucent pixel is
// refused, because libpng's simplified API would deliver it premultiplied by alpha.
ImageFile ReadImageFile(const std::string& path);

// Writes an image (1 or 3 channels) as float32 EXR, atomically (temporary file, then rename).
void WriteExr(const std::string& path, const ImageFile& image);

// Writes an image as 8-bit PNG, values clamped to [0, 1] and scaled by 255 (no gamma),
// atomically (temporary file, then rename).
void WritePng(const std::string& path, const ImageFile& image);

}  // namespace sp::core
