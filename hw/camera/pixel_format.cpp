#include "hw/camera/pixel_format.h"

#include <array>

namespace sp::hw {

namespace {

struct FormatInfo {
  PixelFormat format;
  const char* name;
  int bits;
  int samples;
  Cfa cfa;
};

constexpr std::array<FormatInfo, 27> kFormats{{
    {PixelFormat::kMono8, "Mono8", 8, 1, Cfa::kNone},
    {PixelFormat::kMono10, "Mono10", 10, 1, Cfa::kNone},
    {PixelFormat::kMono12, "Mono12", 12, 1, Cfa::kNone},
    {PixelFormat::kMono12Packed, "Mono12Packed", 12, 1, Cfa::kNone},
    {PixelFormat::kMono12p, "Mono12p", 12, 1, Cfa::kNone},
    {PixelFormat::kMono14, "Mono14", 14, 1, Cfa::kNone},
    {PixelFormat::kMono16, "Mono16", 16, 1, Cfa::kNone},
    {PixelFormat::kBayerRG8, "BayerRG8", 8, 1, Cfa::kRGGB},
    {PixelFormat::kBayerGR8, "BayerGR8", 8, 1, Cfa::kGRBG},
    {PixelFormat::kBayerGB8, "BayerGB8", 8, 1, Cfa::kGBRG},
    {PixelFormat::kBayerBG8, "BayerBG8", 8, 1, Cfa::kBGGR},
    {PixelFormat::kBayerRG10, "BayerRG10", 10, 1, Cfa::kRGGB},
    {PixelFormat::kBayerGR10, "BayerGR10", 10, 1, Cfa::kGRBG},
    {PixelFormat::kBayerGB10, "BayerGB10", 10, 1, Cfa::kGBRG},
    {PixelFormat::kBayerBG10, "BayerBG10", 10, 1, Cfa::kBGGR},
    {PixelFormat::kBayerRG12, "BayerRG12", 12, 1, Cfa::kRGGB},
    {PixelFormat::kBayerGR12, "BayerGR12", 12, 1, Cfa::kGRBG},
    {PixelFormat::kBayerGB12, "BayerGB12", 12, 1, Cfa::kGBRG},
    {PixelFormat::kBayerBG12, "BayerBG12", 12, 1, Cfa::kBGGR},
    {PixelFormat::kBayerRG16, "BayerRG16", 16, 1, Cfa::kRGGB},
    {PixelFormat::kBayerGR16, "BayerGR16", 16, 1, Cfa::kGRBG},
    {PixelFormat::kBayerGB16, "BayerGB16", 16, 1, Cfa::kGBRG},
    {PixelFormat::kBayerBG16, "BayerBG16", 16, 1, Cfa::kBGGR},
    {PixelFormat::kRGB8, "RGB8", 8, 3, Cfa::kNone},
    {PixelFormat::kBGR8, "BGR8", 8, 3, Cfa::kNone},
    {PixelFormat::kRGB12, "RGB12", 12, 3, Cfa::kNone},
    {PixelFormat::kRGB16, "RGB16", 16, 3, Cfa::kNone},
}};

const FormatInfo* Find(PixelFormat format) {
  for (const FormatInfo& f : kFormats)
    if (f.format == format) return &f;
  return nullptr;
}

}  // namespace

std::string CfaName(Cfa cfa) {
  switch (cfa) {
    case Cfa::kRGGB:
      return "RGGB";
    case Cfa::kGRBG:
      return "GRBG";
    case Cfa::kGBRG:
      return "GBRG";
    case Cfa::kBGGR:
      return "BGGR";
    case Cfa::kNone:
      break;
  }
  return "none";
}

std::string PixelFormatName(PixelFormat format) {
  const FormatInfo* f = Find(format);
  return f ? f->name : "unknown";
}

PixelFormat ParsePixelFormat(const std::string& name) {
  for (const FormatInfo& f : kFormats)
    if (name == f.name) return f.format;
  return PixelFormat::kUnknown;
}

std::vector<PixelFormat> SupportedPixelFormats() {
  std::vector<PixelFormat> out;
  for (const FormatInfo& f : kFormats) out.push_back(f.format);
  return out;
}

std::string SupportedPixelFormatNames() {
  std::string out;
  for (const FormatInfo& f : kFormats) out += (out.empty() ? "" : ", ") + std::string(f.name);
  return out;
}

int PixelFormatBits(PixelFormat format) {
  const FormatInfo* f = Find(format);
  return f ? f->bits : 0;
}

int PixelFormatSamples(PixelFormat format) {
  const FormatInfo* f = Find(format);
  return f ? f->samples : 1;
}

Cfa PixelFormatCfa(PixelFormat format) {
  const FormatInfo* f = Find(format);
  return f ? f->cfa : Cfa::kNone;
}

int PixelFormatColourChannels(PixelFormat format) {
  const FormatInfo* f = Find(format);
  if (!f) return 1;
  return (f->samples == 3 || f->cfa != Cfa::kNone) ? 3 : 1;
}

size_t PixelFormatRowBytes(PixelFormat format, int width) {
  const FormatInfo* f = Find(format);
  if (!f || width <= 0) return 0;
  const size_t w = size_t(width);
  if (format == PixelFormat::kMono12Packed || format == PixelFormat::kMono12p)
    return (w * 3 + 1) / 2;  // 12 bits per pixel, the last byte of an odd width half used
  const size_t bytes = f->bits > 8 ? 2 : 1;
  return w * size_t(f->samples) * bytes;
}

}  // namespace sp::hw
