#include "core/baselines/lanczos.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <stdexcept>
#include <string>

#include "core/base/check.h"

namespace sp::core {

void LanczosOptions::Check() const {
  CheckOption(pattern_budget >= 1, "pattern_budget", "at least 1", pattern_budget);
}

LowRankTransport::LowRankTransport(int width, int height, std::vector<Eigen::MatrixXd> q,
                                   std::vector<Eigen::MatrixXd> m)
    : width_(width), height_(height), q_(std::move(q)), m_(std::move(m)) {}

namespace {

// Q_c M_c Q_c^T p per channel (a 1-column pattern applies to every channel).
Image RenderLowRank(const std::vector<Eigen::MatrixXd>& q, const std::vector<Eigen::MatrixXd>& m,
                    const Image& pattern) {
  Image out(pattern.rows(), Eigen::Index(q.size()));
  for (size_t c = 0; c < q.size(); ++c) {
    const Eigen::VectorXd p = pattern.col(pattern.cols() == 1 ? 0 : Eigen::Index(c));
    out.col(Eigen::Index(c)) = q[c] * (m[c] * (q[c].transpose() * p));
  }
  return out;
}

}  // namespace

Image LowRankTransport::Render(const Image& pattern) const {
  const int64_t n = int64_t(width_) * height_;
  if (pattern.rows() != n) throw std::invalid_argument("pattern size does not match the model");
  return RenderLowRank(q_, m_, pattern);
}

int64_t LowRankTransport::storage_bytes() const {
  int64_t values = 0;
  for (size_t c = 0; c < q_.size(); ++c) values += q_[c].size() + m_[c].size();
  return values * int64_t(sizeof(float));
}

namespace {

using Clock = std::chrono::steady_clock;

double Seconds(Clock::time_point a, Clock::time_point b) {
  return std::chrono::duration<double>(b - a).count();
}

}  // namespace

LanczosResult AcquireLanczos(Measurement& m, const LanczosOptions& o,
                             const std::function<void(const LanczosStep&)>& on_step) {
  o.Check();
  const int C = m.channels();
  const int64_t n = int64_t(m.width()) * m.height();
  const bool have_ref = o.evaluate_error && m.has_ground_truth();
  ErrorReference ref;
  if (have_ref) ref = ErrorReference::From(m);

  LanczosResult result;
  double capture_wall = 0;
  const auto start = Clock::now();
  auto capture = [&](const Image& pattern) {
    const auto t0 = Clock::now();
    Pattern p = Pattern::Full(pattern);
    p.sequence = result.patterns;
    Capture cap = m.Acquire(p);
    capture_wall += Seconds(t0, Clock::now());
    if (!AllFinite(cap.value)) throw MeasurementError("Lanczos: a capture returned non-finite values");
    result.capture_s += cap.simulated_s;
    ++result.patterns;
    return cap;
  };
  // Noise norm of the newest product, per channel.
  std::vector<double> noise(static_cast<size_t>(C), 0.0);
  // Largest product norm seen, per channel: the scale of T for the breakdown test.
  std::vector<double> largest(static_cast<size_t>(C), 0.0);

  std::vector<Eigen::MatrixXd> q(size_t(C), Eigen::MatrixXd(n, 0)), w(size_t(C), Eigen::MatrixXd(n, 0));
  std::vector<bool> exhausted(size_t(C), false);
  // proj[c] = Q_c^T W_c, grown by one row and column per vector (O(n k) per step, not O(n k^2)).
  std::vector<Eigen::MatrixXd> proj(size_t(C), Eigen::MatrixXd(0, 0));
  auto append = [](Eigen::MatrixXd& mat, const Eigen::VectorXd& v) {
    mat.conservativeResize(Eigen::NoChange, mat.cols() + 1);
    mat.col(mat.cols() - 1) = v;
  };
  auto extend = [&](int c, const Eigen::VectorXd& qv, const Eigen::VectorXd& wv) {
    Eigen::MatrixXd& pr = proj[size_t(c)];
    const Eigen::Index k = pr.rows();
    const Eigen::VectorXd col = q[size_t(c)].transpose() * wv, row = w[size_t(c)].transpose() * qv;
    pr.conservativeResize(k + 1, k + 1);
    pr.block(0, k, k, 1) = col;
    pr.block(k, 0, 1, k) = row.transpose();
    pr(k, k) = qv.dot(wv);
    append(q[size_t(c)], qv);
    append(w[size_t(c)], wv);
  };
  auto symmetric_projections = [&] {
    std::vector<Eigen::MatrixXd> ms;
    for (int c = 0; c < C; ++c) ms.push_back(0.5 * (proj[size_t(c)] + proj[size_t(c)].transpose()));
    return ms;
  };
  auto model = [&] { return LowRankTransport(m.width(), m.height(), q, symmetric_projections()); };
  double eval_total = 0;  // relit-error evaluation, excluded from engine time like captures
  auto record = [&] {
    LanczosStep s;
    s.rank = int(q[0].cols());
    s.patterns = result.patterns;
    s.capture_s = result.capture_s;
    const auto t0 = Clock::now();
    if (have_ref) {
      const std::vector<Eigen::MatrixXd> ms = symmetric_projections();
      s.error = ref.Evaluate([&](const Image& p) { return RenderLowRank(q, ms, p); });
      s.relit_error = s.error.headline;
    }
    eval_total += Seconds(t0, Clock::now());
    s.engine_s = std::max(0.0, Seconds(start, Clock::now()) - capture_wall - eval_total);
    result.steps.push_back(s);
    if (on_step) on_step(s);
  };

  // Start: the floodlit pattern, q1 = 1 / sqrt(n) in every channel.
  {
    const Capture flood = capture(Image::Ones(n, 1));
    const double scale = 1.0 / std::sqrt(double(n));
    for (int c = 0; c < C; ++c) {
      extend(c, Eigen::VectorXd::Constant(n, scale), flood.value.col(c) * scale);
      noise[size_t(c)] = scale * std::sqrt(flood.variance.col(c).sum());
    }
    record();
  }
  // Past n captures, brute force would have measured T whole.
  const int64_t budget = std::min(o.pattern_budget, n);
  while (result.patterns + 2 <= budget) {
    // Next Krylov vector per channel: the newest product, orthogonalised twice against Q.
    Image plus = Image::Zero(n, C), minus = Image::Zero(n, C);
    std::vector<Eigen::VectorXd> next(static_cast<size_t>(C));
    std::vector<double> scale(size_t(C), 0.0);
    bool any = false;
    for (int c = 0; c < C; ++c) {
      const Eigen::MatrixXd& qc = q[size_t(c)];
      Eigen::VectorXd v = w[size_t(c)].col(w[size_t(c)].cols() - 1);
      const double norm0 = v.norm();
      for (int pass = 0; pass < 2; ++pass) v -= qc * (qc.transpose() * v);
      const double norm = v.norm();
      // Breakdown: what is left is no larger than the product's noise or float rounding (1e-6
      // of the largest product), so the Krylov space is exhausted for this channel.
      largest[size_t(c)] = std::max(largest[size_t(c)], norm0);
      const double floor = std::max(3.0 * noise[size_t(c)], 1e-6 * largest[size_t(c)]);
      if (exhausted[size_t(c)] || !(norm > floor)) {
        exhausted[size_t(c)] = true;
        next[size_t(c)] = Eigen::VectorXd::Zero(n);
        continue;
      }
      v /= norm;
      next[size_t(c)] = v;
      scale[size_t(c)] = v.cwiseAbs().maxCoeff();
      plus.col(c) = v.cwiseMax(0.0) / scale[size_t(c)];
      minus.col(c) = (-v).cwiseMax(0.0) / scale[size_t(c)];
      any = true;
    }
    if (!any) break;
    const Capture cp = capture(plus);
    const Capture cm = capture(minus);
    const Image& tp = cp.value;
    const Image& tm = cm.value;
    for (int c = 0; c < C; ++c)
      noise[size_t(c)] = scale[size_t(c)] * std::sqrt(cp.variance.col(c).sum() + cm.variance.col(c).sum());
    // A channel that broke down takes zero columns, so that all channels share one rank.
    for (int c = 0; c < C; ++c)
      extend(c, next[size_t(c)],
             exhausted[size_t(c)] ? Eigen::VectorXd::Zero(n)
                                  : Eigen::VectorXd((tp.col(c) - tm.col(c)) * scale[size_t(c)]));
    record();
  }
  result.model = model();
  result.engine_s = result.steps.empty() ? 0 : result.steps.back().engine_s;
  if (!result.steps.empty()) {
    result.error = result.steps.back().error;
    result.relit_error = result.steps.back().relit_error;
  }
  return result;
}

}  // namespace sp::core
