#include "tests/support/foreign_scenes.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <vector>

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <Eigen/Geometry>

namespace sp::foreign {
namespace {

using Eigen::Vector3d;
constexpr double kPi = 3.14159265358979323846;

// Portable randomness: splitmix64 and our own uniform mapping, so that a seed names the same scene
// with every standard library.
uint64_t SplitMix(uint64_t x) {
  x += 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}

class Rng {
 public:
  explicit Rng(uint64_t seed) : state_(SplitMix(seed)) {}
  uint64_t Next() { return SplitMix(state_++); }
  double Uniform(double lo, double hi) {
    return lo + (hi - lo) * double(Next() >> 11) * (1.0 / 9007199254740992.0);
  }
  int Int(int lo, int hi) { return lo + int(Next() % uint64_t(hi - lo + 1)); }  // [lo, hi]
  bool Chance(double p) { return Uniform(0, 1) < p; }

 private:
  uint64_t state_;
};

// A high-contrast albedo texture in the quad's own metric coordinates (s, t).
struct Texture {
  enum Type { kChecker, kStripes, kNoise } type = kChecker;
  std::array<double, 3> a{}, b{};  // the two albedo colours, each channel in [0.05, 0.9]
  double period = 0.3;             // world units
  double angle = 0;                // stripe direction
  uint64_t hash_seed = 0;          // value-noise lattice

