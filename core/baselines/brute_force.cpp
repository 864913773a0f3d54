#include "core/baselines/brute_force.h"

#include <chrono>
#include <cmath>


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
  ErrorReference ref;
  if (have_ref) ref = ErrorReference::From(m);
  // Each probe's image accumulates the columns of its lit rays.
  std::vector<Eigen::MatrixXf> approx;
  std::vector<Image> images;  // the patterns of the probes that are not single blocks
  for (const ClassPattern& p : ref.probes()) {
    approx.push_back(Eigen::MatrixXf::Zero(n, C));
    images.push_back(p.image);
  }
  double capture_wall = 0;
  const auto start = Clock::now();
  for (int64_t j = 0; j < n; ++j) {
    const auto t0 = Clock::now();
    const Capture cap = m.Acquire(pixel(j));
    capture_wall += std::chrono::duration<double>(Clock::now() - t0).count();
    if (!AllFinite(cap.value)) throw MeasurementError("brute force: capture of ray " + std::to_string(j) + " returned non-finite values");
    r.capture_s += cap.simulated_s;
    ++r.captured;
    const Eigen::MatrixXf column = cap.value.cast<float>();
    for (size_t k = 0; k < approx.size(); ++k) {
      const ClassPattern& p = ref.probes()[k];
      const float pj = images[k].size() > 0 ? float(images[k](j, 0))
                                            : (p.lit.contains(int(j % W), int(j / W)) ? 1.0f : 0.0f);
      if (pj != 0) approx[k] += pj * column;
    }
    if (progress && (j % 256 == 255 || j + 1 == n)) progress(j + 1, n);
  }
  r.engine_s = std::max(0.0, std::chrono::duration<double>(Clock::now() - start).count() - capture_wall);
  r.measured = true;
  if (have_ref) {
    r.error = ref.Evaluate(approx);
    r.relit_error = r.error.headline;
  }
  return r;
}

}  // namespace sp::core
