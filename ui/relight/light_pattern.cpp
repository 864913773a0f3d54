#include "ui/relight/light_pattern.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "ui/image/tone_map.h"

namespace sp::ui {

namespace {

core::Block Intersect(const core::Block& a, const core::Block& b) {
  const int x0 = std::max(a.x, b.x), y0 = std::max(a.y, b.y);
  const int x1 = std::min(a.x + a.w, b.x + b.w), y1 = std::min(a.y + a.h, b.y + b.h);
  if (x1 <= x0 || y1 <= y0) return core::Block{0, 0, 0, 0};
  return core::Block{x0, y0, x1 - x0, y1 - y0};
}

core::Block Union(const core::Block& a, const core::Block& b) {
  if (a.w <= 0 || a.h <= 0) return b;
  if (b.w <= 0 || b.h <= 0) return a;
  const int x0 = std::min(a.x, b.x), y0 = std::min(a.y, b.y);
  const int x1 = std::max(a.x + a.w, b.x + b.w), y1 = std::max(a.y + a.h, b.y + b.h);
  return core::Block{x0, y0, x1 - x0, y1 - y0};
}

}  // namespace

void Brush::Check() const {
  if (!(radius_px > 0) || !std::isfinite(radius_px))
    throw std::invalid_argument("brush radius_px must be > 0");
  if (!(hardness >= 0 && hardness <= 1))
    throw std::invalid_argument("brush hardness must be in [0, 1]");
  if (!(intensity >= 0 && intensity <= 1))
    throw std::invalid_argument("brush intensity must be in [0, 1]");
  if (!(opacity > 0 && opacity <= 1))
    throw std::invalid_argument("brush opacity must be in (0, 1]");
  for (double c : rgb)
    if (!(c >= 0 && c <= 1)) throw std::invalid_argument("brush rgb values must be in [0, 1]");
}

core::Image PatternDelta::Expand(int width, int height) const {
  core::Image full = core::Image::Zero(int64_t(width) * height, empty() ? 3 : delta.cols());
  for (int y = 0; y < block.h; ++y)
    full.middleRows(int64_t(block.y + y) * width + block.x, block.w) =
        delta.middleRows(int64_t(y) * block.w, block.w);
  return full;
}

PatternDelta MergeDeltas(const PatternDelta& a, const PatternDelta& b) {
  if (a.empty()) return b;
  if (b.empty()) return a;
  PatternDelta out;
  out.block = Union(a.block, b.block);
  out.delta = core::Image::Zero(out.block.size(), a.delta.cols());
  for (const PatternDelta* d : {&a, &b})
    for (int y = 0; y < d->block.h; ++y)
      out.delta.middleRows(
          int64_t(d->block.y - out.block.y + y) * out.block.w + (d->block.x - out.block.x),
          d->block.w) += d->delta.middleRows(int64_t(y) * d->block.w, d->block.w);
  return out;
}

LightPattern::LightPattern(int width, int height)
    : width_(width),
      height_(height),
      image_(core::Image::Zero(int64_t(width) * height, 3)),
      clip_{0, 0, width, height} {
  if (width < 1 || height < 1)
    throw std::invalid_argument("LightPattern: the size must be at least 1x1");
}

void LightPattern::SetBrush(const Brush& brush) {
  brush.Check();
  brush_ = brush;
}

void LightPattern::SetClip(const core::Block& region) {
  const core::Block c = Intersect(region, core::Block{0, 0, width_, height_});
  clip_ = c.w > 0 ? c : core::Block{0, 0, width_, height_};
}

void LightPattern::BeginStroke() {
  if (stroking_) EndStroke();
  stroking_ = true;
  have_last_ = false;
  stroke_start_ = image_;
  stroke_bounds_ = core::Block{0, 0, 0, 0};
}

void LightPattern::Grow(const core::Block& b) { stroke_bounds_ = Union(stroke_bounds_, b); }

PatternDelta LightPattern::Dab(double cx, double cy) {
  const bool own_stroke = !stroking_;
  if (own_stroke) BeginStroke();
  const double r = brush_.radius_px;
  const core::Block box = Intersect(
      core::Block{static_cast<int>(std::floor(cx - r)), static_cast<int>(std::floor(cy - r)),
                  static_cast<int>(std::ceil(2 * r)) + 2, static_cast<int>(std::ceil(2 * r)) + 2},
      clip_);
  PatternDelta d;
  if (box.w > 0) {
    d.block = box;
    d.delta = core::Image::Zero(box.size(), 3);
    const double inner = r * brush_.hardness;
    double target[3];
    for (int c = 0; c < 3; ++c) target[c] = brush_.eraser ? 0.0 : brush_.rgb[c] * brush_.intensity;
    for (int y = 0; y < box.h; ++y)
      for (int x = 0; x < box.w; ++x) {
        const double dx = box.x + x + 0.5 - cx, dy = box.y + y + 0.5 - cy;
        const double dist = std::sqrt(dx * dx + dy * dy);
        if (dist >= r) continue;
        const double cover = dist <= inner ? 1.0 : (r - dist) / (r - inner);
        const double w = brush_.opacity * cover;
        const int64_t ray = int64_t(box.y + y) * width_ + box.x + x;
        for (int c = 0; c < 3; ++c) {
          const double old = image_(ray, c);
          const double now = std::clamp(old + (target[c] - old) * w, 0.0, 1.0);
          image_(ray, c) = now;
          d.delta(int64_t(y) * box.w + x, c) = now - old;
        }
      }
    Grow(box);
  }
  have_last_ = true;
  last_x_ = cx;
  last_y_ = cy;
  if (own_stroke) EndStroke();
  return d;
}

PatternDelta LightPattern::StrokeTo(double x, double y) {
  if (!stroking_) BeginStroke();
  if (!have_last_) return Dab(x, y);
  const double step = std::max(0.5, brush_.radius_px / 4);
  const double len = std::hypot(x - last_x_, y - last_y_);
  const int n = std::max(1, static_cast<int>(std::ceil(len / step)));
  const double x0 = last_x_, y0 = last_y_;
  PatternDelta total;
  for (int k = 1; k <= n; ++k) {
    const double t = double(k) / n;
    total = MergeDeltas(total, Dab(x0 + (x - x0) * t, y0 + (y - y0) * t));
  }
  return total;
}

void LightPattern::EndStroke() {
  if (!stroking_) return;
  stroking_ = false;
  have_last_ = false;
  if (stroke_bounds_.w > 0)
    Record(stroke_bounds_, CropImage(stroke_start_, width_, stroke_bounds_));
  stroke_start_.resize(0, 0);
}

void LightPattern::Record(const core::Block& block, const core::Image& before) {
  Step s;
  s.block = block;
  s.before = before;
  s.after = CropImage(image_, width_, block);
  undo_.push_back(std::move(s));
  if (undo_.size() > kMaxUndo) undo_.erase(undo_.begin());
  redo_.clear();
}

PatternDelta LightPattern::Apply(const core::Block& block, const core::Image& values) {
  PatternDelta d;
  d.block = block;
  d.delta = values - CropImage(image_, width_, block);
  for (int y = 0; y < block.h; ++y)
    image_.middleRows(int64_t(block.y + y) * width_ + block.x, block.w) =
        values.middleRows(int64_t(y) * block.w, block.w);
  return d;
}

PatternDelta LightPattern::Assign(const core::Block& region, const core::Image& values) {
  if (stroking_) EndStroke();
  const core::Block r = Intersect(region, core::Block{0, 0, width_, height_});
  if (r.w <= 0 || values.rows() != region.size() || values.cols() != 3)
    throw std::invalid_argument(
        "LightPattern::Assign: values must be region.size() x 3 inside the image");
  // Values outside the image (a region partly outside) are dropped.
  core::Image inside(r.size(), 3);
  for (int y = 0; y < r.h; ++y)
    inside.middleRows(int64_t(y) * r.w, r.w) =
        values.middleRows(int64_t(r.y - region.y + y) * region.w + (r.x - region.x), r.w);
  inside = inside.cwiseMax(0.0).cwiseMin(1.0);
  const core::Image before = CropImage(image_, width_, r);
  PatternDelta d = Apply(r, inside);
  Record(r, before);
  return d;
}

PatternDelta LightPattern::Clear() {
  const core::Block all{0, 0, width_, height_};
  return Assign(all, core::Image::Zero(all.size(), 3));
}

void LightPattern::ClearHistory() {
  undo_.clear();
  redo_.clear();
}

PatternDelta LightPattern::Undo() {
  if (stroking_) EndStroke();
  if (undo_.empty()) return {};
  Step s = std::move(undo_.back());
  undo_.pop_back();
  PatternDelta d = Apply(s.block, s.before);
  redo_.push_back(std::move(s));
  return d;
}

PatternDelta LightPattern::Redo() {
  if (stroking_) EndStroke();
  if (redo_.empty()) return {};
  Step s = std::move(redo_.back());
  redo_.pop_back();
  PatternDelta d = Apply(s.block, s.after);
  undo_.push_back(std::move(s));
  return d;
}

}  // namespace sp::ui