  double Albedo(double s, double t, int c) const {
    double w = 0;  // 0 selects colour a, 1 colour b
    if (type == kChecker) {
      w = double((int64_t(std::floor(s / period)) + int64_t(std::floor(t / period))) & 1);
    } else if (type == kStripes) {
      w = double(int64_t(std::floor((s * std::cos(angle) + t * std::sin(angle)) / period)) & 1);
    } else {
      // Bilinear value noise with an independent lattice per channel, so channels differ.
      const double u = s / period, v = t / period;
      const double fu = std::floor(u), fv = std::floor(v);
      auto lattice = [&](double iu, double iv) {
        const uint64_t h = SplitMix(hash_seed ^ SplitMix(uint64_t(int64_t(iu) * 73856093) ^
                                                         uint64_t(int64_t(iv) * 19349663) ^
                                                         uint64_t(c) * 83492791ULL));
        return double(h >> 11) * (1.0 / 9007199254740992.0);
      };
      const double du = u - fu, dv = v - fv;
      w = (1 - du) * (1 - dv) * lattice(fu, fv) + du * (1 - dv) * lattice(fu + 1, fv) +
          (1 - du) * dv * lattice(fu, fv + 1) + du * dv * lattice(fu + 1, fv + 1);
    }
    const double ca = a[size_t(c)], cb = b[size_t(c)];
    return std::clamp(ca + (cb - ca) * w, 0.05, 0.9);
  }
};

// Which sides of a quad reflect light: the side facing the camera (room walls, seen from
// inside), the side its normal points to (box faces, normal outward), or both (thin panels).
enum class Sides { kCamera, kNormal, kBoth };

// A rectangle o + a u + b v, (a, b) in [0, 1]^2, u perpendicular to v. Rays and visibility treat it
// as opaque from both sides.
struct Quad {
  Vector3d o, u, v, n;           // n: unit normal
  double uu = 1, vv = 1, d = 0;  // |u|^2, |v|^2, n . o
  Texture tex;
  Sides sides = Sides::kCamera;
  bool object = false;  // part of an object in the room, not a wall
};

Quad MakeQuad(const Vector3d& o, const Vector3d& u, const Vector3d& v, Sides sides, bool object) {
  Quad q;
  q.o = o;
  q.u = u;
  q.v = v;
  q.n = u.cross(v).normalized();
  q.uu = u.squaredNorm();
  q.vv = v.squaredNorm();
  q.d = q.n.dot(o);
  q.sides = sides;
  q.object = object;
  return q;
}

// A box face with its normal turned away from the box centre.
Quad BoxFace(const Vector3d& o, const Vector3d& u, const Vector3d& v, const Vector3d& centre) {
  Quad q = MakeQuad(o, u, v, Sides::kNormal, true);
  if (q.n.dot(o + 0.5 * (u + v) - centre) < 0) {
    q.n = -q.n;
    q.d = -q.d;
  }
  return q;
}

Texture RandomTexture(Rng& rng) {
  Texture t;
  t.type = Texture::Type(rng.Int(0, 2));
  for (int tries = 0; tries < 16; ++tries) {  // insist on contrast between the two colours
    double diff = 0;
    for (size_t c = 0; c < 3; ++c) {
      t.a[c] = rng.Uniform(0.05, 0.9);
      t.b[c] = rng.Uniform(0.05, 0.9);
      diff += std::abs(t.a[c] - t.b[c]);
    }
    if (diff > 0.8) break;
  }
  t.period = rng.Uniform(0.15, 0.5);
  t.angle = rng.Uniform(0, kPi);
  t.hash_seed = rng.Next();
  return t;
}

// The room seen by a camera at the origin looking along +z (image y points along +y, "down"):
// a box [xl, xr] x [top, yf] x [0, zb] open towards the camera, with the ceiling and either side
// wall possibly missing (open to the void). A missing wall moves that face of the box out to
// the padded frustum, so every pixel ray leaves the box through a quad.
std::vector<Quad> BuildScene(Rng& rng, double tan_x, double tan_y) {
  const double zb = rng.Uniform(4.0, 6.0);                    // back wall depth
  const double yf = rng.Uniform(0.8, 1.4);                    // floor height below the eye
  const double yc = rng.Uniform(1.2, 2.0);                    // ceiling height above the eye
  const double xw = rng.Uniform(1.2, 2.2);                    // side wall distance
  const double hx = 1.1 * zb * tan_x, hy = 1.1 * zb * tan_y;  // frustum half-size at zb, padded
  const bool left = rng.Chance(0.75), right = rng.Chance(0.75), ceiling = rng.Chance(0.5);
  const double xl = left ? -xw : -hx, xr = right ? xw : hx, top = ceiling ? -yc : -hy;
  const Vector3d ex(1, 0, 0), ey(0, 1, 0), ez(0, 0, 1);
  std::vector<Quad> q;
  const Sides cam = Sides::kCamera;
  q.push_back(MakeQuad(Vector3d(xl, top, zb), (xr - xl) * ex, (yf - top) * ey, cam, false));
  q.push_back(MakeQuad(Vector3d(xl, yf, 0), (xr - xl) * ex, zb * ez, cam, false));  // floor
  if (ceiling) q.push_back(MakeQuad(Vector3d(xl, top, 0), (xr - xl) * ex, zb * ez, cam, false));
  if (left) q.push_back(MakeQuad(Vector3d(xl, top, 0), zb * ez, (yf - top) * ey, cam, false));
  if (right) q.push_back(MakeQuad(Vector3d(xr, top, 0), zb * ez, (yf - top) * ey, cam, false));

  const int objects = rng.Int(1, 2);
  for (int k = 0; k < objects; ++k) {
    const double phi = rng.Uniform(-1.0, 1.0);  // rotation about the vertical axis
    const Vector3d rx(std::cos(phi), 0, std::sin(phi)), rz(-std::sin(phi), 0, std::cos(phi));
    const Vector3d up(0, -1, 0);
    const double cz = rng.Uniform(2.0, zb - 1.2), cx = rng.Uniform(-0.5, 0.5) * xw;
    if (rng.Chance(0.5)) {
      // A box standing on the floor: five faces (the bottom one touches the floor).
      const double sx = rng.Uniform(0.4, 1.1), sy = rng.Uniform(0.4, 1.2);
      const double sz = rng.Uniform(0.4, 1.1);
      const Vector3d c0 = Vector3d(cx, yf, cz) - 0.5 * sx * rx - 0.5 * sz * rz;
      const Vector3d centre = Vector3d(cx, yf, cz) + 0.5 * sy * up;
      q.push_back(BoxFace(c0, sx * rx, sy * up, centre));
      q.push_back(BoxFace(c0 + sz * rz, sx * rx, sy * up, centre));
      q.push_back(BoxFace(c0, sz * rz, sy * up, centre));
      q.push_back(BoxFace(c0 + sx * rx, sz * rz, sy * up, centre));
      q.push_back(BoxFace(c0 + sy * up, sx * rx, sz * rz, centre));
    } else {
      // A free-standing panel, turned and slightly tilted, above the floor.
      const double pw = rng.Uniform(0.5, 1.3), ph = rng.Uniform(0.5, 1.2);
      const double psi = rng.Uniform(-0.4, 0.4);
      const Vector3d tv = std::cos(psi) * up + std::sin(psi) * rz;
      const double cy = yf - 0.5 * ph - rng.Uniform(0.05, 0.6);
      const Vector3d c = Vector3d(cx, cy, cz);
      q.push_back(
          MakeQuad(c - 0.5 * pw * rx - 0.5 * ph * tv, pw * rx, ph * tv, Sides::kBoth, true));
    }
  }
  for (Quad& quad : q) quad.tex = RandomTexture(rng);
  return q;
}

// True if the open segment p0 -> p1 crosses any quad other than `skip0` and `skip1`. Crossings at
// the endpoints (a point resting on another quad's plane) do not count.
bool Occluded(const std::vector<Quad>& quads, const Vector3d& p0, const Vector3d& p1, int skip0,
              int skip1) {
  constexpr double kEps = 1e-7;
  for (int k = 0; k < int(quads.size()); ++k) {
    if (k == skip0 || k == skip1) continue;
    const Quad& q = quads[size_t(k)];
    const double s0 = q.n.dot(p0) - q.d, s1 = q.n.dot(p1) - q.d;
    if ((s0 > -kEps && s1 > -kEps) || (s0 < kEps && s1 < kEps)) continue;
    const Vector3d h = p0 + (s0 / (s0 - s1)) * (p1 - p0) - q.o;
    const double a = h.dot(q.u) / q.uu, b = h.dot(q.v) / q.vv;
    if (a >= 0 && a <= 1 && b >= 0 && b <= 1) return true;
  }
  return false;
}

// What pixel ray i sees: a surface element with camera-facing normal, albedo and footprint.
struct Surfels {
  std::vector<Vector3d> x, n;
  std::vector<std::array<double, 3>> rho;
  std::vector<double> omega, area, cos_view, dist;
  std::vector<int> quad;
};

Surfels TraceCamera(const std::vector<Quad>& quads, int w, int h, double tan_x, double tan_y) {
  const size_t n = size_t(w) * size_t(h);
  Surfels s;
  s.x.resize(n);
  s.n.resize(n);
  s.rho.resize(n);
  s.omega.resize(n);
  s.area.resize(n);
  s.cos_view.resize(n);
  s.dist.resize(n);
  s.quad.resize(n);
  const double pixel_area = (2 * tan_x / w) * (2 * tan_y / h);  // on the plane z = 1
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      const size_t i = size_t(y) * size_t(w) + size_t(x);
      const Vector3d d(((x + 0.5) / w * 2 - 1) * tan_x, ((y + 0.5) / h * 2 - 1) * tan_y, 1.0);
      double best = HUGE_VAL;
      int hit = -1;
      double ha = 0, hb = 0;
      for (int k = 0; k < int(quads.size()); ++k) {
        const Quad& q = quads[size_t(k)];
        const double dn = q.n.dot(d);
        if (std::abs(dn) < 1e-12) continue;
        const double t = q.d / dn;  // the ray starts at the origin
        if (!(t > 1e-9) || t >= best) continue;
        const Vector3d r = t * d - q.o;
        const double a = r.dot(q.u) / q.uu, b = r.dot(q.v) / q.vv;
        if (a < 0 || a > 1 || b < 0 || b > 1) continue;
        best = t;
        hit = k;
        ha = a;
        hb = b;
      }
      if (hit < 0) throw std::logic_error("foreign scene: a pixel ray escaped the room");
      const Quad& q = quads[size_t(hit)];
      const double len = d.norm();
      const Vector3d dir = d / len;
      s.x[i] = best * d;
      s.n[i] = q.n.dot(dir) < 0 ? q.n : Vector3d(-q.n);
      s.quad[i] = hit;
      s.dist[i] = best * len;
      s.cos_view[i] = std::max(-s.n[i].dot(dir), 0.05);  // grazing views keep a finite area
      s.omega[i] = pixel_area / (len * len * len);       // solid angle of the pixel cone
      s.area[i] = s.omega[i] * s.dist[i] * s.dist[i] / s.cos_view[i];
      for (int c = 0; c < 3; ++c)
        s.rho[i][size_t(c)] = q.tex.Albedo(ha * std::sqrt(q.uu), hb * std::sqrt(q.vv), c);
    }
  }
  return s;
}

