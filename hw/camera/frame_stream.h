#pragma once

#include <condition_variable>
#include <cstdint>
#include <functional>
#include <memory>
#include <mutex>
#include <thread>

#include "hw/camera/frame.h"

namespace sp::hw {

// Receives the frames of a live stream. Runs on the stream's delivery thread, one call at a
// time; it may keep the frame (shared, immutable). It should not throw (see Stats).
using FrameCallback = std::function<void(std::shared_ptr<const Frame>)>;

// Latest-frame-wins delivery for live views: a producer (the camera's acquisition thread) offers
// frames, a delivery thread hands them to the callback; while the callback is busy, newer
// frames replace the waiting one, so a slow consumer always gets the newest frame and never a
// backlog. Each Start() opens a new generation; frames offered for an older generation (late
// frames of a stopped stream) are dropped.
//
//   FrameStream s;
//   uint64_t gen = s.Start([](std::shared_ptr<const Frame> f) { show(*f); });
//   s.Offer(std::move(frame), gen);   // from the producer, as often as frames come
//   s.Stop();                          // joins; the callback is not running afterwards
//
// Offer() may be called from any thread; Start()/Stop() from one controlling thread, never from
// inside the callback.
class FrameStream {
 public:
  struct Stats {
    uint64_t offered = 0;          // frames offered for the current generation
    uint64_t delivered = 0;        // frames handed to the callback
    uint64_t replaced = 0;         // frames dropped because a newer one arrived first
    uint64_t stale = 0;            // frames dropped because they belonged to an older generation
    uint64_t callback_errors = 0;  // callback calls that threw (the exception is swallowed)
  };

  FrameStream() = default;
  ~FrameStream();
  FrameStream(const FrameStream&) = delete;
  FrameStream& operator=(const FrameStream&) = delete;

  // Starts delivering to `callback` (stopping a running generation first); returns the new
  // generation number, which the producer passes to Offer().
  uint64_t Start(FrameCallback callback);
  // Offers a frame of generation `generation`. Never blocks on the callback.
  void Offer(Frame frame, uint64_t generation);
  // Stops delivery and joins the delivery thread; a frame still waiting is dropped.
  void Stop();
  bool running() const;
  uint64_t generation() const;
  Stats stats() const;

 private:
  void Deliver(uint64_t generation);

  mutable std::mutex mutex_;
  std::condition_variable wake_;
  std::thread thread_;
  FrameCallback callback_;
  std::shared_ptr<const Frame> waiting_;
  uint64_t generation_ = 0;
  bool running_ = false;
  Stats stats_;
};

}  // namespace sp::hw
