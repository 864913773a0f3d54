#include "core/calib/homography.h"

#include <Eigen/Dense>
#include <Eigen/SVD>
#include <cmath>
#include <stdexcept>
#include <string>

namespace sp::core {

namespace {

// Similarity that moves the points' centroid to 0 and their mean distance to sqrt(2) (Hartley).
Eigen::Matrix3d Normaliser(const std::vector<Eigen::Vector2d>& p, const std::vector<double>& w) {
  Eigen::Vector2d c = Eigen::Vector2d::Zero();
  double sw = 0;
  for (size_t i = 0; i < p.size(); ++i) {
    c += w[i] * p[i];
    sw += w[i];
  }
  c /= sw;
  double d = 0;
  for (size_t i = 0; i < p.size(); ++i) d += w[i] * (p[i] - c).norm();
  d /= sw;
  const double s = d > 0 ? std::sqrt(2.0) / d : 1.0;
  Eigen::Matrix3d t;
  t << s, 0, -s * c.x(), 0, s, -s * c.y(), 0, 0, 1;
  return t;
}

Homography Normalised(const Eigen::Matrix3d& m) {
  Homography h;
  h.m = m;
  if (std::abs(m(2, 2)) > 1e-12) h.m /= m(2, 2);
  return h;
}

Homography WeightedDlt(const std::vector<Eigen::Vector2d>& from,
                       const std::vector<Eigen::Vector2d>& to, const std::vector<double>& w) {
  const Eigen::Matrix3d tf = Normaliser(from, w), tt = Normaliser(to, w);
  const size_t n = from.size();
  Eigen::MatrixXd a(2 * n, 9);
  for (size_t i = 0; i < n; ++i) {
    const Eigen::Vector3d p = tf * from[i].homogeneous();
    const Eigen::Vector3d q = tt * to[i].homogeneous();
    const double s = std::sqrt(w[i]);
    a.row(2 * i) << 0, 0, 0, -p.x(), -p.y(), -1, q.y() * p.x(), q.y() * p.y(), q.y();
    a.row(2 * i + 1) << p.x(), p.y(), 1, 0, 0, 0, -q.x() * p.x(), -q.x() * p.y(), -q.x();
    a.row(2 * i) *= s;
    a.row(2 * i + 1) *= s;
  }
  Eigen::JacobiSVD<Eigen::MatrixXd> svd(a, Eigen::ComputeFullV);
  const Eigen::VectorXd h = svd.matrixV().col(8);
  Eigen::Matrix3d hn;
  hn << h(0), h(1), h(2), h(3), h(4), h(5), h(6), h(7), h(8);
  return Normalised(tt.inverse() * hn * tf);
}

}  // namespace

Eigen::Vector2d Homography::Apply(const Eigen::Vector2d& p, bool* ok) const {
  const Eigen::Vector3d q = m * p.homogeneous();
  if (!(std::abs(q.z()) > 1e-300)) {
    if (ok) *ok = false;
    return Eigen::Vector2d::Zero();
  }
  if (ok) *ok = true;
  return q.hnormalized();
}

Homography Homography::Inverse() const { return Normalised(m.inverse()); }

Homography Homography::After(const Homography& first) const { return Normalised(m * first.m); }

bool Homography::Valid() const {
  return m.allFinite() && std::abs(m.determinant()) > 1e-12 * std::pow(m.norm(), 3);
}

Homography Homography::FromQuad(const std::array<Eigen::Vector2d, 4>& from,
                                const std::array<Eigen::Vector2d, 4>& to) {
  auto collinear = [](const std::array<Eigen::Vector2d, 4>& q) {
    for (int i = 0; i < 4; ++i) {
      const Eigen::Vector2d a = q[size_t((i + 1) % 4)] - q[size_t(i)];
      const Eigen::Vector2d b = q[size_t((i + 2) % 4)] - q[size_t(i)];
      const double cross = a.x() * b.y() - a.y() * b.x();
      if (std::abs(cross) <= 1e-9 * (a.squaredNorm() + b.squaredNorm())) return true;
    }
    return false;
  };
  if (collinear(from) || collinear(to))
    throw std::invalid_argument("a homography needs 4 corners of which no three are collinear");
  const std::vector<Eigen::Vector2d> f(from.begin(), from.end()), t(to.begin(), to.end());
  return WeightedDlt(f, t, std::vector<double>(4, 1.0));
}

Homography Homography::Fit(const std::vector<Eigen::Vector2d>& from,
                           const std::vector<Eigen::Vector2d>& to, double huber_px) {
  if (from.size() != to.size() || from.size() < 4)
    throw std::invalid_argument("a homography fit needs at least 4 point pairs, got " +
                                std::to_string(std::min(from.size(), to.size())));
  std::vector<double> w(from.size(), 1.0);
  Homography h = WeightedDlt(from, to, w);
  for (int iter = 0; iter < 5; ++iter) {
    for (size_t i = 0; i < from.size(); ++i) {
      const double r = (h.Apply(from[i]) - to[i]).norm();
      w[i] = r <= huber_px ? 1.0 : huber_px / r;
    }
    h = WeightedDlt(from, to, w);
  }
  if (!h.Valid())
    throw std::invalid_argument("the homography fit is degenerate (points on a line?)");
  return h;
}

Homography Homography::Translation(double dx, double dy) {
  Homography h;
  h.m << 1, 0, dx, 0, 1, dy, 0, 0, 1;
  return h;
}

Homography Homography::Scaling(double sx, double sy) {
  Homography h;
  h.m << sx, 0, 0, 0, sy, 0, 0, 0, 1;
  return h;
}

Homography Homography::Rotation(double radians, double cx, double cy) {
  const double c = std::cos(radians), s = std::sin(radians);
  Homography r;
  r.m << c, -s, 0, s, c, 0, 0, 0, 1;
  return Translation(cx, cy).After(r).After(Translation(-cx, -cy));
}

double RmsDistance(const Homography& a, const Homography& b,
                   const std::vector<Eigen::Vector2d>& points) {
  if (points.empty()) return 0;
  double s = 0;
  for (const Eigen::Vector2d& p : points) s += (a.Apply(p) - b.Apply(p)).squaredNorm();
  return std::sqrt(s / double(points.size()));
}

std::vector<Eigen::Vector2d> PixelCentres(int x0, int y0, int w, int h) {
  std::vector<Eigen::Vector2d> out;
  out.reserve(size_t(std::max(0, w)) * size_t(std::max(0, h)));
  for (int j = 0; j < h; ++j)
    for (int i = 0; i < w; ++i) out.emplace_back(x0 + i + 0.5, y0 + j + 0.5);
  return out;
}

}  // namespace sp::core
