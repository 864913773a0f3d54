#include "core/lab/scene_transport.h"

#include <algorithm>
#include <atomic>
#include <exception>
#include <mutex>
#include <stdexcept>
#include <thread>
#include <vector>

namespace sp::core {

DenseTransport ToDense(const SceneTransport& scene) {
  const int64_t n = scene.rays();
  if (n > 16384)
    throw std::invalid_argument(
        "scene '" + scene.name() + "' has " + std::to_string(n) +
        " rays; a dense export is limited to 16384 (128 x 128): use Apply()");
  DenseTransport t;
  t.width = scene.width();
  t.height = scene.height();
  for (int c = 0; c < scene.channels(); ++c) t.channel.emplace_back(Eigen::MatrixXf::Zero(n, n));
  // Columns T e_j on several threads (Apply() is thread-safe); each column is written once.
  std::atomic<int64_t> next{0};
  std::exception_ptr failure;
  std::mutex failure_mutex;
  auto work = [&] {
    try {
      Image e = Image::Zero(n, 1);
      for (int64_t j = next++; j < n; j = next++) {
        e(j, 0) = 1;
        const Image col = scene.Apply(e);
        e(j, 0) = 0;
        for (int c = 0; c < scene.channels(); ++c)
          t.channel[static_cast<size_t>(c)].col(j) = col.col(c).cast<float>();
      }
    } catch (...) {
      std::lock_guard<std::mutex> lock(failure_mutex);
      if (!failure) failure = std::current_exception();
      next = n;
    }
  };
  const unsigned threads = std::max(1u, std::min(8u, std::thread::hardware_concurrency()));
  std::vector<std::thread> pool;
  for (unsigned k = 1; k < threads && n > 64; ++k) pool.emplace_back(work);
  work();
  for (std::thread& th : pool) th.join();
  if (failure) std::rethrow_exception(failure);
  return t;
}

}  // namespace sp::core
