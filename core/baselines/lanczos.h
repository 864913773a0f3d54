#pragma once

#include <cstdint>
#include <functional>
#include <vector>

#include "core/engine/measurement.h"
#include "core/engine/light_classes.h"
#include "core/tensor/image.h"

namespace sp::core {

// Options of the Krylov baseline.
struct LanczosOptions {
  // Captures allowed, the floodlit start included; never more than n, brute force's count.
  int64_t pattern_budget = 200;
  bool evaluate_error = true;    // relit error after every iteration, when ground truth exists
  void Check() const;
};

// A rank-k symmetric model of T per channel: T_c ~ Q_c M_c Q_c^T (Q_c: rays x k, orthonormal).
class LowRankTransport {
 public:
  LowRankTransport() = default;
  LowRankTransport(int width, int height, std::vector<Eigen::MatrixXd> q, std::vector<Eigen::MatrixXd> m);
  int width() const { return width_; }
  int height() const { return height_; }
  int channels() const { return int(q_.size()); }
  int rank() const { return q_.empty() ? 0 : int(q_[0].cols()); }
  // T p for a pattern (rays x 1 or rays x channels).
  Image Render(const Image& pattern) const;
  // Bytes of the model as float32: Q and M per channel.
  int64_t storage_bytes() const;

 private:
  int width_ = 0, height_ = 0;
  std::vector<Eigen::MatrixXd> q_, m_;
};

// One iteration's figures: the error-against-run-time curve of the baseline.
struct LanczosStep {
  int rank = 0;
  int64_t patterns = 0;  // cumulative captures
  double engine_s = 0;   // cumulative
  double capture_s = 0;  // cumulative
  ErrorByClass error;    // by class of light, with ground truth
  double relit_error = -1;  // its headline
};

struct LanczosResult {
  LowRankTransport model;
  std::vector<LanczosStep> steps;
  int64_t patterns = 0;
  double engine_s = 0;
  double capture_s = 0;
  ErrorByClass error;
  double relit_error = -1;
};

// Lanczos iteration with optical matrix-vector products (O'Toole and Kutulakos 2010 use Arnoldi;
// T is symmetric, so Lanczos), with full re-orthogonalisation because measured products are
// noisy. Projector patterns are non-negative, so a signed Krylov vector q is shown as two
// patterns, max(q, 0) and max(-q, 0), scaled into [0, 1]; both are counted. The start vector is
// the floodlit pattern (one capture). All channels advance together: one RGB pattern carries
// each channel's own vector. The model is Q (Q^T W) Q^T with W the measured products,
// symmetrised. Stops at the budget or when the Krylov space is exhausted.
LanczosResult AcquireLanczos(Measurement& measurement, const LanczosOptions& options,
                             const std::function<void(const LanczosStep&)>& on_step = {});

}  // namespace sp::core