// A coarse patch of the whole scene, hidden parts included, for the intermediate reflections of
// paths with three or more surface interactions, whose light is smooth.
struct Patch {
  Vector3d x, n;  // centre and the normal of the reflecting side
  double area = 0;
  std::array<double, 3> rho{};  // mean albedo
  int quad = 0;
};

// Cuts every quad into cells of about equal size, about kPatches in all, one patch per cell and
// reflecting side.
std::vector<Patch> Tessellate(const std::vector<Quad>& quads) {
  constexpr double kPatches = 160;
  double total = 0;
  for (const Quad& q : quads) total += std::sqrt(q.uu * q.vv);
  const double cell = std::sqrt(total / kPatches);
  std::vector<Patch> out;
  for (int k = 0; k < int(quads.size()); ++k) {
    const Quad& q = quads[size_t(k)];
    const double lu = std::sqrt(q.uu), lv = std::sqrt(q.vv);
    const int nu = std::max(1, int(std::lround(lu / cell)));
    const int nv = std::max(1, int(std::lround(lv / cell)));
    std::vector<Vector3d> normals;
    if (q.sides == Sides::kCamera) normals.push_back(q.d > 0 ? Vector3d(-q.n) : q.n);
    if (q.sides == Sides::kNormal || q.sides == Sides::kBoth) normals.push_back(q.n);
    if (q.sides == Sides::kBoth) normals.push_back(-q.n);
    for (int b = 0; b < nv; ++b) {
      for (int a = 0; a < nu; ++a) {
        Patch p;
        p.x = q.o + (a + 0.5) / nu * q.u + (b + 0.5) / nv * q.v;
        p.area = lu * lv / (nu * nv);
        p.quad = k;
        constexpr int kSub = 3;  // albedo samples per cell side
        for (int sb = 0; sb < kSub; ++sb)
          for (int sa = 0; sa < kSub; ++sa)
            for (int c = 0; c < 3; ++c)
              p.rho[size_t(c)] += q.tex.Albedo((a + (sa + 0.5) / kSub) / nu * lu,
                                               (b + (sb + 0.5) / kSub) / nv * lv, c) /
                                  (kSub * kSub);
        for (const Vector3d& nrm : normals) {
          p.n = nrm;
          out.push_back(p);
        }
      }
    }
  }
  return out;
}

