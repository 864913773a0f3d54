#include "ui/image/tone_map.h"

#include <algorithm>
#include <cmath>
#include <vector>

namespace sp::ui {

namespace {

int ToByte(double v) { return std::clamp(static_cast<int>(std::lround(v * 255)), 0, 255); }

}  // namespace

core::Image CropImage(const core::Image& image, int width, const core::Block& crop) {
  core::Image out(crop.size(), image.cols());
  for (int y = 0; y < crop.h; ++y)
    out.middleRows(int64_t(y) * crop.w, crop.w) =
        image.middleRows(int64_t(crop.y + y) * width + crop.x, crop.w);
  return out;
}

QImage ToQImage(const core::Image& image, int width, int height, const ToneMapping& tm) {
  return ToQImage(image, width, height, tm, core::Block{0, 0, width, height});
}

namespace {

// The display byte of x = v * gain for one curve, tabulated over y = x / (1 + x) in [0, 1), so
// one table serves every exposure and white level (the table depends on the curve alone).
class ToneTable {
 public:
  static constexpr int kSize = 65536;
  const std::vector<uint8_t>& For(ToneCurve curve, bool srgb) {
    if (table_.empty() || curve != curve_ || srgb != srgb_) {
      curve_ = curve;
      srgb_ = srgb;
      ToneMapping tm;
      tm.white = 1;
      tm.exposure_stops = 0;
      tm.curve = curve;
      tm.srgb = srgb;
      table_.resize(kSize);
      for (int i = 0; i < kSize; ++i) {
        const double y = (i + 0.5) / kSize;
        table_[size_t(i)] = uint8_t(ToByte(tm.Map(y / (1 - y))));
      }
      table_[0] = uint8_t(ToByte(tm.Map(0)));
    }
    return table_;
  }

 private:
  ToneCurve curve_ = ToneCurve::kLinear;
  bool srgb_ = true;
  std::vector<uint8_t> table_;
};

inline int Lookup(const std::vector<uint8_t>& table, double v, double gain) {
  if (!(v > 0)) return table[0];
  const double x = v * gain;
  const double y = x / (1 + x);
  return table[size_t(std::min(ToneTable::kSize - 1, static_cast<int>(y * ToneTable::kSize)))];
}

}  // namespace

QImage ToQImage(const core::Image& image, int width, int height, const ToneMapping& tm,
                const core::Block& crop) {
  QImage out(crop.w, crop.h, QImage::Format_RGB32);
  if (image.rows() != int64_t(width) * height || image.cols() < 1) {
    out.fill(Qt::black);
    return out;
  }
  thread_local ToneTable tables;
  const std::vector<uint8_t>& table = tables.For(tm.curve, tm.srgb);
  const double gain = std::exp2(tm.exposure_stops) / (tm.white > 0 ? tm.white : 1);
  const bool rgb = image.cols() >= 3;
  for (int y = 0; y < crop.h; ++y) {
    auto* line = reinterpret_cast<QRgb*>(out.scanLine(y));
    for (int x = 0; x < crop.w; ++x) {
      const int64_t r = int64_t(crop.y + y) * width + crop.x + x;
      if (rgb) {
        line[x] = qRgb(Lookup(table, image(r, 0), gain), Lookup(table, image(r, 1), gain),
                       Lookup(table, image(r, 2), gain));
      } else {
        const int g = Lookup(table, image(r, 0), gain);
        line[x] = qRgb(g, g, g);
      }
    }
  }
  return out;
}

QImage SignedToQImage(const core::Image& image, int width, int height, double scale) {
  return SignedToQImage(image, width, height, scale, core::Block{0, 0, width, height});
}

QImage SignedToQImage(const core::Image& image, int width, int height, double scale,
                      const core::Block& crop) {
  QImage out(crop.w, crop.h, QImage::Format_RGB32);
  if (image.rows() != int64_t(width) * height || image.cols() < 1 || !(scale > 0)) {
    out.fill(Qt::white);
    return out;
  }
  for (int y = 0; y < crop.h; ++y) {
    auto* line = reinterpret_cast<QRgb*>(out.scanLine(y));
    for (int x = 0; x < crop.w; ++x) {
      const int64_t r = int64_t(crop.y + y) * width + crop.x + x;
      const double v = image.row(r).mean() / scale;
      const double t = std::clamp(std::isfinite(v) ? v : 0.0, -1.0, 1.0);
      // White at zero, towards (0.13, 0.40, 0.80) below and (0.80, 0.15, 0.15) above.
      const double a = std::abs(t);
      const double r0 = t < 0 ? 0.13 : 0.80, g0 = t < 0 ? 0.40 : 0.15, b0 = t < 0 ? 0.80 : 0.15;
      line[x] = qRgb(ToByte(1 - a * (1 - r0)), ToByte(1 - a * (1 - g0)), ToByte(1 - a * (1 - b0)));
    }
  }
  return out;
}

}  // namespace sp::ui
