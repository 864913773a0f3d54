#include "ui/image/palette.h"

#include <algorithm>
#include <cmath>

namespace sp::ui {

QColor SeriesColour(int k) {
  static const QColor kColours[] = {QColor(0x3d, 0x8e, 0xe8), QColor(0xf0, 0x8a, 0x24),
                                    QColor(0x2f, 0xa8, 0x6b), QColor(0xd9, 0x4a, 0x4a),
                                    QColor(0x8e, 0x6b, 0xc9), QColor(0x20, 0xa9, 0xb5),
                                    QColor(0xc7, 0x9b, 0x1f), QColor(0x7a, 0x7f, 0x88)};
  return kColours[((k % 8) + 8) % 8];
}

QColor NodeKindColour(core::NodeKind kind) {
  switch (kind) {
    case core::NodeKind::kRank1:
      return QColor(0x3d, 0x7e, 0xc9);
    case core::NodeKind::kEmpty:
      return QColor(0xa4, 0xa8, 0xb0);
    case core::NodeKind::kPixel:
      return QColor(0xf0, 0x8a, 0x24);
    case core::NodeKind::kSubdivided:
      return QColor(0xee, 0xef, 0xf2);
    case core::NodeKind::kUnresolved:
      // Rose: outside the level ramp (violet to yellow), so a running acquisition's unresolved
      // blocks never pass for leaves of the deepest level.
      return QColor(0xd9, 0x4f, 0x8c);
  }
  return Qt::black;
}

QColor SequentialColour(double t) {
  // Anchors of a violet-blue-green-yellow ramp of increasing lightness.
  static const double kAnchors[][3] = {{0.267, 0.005, 0.329},
                                       {0.231, 0.322, 0.545},
                                       {0.129, 0.569, 0.549},
                                       {0.369, 0.788, 0.384},
                                       {0.992, 0.906, 0.145}};
  t = std::clamp(std::isfinite(t) ? t : 0.0, 0.0, 1.0) * 4;
  const int i = std::min(3, static_cast<int>(t));
  const double f = t - i;
  double rgb[3];
  for (int c = 0; c < 3; ++c) rgb[c] = kAnchors[i][c] * (1 - f) + kAnchors[i + 1][c] * f;
  return QColor::fromRgbF(float(rgb[0]), float(rgb[1]), float(rgb[2]));
}

QColor LevelColour(int level, int levels) {
  return SequentialColour(levels <= 1 ? 0.5 : double(level) / double(levels - 1));
}

}  // namespace sp::ui
