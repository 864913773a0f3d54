#include "core/baselines/brute_force.h"

#include <chrono>
#include <cmath>

#include "core/eval/relit_error.h"

namespace sp::core {

BruteForceResult AcquireBruteForce(Measurement& m, const BruteForceOptions& o,
                                   const std::function<void(int64_t, int64_t)>& progress) {
  using Clock = std::chrono::steady_clock;
  const int W = m.width(), C = m.channels();
  const int64_t n = int64_t(W) * m.height();
  BruteForceResult r;
  r.patterns = n;
  r.storage_bytes = n * n * C * int64_t(sizeof(float));
  auto pixel = [&](int64_t j) {
    Pattern p = Pattern::Blocks({Block{int(j % W), int(j / W), 1, 1}});
    p.sequence = j;
    return p;
  };
  if (!o.measure) {
    const Capture cap = m.Acquire(pixel(0));
    r.captured = 1;
    r.capture_s = cap.simulated_s * double(n);
    return r;
  }
  const bool have_ref = o.evaluate_error && m.has_ground_truth();
  RelitReference ref;
  if (have_ref) ref = RelitReference::From(m);
  std::vector<Image> approx;
  for (size_t k = 0; k < ref.patterns.size(); ++k) approx.push_back(Image::Zero(n, C));
  double capture_wall = 0;
  const auto start = Clock::now();
  for (int64_t j = 0; j < n; ++j) {
    const auto t0 = Clock::now();
    const Capture cap = m.Acquire(pixel(j));
    capture_wall += std::chrono::duration<double>(Clock::now() - t0).count();
    if (!AllFinite(cap.value)) throw MeasurementError("brute force: capture of ray " + std::to_string(j) + " returned non-finite values");
    r.capture_s += cap.simulated_s;
    ++r.captured;
    for (size_t k = 0; k < approx.size(); ++k) {
      const double pj = ref.patterns[k](j, 0);
      if (pj != 0) approx[k] += pj * cap.value;
    }
    if (progress && (j % 256 == 255 || j + 1 == n)) progress(j + 1, n);
  }
  r.engine_s = std::max(0.0, std::chrono::duration<double>(Clock::now() - start).count() - capture_wall);
  r.measured = true;
  if (have_ref) {
    double num = 0, den = 0;
    for (size_t k = 0; k < approx.size(); ++k) {
      num += (approx[k] - ref.exact[k]).squaredNorm();
      den += ref.exact[k].squaredNorm();
    }
    r.relit_error = den == 0 ? (num == 0 ? 0.0 : 1.0) : std::sqrt(num / den);
  }
  return r;
}

}  // namespace sp::core
