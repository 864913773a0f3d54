#pragma once

#include <algorithm>
#include <atomic>
#include <cstddef>
#include <exception>
#include <mutex>
#include <thread>
#include <vector>

namespace sp::core {

// Threads for `requested` (0: one per core), at least 1 and at most `most`.
inline int ThreadsFor(int requested, int most) {
  const int cores = int(std::thread::hardware_concurrency());
  return std::clamp(requested > 0 ? requested : cores, 1, std::max(1, most));
}

// Calls f(k, t) for every k in [0, count) on `threads` threads (the calling thread one of them),
// t in [0, threads) naming the thread (for scratch space of its own), handing out runs of `grain`
// indices as the threads come free. f must only write what index k owns (and thread t's
// scratch): then the results do not depend on the threads or their timing. The first exception
// thrown by any call is rethrown here once every thread has stopped.
template <typename F>
void ParallelForOnThreads(size_t count, int threads, F&& f, size_t grain = 16) {
  grain = std::max<size_t>(1, grain);
  const size_t runs = (count + grain - 1) / grain;
  const int used = int(std::min<size_t>(size_t(std::max(1, threads)), runs));
  if (used <= 1) {
    for (size_t k = 0; k < count; ++k) f(k, 0);
    return;
  }
  std::atomic<size_t> next{0};
  std::atomic<bool> failed{false};
  std::exception_ptr error;
  std::mutex error_mutex;
  auto work = [&](int t) {
    try {
      for (size_t begin; !failed.load(std::memory_order_relaxed) && (begin = next.fetch_add(grain)) < count;)
        for (size_t k = begin, end = std::min(count, begin + grain); k < end; ++k) f(k, t);
    } catch (...) {
      const std::lock_guard<std::mutex> lock(error_mutex);
      if (!error) error = std::current_exception();
      failed = true;
    }
  };
  std::vector<std::thread> pool;
  for (int t = 1; t < used; ++t) pool.emplace_back(work, t);
  work(0);
  for (std::thread& t : pool) t.join();
  if (error) std::rethrow_exception(error);
}

// ParallelForOnThreads for an f(k) that needs no scratch of its own.
template <typename F>
void ParallelFor(size_t count, int threads, F&& f, size_t grain = 16) {
  ParallelForOnThreads(count, threads, [&f](size_t k, int) { f(k); }, grain);
}

}  // namespace sp::core