// The symmetric point-to-point radiative kernel cos_i cos_j V / (pi r^2 + (A_i + A_j) / 2). The
// area term is the disc approximation that keeps near neighbours across a crease bounded.
double Kernel(const std::vector<Quad>& quads, const Vector3d& xi, const Vector3d& ni, double ai,
              int qi, const Vector3d& xj, const Vector3d& nj, double aj, int qj) {
  const Vector3d d = xj - xi;
  const double r2 = d.squaredNorm();
  if (r2 <= 0) return 0;
  const double r = std::sqrt(r2);
  const double ci = ni.dot(d) / r, cj = -nj.dot(d) / r;
  if (ci <= 1e-9 || cj <= 1e-9) return 0;
  if (Occluded(quads, xi, xj, qi, qj)) return 0;
  return ci * cj / (kPi * r2 + 0.5 * (ai + aj));
}

// The separable Gaussian blur B, kernel normalised to sum 1, applied to every column of m, each
// column being an image with ray index y * w + x. Light blurred off the grid is lost, as it would
// be outside a sensor, so rows near the border sum to a little less than 1.
void BlurColumns(Eigen::MatrixXf& m, int w, int h, double sigma) {
  const int rad = std::max(1, int(std::ceil(3 * sigma)));
  std::vector<float> g(static_cast<size_t>(2 * rad + 1));
  double sum = 0;
  for (int t = -rad; t <= rad; ++t) sum += std::exp(-0.5 * t * t / (sigma * sigma));
  for (int t = -rad; t <= rad; ++t)
    g[size_t(t + rad)] = float(std::exp(-0.5 * t * t / (sigma * sigma)) / sum);
  std::vector<float> tmp(static_cast<size_t>(w) * size_t(h));
  for (Eigen::Index col = 0; col < m.cols(); ++col) {
    float* v = m.col(col).data();
    std::fill(tmp.begin(), tmp.end(), 0.0f);
    for (int y = 0; y < h; ++y) {  // along x, into tmp
      const float* in = v + size_t(y) * size_t(w);
      float* out = tmp.data() + size_t(y) * size_t(w);
      for (int t = -rad; t <= rad; ++t) {
        const float gt = g[size_t(t + rad)];
        for (int x = std::max(0, -t); x < std::min(w, w - t); ++x) out[x] += gt * in[x + t];
      }
    }
    std::fill(v, v + size_t(w) * size_t(h), 0.0f);
    for (int y = 0; y < h; ++y) {  // along y, back into the column
      float* out = v + size_t(y) * size_t(w);
      for (int t = std::max(-rad, -y); t <= std::min(rad, h - 1 - y); ++t) {
        const float gt = g[size_t(t + rad)];
        const float* in = tmp.data() + size_t(y + t) * size_t(w);
        for (int x = 0; x < w; ++x) out[x] += gt * in[x];
      }
    }
  }
}

