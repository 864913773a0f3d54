#include "ui/relight/relight_renderer.h"

#include <chrono>
#include <utility>

#include "ui/image/tone_map.h"

namespace sp::ui {

RelightRenderer::RelightRenderer(FrameCallback on_frame)
    : on_frame_(std::move(on_frame)), thread_([this] { Loop(); }) {}

RelightRenderer::~RelightRenderer() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stop_ = true;
  }
  wake_.notify_all();
  thread_.join();
}

uint64_t RelightRenderer::SetTensor(std::shared_ptr<const core::HierarchicalTensor> tensor,
                                    const core::Image& pattern) {
  std::lock_guard<std::mutex> lock(mutex_);
  have_tensor_ = true;
  next_tensor_ = std::move(tensor);
  have_pattern_ = true;
  next_pattern_ = pattern;
  deltas_.clear();
  queued_generation_ = ++latest_;
  wake_.notify_all();
  return queued_generation_;
}

uint64_t RelightRenderer::SubmitDelta(PatternDelta delta) {
  std::lock_guard<std::mutex> lock(mutex_);
  if (!delta.empty()) deltas_.push_back(std::move(delta));
  queued_generation_ = ++latest_;
  wake_.notify_all();
  return queued_generation_;
}

uint64_t RelightRenderer::SubmitPattern(const core::Image& pattern) {
  std::lock_guard<std::mutex> lock(mutex_);
  have_pattern_ = true;
  next_pattern_ = pattern;
  deltas_.clear();  // superseded by the full pattern
  queued_generation_ = ++latest_;
  wake_.notify_all();
  return queued_generation_;
}

uint64_t RelightRenderer::SetDual(bool dual) {
  std::lock_guard<std::mutex> lock(mutex_);
  dual_ = dual;
  dual_changed_ = true;
  queued_generation_ = ++latest_;
  wake_.notify_all();
  return queued_generation_;
}

void RelightRenderer::WaitIdle() {
  std::unique_lock<std::mutex> lock(mutex_);
  idle_.wait(lock, [this] { return done_generation_ >= latest_; });
}

void RelightRenderer::Loop() {
  using Clock = std::chrono::steady_clock;
  for (;;) {
    bool new_tensor = false, full = false, dual = false;
    std::shared_ptr<const core::HierarchicalTensor> tensor;
    core::Image pattern;
    std::vector<PatternDelta> deltas;
    uint64_t generation = 0;
    {
      std::unique_lock<std::mutex> lock(mutex_);
      wake_.wait(lock, [this] { return stop_ || queued_generation_ > done_generation_; });
      if (stop_) return;
      if (have_tensor_) {
        new_tensor = true;
        tensor = std::move(next_tensor_);
        have_tensor_ = false;
      }
      if (have_pattern_) {
        full = true;
        pattern = std::move(next_pattern_);
        have_pattern_ = false;
      }
      full = full || dual_changed_;
      dual_changed_ = false;
      dual = dual_;
      deltas.swap(deltas_);
      generation = queued_generation_;
    }
    const auto t0 = Clock::now();
    if (new_tensor) {
      tensor_ = std::move(tensor);
      white_ = 1;
      if (tensor_) white_ = WhiteReference(tensor_->Render(core::Image::Ones(tensor_->rays(), 1)));
    }
    if (pattern.size() > 0) pattern_ = std::move(pattern);
    RelitFrame frame;
    frame.generation = generation;
    frame.merged = int(deltas.size()) + (full ? 1 : 0);
    frame.dual = dual;
    if (tensor_ && pattern_.rows() == tensor_->rays()) {
      const int w = tensor_->width();
      // Deltas apply to the worker's copy of the pattern (a full render needs it).
      PatternDelta merged;
      for (PatternDelta& d : deltas) {
        for (int y = 0; y < d.block.h; ++y)
          pattern_.middleRows(int64_t(d.block.y + y) * w + d.block.x, d.block.w) +=
              d.delta.middleRows(int64_t(y) * d.block.w, d.block.w);
        merged = MergeDeltas(merged, d);
      }
      if (full || out_.rows() != tensor_->rays()) {
        out_ = dual ? tensor_->RenderTranspose(pattern_) : tensor_->Render(pattern_);
      } else if (!merged.empty()) {
        if (scratch_.rows() != tensor_->rays() || scratch_.cols() != merged.delta.cols())
          scratch_ = core::Image::Zero(tensor_->rays(), merged.delta.cols());
        const core::Block& b = merged.block;
        for (int y = 0; y < b.h; ++y)
          scratch_.middleRows(int64_t(b.y + y) * w + b.x, b.w) =
              merged.delta.middleRows(int64_t(y) * b.w, b.w);
        if (dual)
          out_ += tensor_->RenderTranspose(scratch_);
        else
          tensor_->RenderDelta(scratch_, b, out_);
        for (int y = 0; y < b.h; ++y)
          scratch_.middleRows(int64_t(b.y + y) * w + b.x, b.w).setZero();
        frame.incremental = true;
      }
      frame.image = std::make_shared<const core::Image>(out_);
    } else {
      out_.resize(0, 0);
    }
    frame.white = white_;
    frame.update_ms = std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
    if (on_frame_) on_frame_(frame);
    {
      std::lock_guard<std::mutex> lock(mutex_);
      done_generation_ = generation;
    }
    idle_.notify_all();
  }
}

}  // namespace sp::ui
