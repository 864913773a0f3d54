#include "ui/session/level_snapshots.h"

#include <exception>
#include <string>
#include <utility>

namespace sp::ui {

// Passes captures on, rounded to float32 as recorded, and records them in order.
class LevelSnapshots::Recorder : public core::ForwardingMeasurement {
 public:
  Recorder(core::Measurement& inner, LevelSnapshots& owner)
      : core::ForwardingMeasurement(inner), owner_(owner) {}

  core::Capture Acquire(const core::Pattern& pattern) override {
    core::Capture c = ForwardingMeasurement::Acquire(pattern);
    if (!owner_.recording_) return c;
    auto s = std::make_shared<Stored>();
    s->value = c.value.cast<float>();
    s->variance = c.variance.cast<float>();
    s->simulated_s = c.simulated_s;
    const int64_t bytes = int64_t(sizeof(float)) * (s->value.size() + s->variance.size());
    if (owner_.bytes_ + bytes > owner_.max_bytes_) {
      // Over budget: stop recording and free what was kept; the run goes on without snapshots.
      owner_.recording_ = false;
      std::lock_guard<std::mutex> lock(owner_.mutex_);
      owner_.log_.clear();
      owner_.log_.shrink_to_fit();
      return c;
    }
    c.value = s->value.cast<double>();
    c.variance = s->variance.cast<double>();
    owner_.bytes_ += bytes;
    std::lock_guard<std::mutex> lock(owner_.mutex_);
    owner_.log_.push_back(std::move(s));
    return c;
  }

 private:
  LevelSnapshots& owner_;
};

// Gives the engine the recorded captures again, in order; nothing is shown or exposed.
class LevelSnapshots::Replay : public core::Measurement {
 public:
  Replay(int width, int height, int channels, std::vector<std::shared_ptr<const Stored>> log)
      : width_(width), height_(height), channels_(channels), log_(std::move(log)) {}
  int width() const override { return width_; }
  int height() const override { return height_; }
  int channels() const override { return channels_; }
  core::Capture Acquire(const core::Pattern& pattern) override {
    const int64_t k = next_++;
    if (k >= int64_t(log_.size()) || (pattern.sequence >= 0 && pattern.sequence != k))
      throw core::MeasurementError("the replay of the recorded captures went out of step at " +
                                   std::to_string(k));
    core::Capture c;
    c.value = log_[size_t(k)]->value.cast<double>();
    c.variance = log_[size_t(k)]->variance.cast<double>();
    c.simulated_s = log_[size_t(k)]->simulated_s;
    return c;
  }

 private:
  int width_, height_, channels_;
  std::vector<std::shared_ptr<const Stored>> log_;
  int64_t next_ = 0;
};

LevelSnapshots::LevelSnapshots(core::Measurement& inner, core::AcquisitionOptions options,
                               Callback on_snapshot, int64_t max_bytes)
    : options_(std::move(options)),
      on_snapshot_(std::move(on_snapshot)),
      max_bytes_(max_bytes),
      recorder_(std::make_unique<Recorder>(inner, *this)) {
  options_.evaluate_error = false;
}

LevelSnapshots::~LevelSnapshots() { Stop(); }

core::Measurement& LevelSnapshots::measurement() { return *recorder_; }

void LevelSnapshots::Stop() {
  std::lock_guard<std::mutex> lock(callback_mutex_);
  stopped_ = true;
}

void LevelSnapshots::LevelDone(int level) {
  if (!recording_ || stopped_) return;
  std::vector<std::shared_ptr<const Stored>> log;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    log = log_;  // the captures of levels 0..level, all taken by now
  }
  const int w = recorder_->width(), h = recorder_->height(), ch = recorder_->channels();
  worker_.Submit([this, level, w, h, ch, log = std::move(log)](uint64_t) mutable {
    if (stopped_) return;
    Replay replay(w, h, ch, std::move(log));
    core::AcquisitionOptions o = options_;
    o.max_levels = level;
    core::AcquisitionCallbacks cb;
    cb.should_stop = [this] { return bool(stopped_); };
    try {
      core::AcquisitionResult r = core::Acquire(replay, o, cb);
      std::lock_guard<std::mutex> lock(callback_mutex_);
      if (!stopped_ && r.tensor && int(r.levels.size()) == level + 1)
        on_snapshot_(level, std::move(r.tensor));
    } catch (const std::exception&) {
      // Out of step (cannot happen with a deterministic engine): no snapshot of this level;
      // the final tensor still comes with the run's outcome.
    }
  });
}

}  // namespace sp::ui
