#include "ui/preview/preview_patterns.h"

#include <QCoreApplication>
#include <algorithm>
#include <cmath>

#include "core/calib/gray_code.h"
#include "core/engine/relit_error.h"

namespace sp::ui {

namespace {

constexpr double kPi = 3.14159265358979323846;

core::Image Checkerboard(int w, int h) {
  const int cell = std::max(1, std::min(w, h) / 8);
  core::Image p(int64_t(w) * h, 1);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) p(int64_t(y) * w + x, 0) = ((x / cell + y / cell) % 2) ? 1.0 : 0.0;
  return p;
}

// A Siemens star of 36 spokes over the middle (radius: 0.45 of the shorter side), its centre
// crossed by one-pixel lines, inside a one-pixel frame at the image's edge: the spokes' blur
// radius shows focus, the frame shows whether the whole image lands on the scene.
core::Image FocusTarget(int w, int h) {
  core::Image p = core::Image::Zero(int64_t(w) * h, 1);
  const double cx = 0.5 * (w - 1), cy = 0.5 * (h - 1);
  const double radius = 0.45 * std::min(w, h);
  const int spokes = 36;
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const double dx = x - cx, dy = y - cy;
      double v = 0;
      if (x == 0 || y == 0 || x == w - 1 || y == h - 1 || x == int(std::lround(cx)) ||
          y == int(std::lround(cy))) {
        v = 1;
      } else if (dx * dx + dy * dy <= radius * radius) {
        const double a = std::atan2(dy, dx) + kPi;  // 0 .. 2 pi
        v = (int(std::floor(a / (2 * kPi) * 2 * spokes)) % 2) ? 1.0 : 0.0;
      }
      p(int64_t(y) * w + x, 0) = v;
    }
  return p;
}

}  // namespace

std::vector<PreviewPatternKind> PreviewPatternKinds() {
  return {PreviewPatternKind::kFloodlit,     PreviewPatternKind::kBar,
          PreviewPatternKind::kBlocks,       PreviewPatternKind::kCheckerboard,
          PreviewPatternKind::kFocusTarget,  PreviewPatternKind::kGrayCode,
          PreviewPatternKind::kPainted};
}

QString PreviewPatternName(PreviewPatternKind kind) {
  const char* name = "Floodlit";
  switch (kind) {
    case PreviewPatternKind::kFloodlit:
      break;
    case PreviewPatternKind::kBar:
      name = QT_TRANSLATE_NOOP("PreviewPattern", "Vertical bar");
      break;
    case PreviewPatternKind::kBlocks:
      name = QT_TRANSLATE_NOOP("PreviewPattern", "Random blocks");
      break;
    case PreviewPatternKind::kCheckerboard:
      name = QT_TRANSLATE_NOOP("PreviewPattern", "Checkerboard");
      break;
    case PreviewPatternKind::kFocusTarget:
      name = QT_TRANSLATE_NOOP("PreviewPattern", "Focus target");
      break;
    case PreviewPatternKind::kGrayCode:
      name = QT_TRANSLATE_NOOP("PreviewPattern", "Gray-code stripes");
      break;
    case PreviewPatternKind::kPainted:
      name = QT_TRANSLATE_NOOP("PreviewPattern", "Painted (relighting view)");
      break;
  }
  return QCoreApplication::translate("PreviewPattern", name);
}

int GrayCodeBits(int width) { return core::GrayCode(std::max(1, width), 1, 1).bits_x(); }

core::Image PreviewPattern(const PreviewPatternChoice& choice, int width, int height,
                           const core::Image* painted, int painted_width, int painted_height) {
  const int64_t n = int64_t(width) * height;
  switch (choice.kind) {
    case PreviewPatternKind::kBar:
      return core::RelitTestPatterns(width, height)[1];
    case PreviewPatternKind::kBlocks:
      return core::RelitTestPatterns(width, height)[2];
    case PreviewPatternKind::kCheckerboard:
      return Checkerboard(width, height);
    case PreviewPatternKind::kFocusTarget:
      return FocusTarget(width, height);
    case PreviewPatternKind::kGrayCode: {
      const core::GrayCode code(width, height, 1);
      if (code.bits_x() == 0) break;  // one pixel wide: nothing to stripe
      const int bit = std::clamp(choice.gray_bit, 0, std::max(0, code.bits_x() - 1));
      return code.Pattern(2 * bit);
    }
    case PreviewPatternKind::kPainted:
      if (painted && painted_width > 0 && painted_height > 0 && painted_width <= width &&
          painted_height <= height &&
          painted->rows() == int64_t(painted_width) * painted_height && painted->cols() >= 1) {
        core::Image p = core::Image::Zero(n, painted->cols());
        for (int y = 0; y < painted_height; ++y)
          for (int x = 0; x < painted_width; ++x)
            p.row(int64_t(y) * width + x) = painted->row(int64_t(y) * painted_width + x);
        return p;
      }
      break;
    case PreviewPatternKind::kFloodlit:
      break;
  }
  return core::Image::Ones(n, 1);
}

}  // namespace sp::ui
