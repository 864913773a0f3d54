#include "hw/camera/frame_stream.h"

#include <stdexcept>
#include <utility>

namespace sp::hw {

FrameStream::~FrameStream() { Stop(); }

uint64_t FrameStream::Start(FrameCallback callback) {
  if (!callback) throw std::invalid_argument("FrameStream::Start needs a callback");
  Stop();
  std::lock_guard<std::mutex> lock(mutex_);
  callback_ = std::move(callback);
  waiting_.reset();
  stats_ = Stats();
  running_ = true;
  const uint64_t gen = ++generation_;
  thread_ = std::thread([this, gen] { Deliver(gen); });
  return gen;
}

void FrameStream::Offer(Frame frame, uint64_t generation) {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (!running_ || generation != generation_) {
      ++stats_.stale;
      return;
    }
    ++stats_.offered;
    if (waiting_) ++stats_.replaced;
    waiting_ = std::make_shared<const Frame>(std::move(frame));
  }
  wake_.notify_one();
}

void FrameStream::Stop() {
  std::thread t;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (thread_.joinable() && thread_.get_id() == std::this_thread::get_id())
      throw std::logic_error("FrameStream::Stop called from inside the frame callback");
    running_ = false;
    ++generation_;  // frames still in flight are now stale
    waiting_.reset();
    t = std::move(thread_);
  }
  wake_.notify_all();
  if (t.joinable()) t.join();
  std::lock_guard<std::mutex> lock(mutex_);
  callback_ = nullptr;
}

bool FrameStream::running() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return running_;
}

uint64_t FrameStream::generation() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return generation_;
}

FrameStream::Stats FrameStream::stats() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return stats_;
}

void FrameStream::Deliver(uint64_t generation) {
  for (;;) {
    std::shared_ptr<const Frame> frame;
    FrameCallback callback;
    {
      std::unique_lock<std::mutex> lock(mutex_);
      wake_.wait(lock, [&] { return !running_ || generation_ != generation || waiting_; });
      if (!running_ || generation_ != generation) return;
      frame = std::move(waiting_);
      waiting_.reset();
      callback = callback_;
      ++stats_.delivered;
    }
    try {
      callback(std::move(frame));
    } catch (...) {
      // A throwing consumer must not take the stream down; the count tells the owner.
      std::lock_guard<std::mutex> lock(mutex_);
      ++stats_.callback_errors;
    }
  }
}

}  // namespace sp::hw