// Copies the upper triangle onto the lower one, making m symmetric bit for bit. Tiles keep the
// transposed reads in cache.
void MirrorUpper(Eigen::MatrixXf& m) {
  constexpr Eigen::Index kTile = 64;
  const Eigen::Index n = m.cols();
  for (Eigen::Index jb = 0; jb < n; jb += kTile)
    for (Eigen::Index ib = jb; ib < n; ib += kTile)
      for (Eigen::Index j = jb; j < std::min(jb + kTile, n); ++j)
        for (Eigen::Index i = std::max(ib, j + 1); i < std::min(ib + kTile, n); ++i)
          m(i, j) = m(j, i);
}

void CheckParams(const ForeignSceneParams& p) {
  if (p.width < 2 || p.height < 2 || int64_t(p.width) * p.height > 16384)
    throw std::invalid_argument(
        "foreign scene: size must be at least 2 x 2 and at most 16384 rays");
  if (p.channels != 1 && p.channels != 3)
    throw std::invalid_argument("foreign scene: channels must be 1 or 3");
  if (!(p.blur_px >= 0) || !std::isfinite(p.blur_px))
    throw std::invalid_argument("foreign scene: blur_px must be finite and >= 0");
  if (!(p.noise_relative >= 0) || !std::isfinite(p.noise_relative))
    throw std::invalid_argument("foreign scene: noise_relative must be finite and >= 0");
  if (p.kind != 0 && p.kind != 1) throw std::invalid_argument("foreign scene: kind must be 0 or 1");
}

}  // namespace

ForeignSceneParams Draw(uint64_t family_seed, int index, int width, int height, int channels) {
  Rng rng(family_seed ^ SplitMix(uint64_t(int64_t(index)) + 0x51ed2701ULL));
  ForeignSceneParams p;
  p.width = width;
  p.height = height;
  p.channels = channels;
  p.blur_px = rng.Uniform(0.5, 1.5);
  p.noise_relative = std::pow(10.0, rng.Uniform(-5.0, -3.0));
  p.seed = rng.Next();
  p.kind = index % 2 == 0 ? 0 : 1;
  return p;
}

