#pragma once

#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <functional>
#include <mutex>
#include <thread>

namespace sp::ui {

// One background thread that runs the most recently submitted job; a job submitted while
// another waits replaces it (the waiting one never runs). Each job gets its generation, so its
// result can be dropped on arrival when a newer job was submitted meanwhile:
//
//   JobWorker worker;
//   worker.Submit([=](uint64_t gen) {
//     Result r = Compute(input);                       // on the worker thread
//     Post(gui, [=] { if (!worker.IsStale(gen)) Show(r); });
//   });
//
// Qt-free. Submit/latest/IsStale may be called from any thread; the destructor waits for the
// running job (jobs must not block forever) and discards a waiting one.
class JobWorker {
 public:
  using Job = std::function<void(uint64_t generation)>;

  JobWorker();
  ~JobWorker();
  JobWorker(const JobWorker&) = delete;
  JobWorker& operator=(const JobWorker&) = delete;

  // Queues `job`, replacing a queued job that has not started. Returns its generation (1, 2, ...).
  uint64_t Submit(Job job);
  // Generation of the newest submitted job (0 before the first).
  uint64_t latest() const { return latest_; }
  // True when a job newer than `generation` was submitted.
  bool IsStale(uint64_t generation) const { return generation != latest_; }
  // True while a job runs or waits.
  bool busy() const;

 private:
  void Loop();

  mutable std::mutex mutex_;
  std::condition_variable wake_;
  Job pending_;
  uint64_t pending_generation_ = 0;
  bool running_job_ = false;
  bool stop_ = false;
  std::atomic<uint64_t> latest_{0};
  std::thread thread_;
};

}  // namespace sp::ui
