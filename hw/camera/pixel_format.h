#pragma once

#include <cstddef>
#include <string>
#include <vector>

namespace sp::hw {

// The colour filter array of a raw Bayer mosaic, named by its top-left 2 x 2 cell, row by row
// (GenICam's convention: BayerRG8 is R G / G B).
enum class Cfa { kNone, kRGGB, kGRBG, kGBRG, kBGGR };

// "RGGB", ..., or "none".
std::string CfaName(Cfa cfa);

// The colour (0 = R, 1 = G, 2 = B) that mosaic sample (x, y) records; -1 for Cfa::kNone.
inline int CfaChannel(Cfa cfa, int x, int y) {
  switch (cfa) {
    case Cfa::kRGGB:
      return (y & 1) + (x & 1);
    case Cfa::kGRBG:
      return (y & 1) + ((x + 1) & 1);
    case Cfa::kGBRG:
      return ((y + 1) & 1) + (x & 1);
    case Cfa::kBGGR:
      return ((y + 1) & 1) + ((x + 1) & 1);
    case Cfa::kNone:
      break;
  }
  return -1;
}

// The raw pixel formats hw converts to linear frames, by their GenICam (PFNC) names. Mono10,
// Mono12, Mono14, Mono16 and the Bayer and RGB formats of more than 8 bits are stored unpacked,
// one little-endian 16-bit word per sample; Mono12Packed is GigE Vision's 3-bytes-per-2-pixels
// packing, Mono12p the PFNC one (least significant bits first).
enum class PixelFormat {
  kUnknown,
  kMono8,
  kMono10,
  kMono12,
  kMono12Packed,
  kMono12p,
  kMono14,
  kMono16,
  kBayerRG8,
  kBayerGR8,
  kBayerGB8,
  kBayerBG8,
  kBayerRG10,
  kBayerGR10,
  kBayerGB10,
  kBayerBG10,
  kBayerRG12,
  kBayerGR12,
  kBayerGB12,
  kBayerBG12,
  kBayerRG16,
  kBayerGR16,
  kBayerGB16,
  kBayerBG16,
  kRGB8,
  kBGR8,
  kRGB12,
  kRGB16,
};

// The GenICam name ("Mono12", "BayerRG8"); "unknown" for kUnknown.
std::string PixelFormatName(PixelFormat format);
// The format of a GenICam name, or kUnknown when hw does not convert it.
PixelFormat ParsePixelFormat(const std::string& name);
// Every format hw converts (kUnknown excluded).
std::vector<PixelFormat> SupportedPixelFormats();
// Names of the supported formats, comma-separated, for messages.
std::string SupportedPixelFormatNames();

// Significant bits of one sample (8 for Mono8, 12 for Mono12 and Mono12Packed); 0 for kUnknown.
int PixelFormatBits(PixelFormat format);
// Samples per pixel in the raw buffer: 3 for RGB and BGR, else 1.
int PixelFormatSamples(PixelFormat format);
// The colour filter of a Bayer format, kNone for the others.
Cfa PixelFormatCfa(PixelFormat format);
// Colour channels of the image the format describes: 1 for mono, 3 for Bayer and RGB.
int PixelFormatColourChannels(PixelFormat format);
// Bytes of one row of `width` pixels without padding.
size_t PixelFormatRowBytes(PixelFormat format, int width);

}  // namespace sp::hw