// The transport, per channel. Pixel i sees a surface element of area A_i, albedo rho_i, through
// a cone of solid angle omega_i. Radiosity on these elements with W = diag(rho A) and the
// symmetric kernel G gives the light reflected by element i for light arriving at element j as
// (I - W G)^-1 W, and the coaxial camera/projector pair turns it into
//   S = (1 / pi) E (I + K + K (I - K)^-1 K) E,  K = W^1/2 G W^1/2,  E = diag(omega sqrt(rho / A)),
// symmetric by construction: E I E / pi is the direct return omega^2 rho / (pi A) of each pixel,
// E K E / pi the one-bounce term between pixels, and the rest the multi-bounce term. That one
// is evaluated with coarse patches of the whole scene, hidden surfaces included, in place of
// the elements in the middle of the paths. Then T = B S B^T for the optics.
sp::core::DenseTransport MakeForeignScene(const ForeignSceneParams& p) {
  CheckParams(p);
  const int w = p.width, h = p.height;
  const Eigen::Index n = Eigen::Index(w) * h;
  // Geometry and textures come first from the seed, so kinds 0 and 1 of one seed share the room.
  Rng rng(p.seed);
  const double tan_x = std::tan(0.5 * rng.Uniform(45.0, 65.0) * kPi / 180.0);
  const double tan_y = tan_x * h / w;
  const std::vector<Quad> quads = BuildScene(rng, tan_x, tan_y);
  const Surfels s = TraceCamera(quads, w, h, tan_x, tan_y);

  const int nq = int(quads.size());
  const std::vector<Patch> patches = Tessellate(quads);
  // One bounce between pixels: G(i, j), upper triangle, with visibility.
  Eigen::MatrixXf g = Eigen::MatrixXf::Zero(n, n);
  for (Eigen::Index j = 0; j < n; ++j) {
    const size_t sj = size_t(j);
    for (Eigen::Index i = 0; i < j; ++i) {
      const size_t si = size_t(i);
      if (s.quad[si] == s.quad[sj]) continue;  // coplanar: no exchange
      g(i, j) = float(Kernel(quads, s.x[si], s.n[si], s.area[si], s.quad[si], s.x[sj], s.n[sj],
                             s.area[sj], s.quad[sj]));
    }
  }
  // Pixel-to-patch and patch-to-patch kernels, keeping the patches that exchange any light
  // (not, e.g., the floor under a box).
  Eigen::MatrixXf gfc0 = Eigen::MatrixXf::Zero(n, Eigen::Index(patches.size()));
  Eigen::MatrixXd gcc0 = Eigen::MatrixXd::Zero(gfc0.cols(), gfc0.cols());
  for (Eigen::Index c = 0; c < gfc0.cols(); ++c) {
    const Patch& pc = patches[size_t(c)];
    for (Eigen::Index i = 0; i < n; ++i) {
      const size_t si = size_t(i);
      if (s.quad[si] == pc.quad) continue;
      gfc0(i, c) = float(
          Kernel(quads, s.x[si], s.n[si], s.area[si], s.quad[si], pc.x, pc.n, pc.area, pc.quad));
    }
    for (Eigen::Index b = 0; b < c; ++b) {
      const Patch& pb = patches[size_t(b)];
      if (pb.quad == pc.quad) continue;
      gcc0(b, c) = gcc0(c, b) =
          Kernel(quads, pb.x, pb.n, pb.area, pb.quad, pc.x, pc.n, pc.area, pc.quad);
    }
  }
  std::vector<Eigen::Index> keep;
  for (Eigen::Index c = 0; c < gfc0.cols(); ++c)
    if (gfc0.col(c).maxCoeff() > 0 || gcc0.col(c).maxCoeff() > 0) keep.push_back(c);
  const Eigen::Index m = Eigen::Index(keep.size());
  Eigen::MatrixXf gfc(n, m);
  Eigen::MatrixXd gcc(m, m);
  for (Eigen::Index b = 0; b < m; ++b) {
    gfc.col(b) = gfc0.col(keep[size_t(b)]);
    for (Eigen::Index a = 0; a < m; ++a) gcc(a, b) = gcc0(keep[size_t(a)], keep[size_t(b)]);
  }
  gfc0.resize(0, 0);

  // The translucent slab of kind 1: the object quad covering the most pixels (the largest quad
  // if no object is visible), with a mean free path of 1-4 pixels and a per-channel share of
  // the light that enters the slab before leaving it.
  int slab = -1;
  double ell = 0;
  std::array<double, 3> translucency{};
  std::vector<Eigen::Index> slab_pixels;
  if (p.kind == 1) {
    std::vector<int> count(size_t(nq), 0);
    for (Eigen::Index i = 0; i < n; ++i) ++count[size_t(s.quad[size_t(i)])];
    for (int k = 0; k < nq; ++k) {
      const bool better = slab < 0 || (quads[size_t(k)].object && !quads[size_t(slab)].object) ||
                          (quads[size_t(k)].object == quads[size_t(slab)].object &&
                           count[size_t(k)] > count[size_t(slab)]);
      if (count[size_t(k)] > 0 && better) slab = k;
    }
    ell = rng.Uniform(1.0, 4.0);
    for (double& a : translucency) a = rng.Uniform(0.3, 0.9);
    for (Eigen::Index i = 0; i < n; ++i)
      if (s.quad[size_t(i)] == slab) slab_pixels.push_back(i);
  }

  sp::core::DenseTransport out;
  out.width = w;
  out.height = h;
  for (int ch = 0; ch < p.channels; ++ch) {
    const size_t k = size_t(ch);
    // Patch propagator P = W^1/2 (I - K)^-1 W^1/2, K = W^1/2 G W^1/2, W = diag(rho A): the sum
    // over all paths between patches. The column sums of W G bound the spectral radius of K;
    // should discretisation near creases push them past 0.95, K is scaled down so that I - K
    // stays positive definite.
    Eigen::VectorXd wc(m);
    for (Eigen::Index c = 0; c < m; ++c) {
      const Patch& pc = patches[size_t(keep[size_t(c)])];
      wc(c) = pc.rho[k] * pc.area;
    }
    Eigen::MatrixXd kc = wc.cwiseSqrt().asDiagonal() * gcc * wc.cwiseSqrt().asDiagonal();
    const double col_max = (wc.asDiagonal() * gcc).colwise().sum().maxCoeff();
    if (col_max > 0.95) kc *= 0.95 / col_max;
    const Eigen::MatrixXd ikc = Eigen::MatrixXd::Identity(m, m) - kc;
    const Eigen::MatrixXd pc0 =
        wc.cwiseSqrt().asDiagonal() * ikc.llt().solve(Eigen::MatrixXd(wc.cwiseSqrt().asDiagonal()));
    const Eigen::MatrixXf pc = (0.5 * (pc0 + pc0.transpose())).cwiseMax(0.0).cast<float>();

    // M = G + Gfc P Gfc^T (upper triangle): light leaving pixel j's surface reaches pixel i's
    // surface directly (G) or after further reflections (Gfc P Gfc^T). The last channel takes
    // over g instead of copying it.
    Eigen::MatrixXf t;
    if (ch + 1 < p.channels) {
      t = g;
    } else {
      t = std::move(g);
    }
    const Eigen::MatrixXf gp = gfc * pc;
    t.triangularView<Eigen::Upper>() += gp * gfc.transpose();

    // S_ij = (omega rho)_i M_ij (omega rho)_j / pi, plus the direct return omega^2 rho / (pi A)
    // on the diagonal.
    Eigen::VectorXf e(n);
    for (Eigen::Index i = 0; i < n; ++i) e(i) = float(s.omega[size_t(i)] * s.rho[size_t(i)][k]);
    for (Eigen::Index j = 0; j < n; ++j)
      for (Eigen::Index i = 0; i <= j; ++i) t(i, j) *= e(i) * e(j) * float(1 / kPi);
    std::vector<double> direct(static_cast<size_t>(n));
    for (Eigen::Index i = 0; i < n; ++i) {
      const size_t si = size_t(i);
      direct[si] = s.omega[si] * s.omega[si] * s.rho[si][k] / (kPi * s.area[si]);
    }
    // Subsurface: a share a of the light entering the slab re-emerges with the normalised
    // profile exp(-r / ell) / (2 pi ell^2) over the pixel distance r; 1 - a reflects directly.
    if (p.kind == 1) {
      const double a = translucency[k];
      const double reach = 6 * ell;
      for (size_t jj = 0; jj < slab_pixels.size(); ++jj) {
        const Eigen::Index j = slab_pixels[jj];
        const size_t sj = size_t(j);
        direct[sj] *= 1 - a;
        const double xj = double(j % w), yj = double(j / w);
        const double ej = s.omega[sj] * std::sqrt(s.rho[sj][k] / s.area[sj]);
        for (size_t ii = 0; ii <= jj; ++ii) {
          const Eigen::Index i = slab_pixels[ii];
          const size_t si = size_t(i);
          const double r = std::hypot(double(i % w) - xj, double(i / w) - yj);
          if (r > reach) continue;
          const double ei = s.omega[si] * std::sqrt(s.rho[si][k] / s.area[si]);
          const double profile = std::exp(-r / ell) / (2 * kPi * ell * ell);
          t(i, j) += float(ei * ej * a * profile / kPi);
        }
      }
    }
    for (Eigen::Index i = 0; i < n; ++i) t(i, i) += float(direct[size_t(i)]);
    MirrorUpper(t);

    // Optics: T = B S B^T with the same blur for projector and camera. C = B S, then
    // B C^T = B S B^T because S is symmetric.
    if (p.blur_px > 0) {
      BlurColumns(t, w, h, p.blur_px);
      t.transposeInPlace();
      BlurColumns(t, w, h, p.blur_px);
    }
    MirrorUpper(t);
    out.channel.push_back(std::move(t));
  }

  // Scale the brightest floodlit pixel to 1; a common scalar keeps the symmetry exact.
  const double peak = NoiseSigma(out, 1.0);
  if (!(peak > 0) || !std::isfinite(peak)) throw std::logic_error("foreign scene: no light");
  const float scale = float(1.0 / peak);
  for (Eigen::MatrixXf& c : out.channel) c *= scale;
  return out;
}

