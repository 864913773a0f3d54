#include "ui/common/job_worker.h"

#include <exception>
#include <utility>

namespace sp::ui {

JobWorker::JobWorker() : thread_([this] { Loop(); }) {}

JobWorker::~JobWorker() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stop_ = true;
    pending_ = nullptr;
  }
  wake_.notify_all();
  thread_.join();
}

uint64_t JobWorker::Submit(Job job) {
  uint64_t generation = 0;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    generation = ++latest_;
    pending_ = std::move(job);
    pending_generation_ = generation;
  }
  wake_.notify_all();
  return generation;
}

bool JobWorker::busy() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return running_job_ || pending_ != nullptr;
}

void JobWorker::Loop() {
  for (;;) {
    Job job;
    uint64_t generation = 0;
    {
      std::unique_lock<std::mutex> lock(mutex_);
      wake_.wait(lock, [this] { return stop_ || pending_ != nullptr; });
      if (stop_) return;
      job = std::move(pending_);
      pending_ = nullptr;
      generation = pending_generation_;
      running_job_ = true;
    }
    // Jobs report their own failures (they catch and post a message); an escaping exception
    // must not take the thread down with it.
    try {
      job(generation);
    } catch (...) {
    }
    std::lock_guard<std::mutex> lock(mutex_);
    running_job_ = false;
  }
}

}  // namespace sp::ui
