#pragma once

#include <QColor>

#include "core/tensor/hierarchical_tensor.h"

namespace sp::ui {

// The colours of the ui layer, in one place so every view agrees.

// A qualitative colour for the k-th curve of a chart (cycles after 8).
QColor SeriesColour(int k);
// The colour of a node kind in the hierarchy views (rank-1 blue, empty grey, pixel orange,
// subdivided near-white, unresolved rose).
QColor NodeKindColour(core::NodeKind kind);
// A perceptually ordered colour for t in [0, 1] (dark violet -> blue -> green -> yellow).
QColor SequentialColour(double t);
// The colour of hierarchy level `level` out of `levels` levels (0 = root, coarsest = darkest).
QColor LevelColour(int level, int levels);

// Window and view backgrounds.
inline QColor ViewBackground() { return QColor(0x23, 0x25, 0x29); }
inline QColor ViewText() { return QColor(0xdd, 0xdf, 0xe4); }
inline QColor Accent() { return QColor(0x3d, 0x8e, 0xe8); }
inline QColor SaturationColour() { return QColor(0xff, 0x30, 0x50); }

}  // namespace sp::ui