double NoiseSigma(const sp::core::DenseTransport& t, double noise_relative) {
  double peak = 0;
  for (const Eigen::MatrixXf& m : t.channel) {
    Eigen::VectorXd rows = Eigen::VectorXd::Zero(m.rows());
    for (Eigen::Index j = 0; j < m.cols(); ++j) rows += m.col(j).cast<double>();
    if (rows.size() > 0) peak = std::max(peak, rows.maxCoeff());
  }
  return noise_relative * peak;
}

sp::core::DenseMeasurement MakeForeignMeasurement(const ForeignSceneParams& p) {
  sp::core::DenseTransport t = MakeForeignScene(p);
  sp::core::DenseMeasurementOptions o;
  o.noise_sigma = NoiseSigma(t, p.noise_relative);
  o.seed = p.seed;
  return sp::core::DenseMeasurement(std::move(t), o);
}

std::string Describe(const ForeignSceneParams& p) {
  char buf[256];
  std::snprintf(buf, sizeof buf, "foreign kind=%d (%s) %dx%dx%d blur=%.3fpx noise=%.3g seed=%llu",
                p.kind, p.kind == 0 ? "lambertian quads" : "quads + translucent slab", p.width,
                p.height, p.channels, p.blur_px, p.noise_relative,
                static_cast<unsigned long long>(p.seed));
  return buf;
}

}  // namespace sp::foreign
