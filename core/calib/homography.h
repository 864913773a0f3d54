#pragma once

#include <Eigen/Core>
#include <array>
#include <vector>

namespace sp::core {

// A plane projective map x' = H x (homogeneous, 3 x 3, H(2,2) normalised to 1 where possible).
// Coordinates are continuous pixel coordinates: pixel (i, j) covers [i, i+1) x [j, j+1), so its
// centre is (i + 0.5, j + 0.5).
//
//   Homography h = Homography::FromQuad({{0, 0}, {w, 0}, {w, h}, {0, h}}, corners);
//   Eigen::Vector2d p = h.Apply({3.5, 2.5});
//
// Immutable value; its functions are pure.
struct Homography {
  Eigen::Matrix3d m = Eigen::Matrix3d::Identity();

  // Maps a point. A point mapped to infinity (w = 0) comes back as (0, 0) with `ok` false.
  Eigen::Vector2d Apply(const Eigen::Vector2d& p, bool* ok = nullptr) const;
  Homography Inverse() const;
  // This map after `first`: x -> this(first(x)).
  Homography After(const Homography& first) const;
  // True when every entry is finite and the matrix is invertible.
  bool Valid() const;

  // The map that takes the 4 points `from` to the 4 points `to` (exact; throws
  // std::invalid_argument when three of either set are collinear).
  static Homography FromQuad(const std::array<Eigen::Vector2d, 4>& from,
                             const std::array<Eigen::Vector2d, 4>& to);
  // Least-squares fit (normalised DLT, then iteratively reweighted with Huber weights at
  // `huber_px`) of to ~ H from over at least 4 pairs. Throws std::invalid_argument for fewer
  // than 4 pairs or a degenerate configuration.
  static Homography Fit(const std::vector<Eigen::Vector2d>& from,
                        const std::vector<Eigen::Vector2d>& to, double huber_px = 1.0);
  static Homography Translation(double dx, double dy);
  static Homography Scaling(double sx, double sy);
  // Rotation by `radians` about the point (cx, cy).
  static Homography Rotation(double radians, double cx, double cy);
};

// RMS distance between a.Apply(p) and b.Apply(p) over the points.
double RmsDistance(const Homography& a, const Homography& b,
                   const std::vector<Eigen::Vector2d>& points);

// The centres of the pixels of a w x h rectangle at (x0, y0): (x0 + i + 0.5, y0 + j + 0.5).
std::vector<Eigen::Vector2d> PixelCentres(int x0, int y0, int w, int h);

}  // namespace sp::core
