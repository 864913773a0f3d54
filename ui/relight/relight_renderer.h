#pragma once

#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <functional>
#include <memory>
#include <mutex>
#include <thread>
#include <vector>

#include "core/tensor/hierarchical_tensor.h"
#include "ui/relight/light_pattern.h"

namespace sp::ui {

// One relit image published by the renderer.
struct RelitFrame {
  uint64_t generation = 0;                   // the newest submission this image includes
  std::shared_ptr<const core::Image> image;  // rays x channels: T p (or p^T T in dual mode)
  double white = 1;          // white reference: a high quantile of the floodlit image T 1
  double update_ms = 0;      // worker time of this update (rendering and publishing)
  bool incremental = false;  // true: RenderDelta of the merged strokes; false: a full render
  int merged = 0;            // submissions folded into this update
  bool dual = false;         // the image is the dual p^T T
};

// Keeps the relit image of a painted pattern up to date on its own thread. Pattern changes
// arrive as deltas (a brush dab: a few pixels) and are applied incrementally with
// HierarchicalTensor::RenderDelta, touching only the leaves whose projector block meets the
// change; deltas that queue up while an update runs are merged into one (the sum of deltas is
// the delta of the sum), so the newest state is rendered next and none is lost. Every
// submission gets a generation; each frame carries the newest generation it includes, and a
// viewer drops frames older than the one it shows ("latest result wins").
//
//   RelightRenderer r([](const RelitFrame& f) { PostToGui(f); });   // callback: worker thread
//   r.SetTensor(tensor, pattern.image());
//   r.SubmitDelta(pattern.StrokeTo(x, y));
//
// Qt-free. All public calls are thread-safe; the callback runs on the renderer's thread.
class RelightRenderer {
 public:
  using FrameCallback = std::function<void(const RelitFrame&)>;

  explicit RelightRenderer(FrameCallback on_frame);
  ~RelightRenderer();
  RelightRenderer(const RelightRenderer&) = delete;
  RelightRenderer& operator=(const RelightRenderer&) = delete;

  // A new tensor (or none) and the pattern to render with it (rays x 3): a full render.
  uint64_t SetTensor(std::shared_ptr<const core::HierarchicalTensor> tensor,
                     const core::Image& pattern);
  // The pattern changed inside delta.block by delta.delta.
  uint64_t SubmitDelta(PatternDelta delta);
  // The whole pattern changed: a full render.
  uint64_t SubmitPattern(const core::Image& pattern);
  // Switches between the relit image T p and the dual image p^T T (a full render).
  uint64_t SetDual(bool dual);

  uint64_t latest() const { return latest_; }
  bool IsStale(uint64_t generation) const { return generation < latest_; }
  // Blocks until every submission so far is rendered and published (tests, benchmarks).
  void WaitIdle();

 private:
  void Loop();

  FrameCallback on_frame_;
  std::mutex mutex_;
  std::condition_variable wake_;
  std::condition_variable idle_;
  // Work waiting for the thread (guarded by mutex_).
  bool stop_ = false;
  bool have_tensor_ = false;
  std::shared_ptr<const core::HierarchicalTensor> next_tensor_;
  bool have_pattern_ = false;
  core::Image next_pattern_;
  std::vector<PatternDelta> deltas_;
  bool dual_ = false;
  bool dual_changed_ = false;
  uint64_t queued_generation_ = 0;
  uint64_t done_generation_ = 0;
  std::atomic<uint64_t> latest_{0};
  // State of the worker thread.
  std::shared_ptr<const core::HierarchicalTensor> tensor_;
  core::Image pattern_;
  core::Image out_;
  core::Image scratch_;  // full-size delta, zero outside the block being applied
  double white_ = 1;
  std::thread thread_;
};

}  // namespace sp::ui
