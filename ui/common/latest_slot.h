#pragma once

#include <mutex>
#include <optional>
#include <utility>

namespace sp::ui {

// A one-value mailbox between a producer thread and the GUI: the newest value replaces any
// value the consumer has not taken yet, so a slow consumer sees the latest state and never a
// backlog ("latest result wins").
//
//   LatestSlot<Frame> slot;
//   if (slot.Put(frame)) PostToGui([&] { if (auto f = slot.Take()) Show(*f); });  // producer
//
// Put() tells the producer whether the slot was empty, i.e. whether the consumer still has to
// be notified; one notification is then in flight at a time. Both calls are thread-safe.
template <class T>
class LatestSlot {
 public:
  // Stores `value`, dropping an untaken older one. Returns true when the slot was empty.
  bool Put(T value) {
    std::lock_guard<std::mutex> lock(mutex_);
    const bool was_empty = !value_.has_value();
    value_ = std::move(value);
    return was_empty;
  }
  // Takes the value out (empty when there is none).
  std::optional<T> Take() {
    std::lock_guard<std::mutex> lock(mutex_);
    std::optional<T> out = std::move(value_);
    value_.reset();
    return out;
  }
  // Drops any untaken value.
  void Clear() {
    std::lock_guard<std::mutex> lock(mutex_);
    value_.reset();
  }

 private:
  std::mutex mutex_;
  std::optional<T> value_;
};

}  // namespace sp::ui
