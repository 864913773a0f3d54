// Self-checks of the foreign scene family: the matrices are valid transport (exactly symmetric,
// non-negative, finite, normalised) and look like real scenes (bright direct band, indirect light,
// textured colour, members that differ). Returns non-zero on failure.

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

#include "tests/support/foreign_scenes.h"

namespace {

using sp::core::DenseTransport;
using sp::foreign::ForeignSceneParams;

int failures = 0;

void Expect(bool ok, const std::string& what) {
  std::printf("%s %s\n", ok ? "  ok  " : "  FAIL", what.c_str());
  if (!ok) ++failures;
}

bool ExactlySymmetric(const DenseTransport& t) {
  for (const Eigen::MatrixXf& m : t.channel)
    for (Eigen::Index j = 0; j < m.cols(); ++j)
      for (Eigen::Index i = j + 1; i < m.rows(); ++i)
        if (!(m(i, j) == m(j, i))) return false;
  return true;
}

bool NonNegativeFinite(const DenseTransport& t) {
  for (const Eigen::MatrixXf& m : t.channel)
    for (Eigen::Index k = 0; k < m.size(); ++k)
      if (!std::isfinite(m.data()[k]) || m.data()[k] < 0) return false;
  return true;
}

double FloodlitMax(const DenseTransport& t) { return sp::foreign::NoiseSigma(t, 1.0); }

// Relative L1 distance between two matrices.
double RelativeDifference(const Eigen::MatrixXf& a, const Eigen::MatrixXf& b) {
  const double scale = double(a.cwiseAbs().sum()) + double(b.cwiseAbs().sum());
  return scale > 0 ? 2.0 * double((a - b).cwiseAbs().sum()) / scale : 0.0;
}

// Statistics of channel 0 split by the pixel distance between camera and projector rays. "Far"
// is farther than 4 px and than 6 blur sigmas: the direct light, blurred by the projector and
// the camera (sigma sqrt 2 in all), keeps less than 1e-7 of itself beyond 6 sigmas, so what is
// there is indirect light.
struct BandStats {
  double diag_mean = 0;     // mean T(i, i)
  double far_mean = 0;      // mean far entry
  double far_fraction = 0;  // share of the total in far entries
};

BandStats Band(const DenseTransport& t, double blur_px) {
  const Eigen::MatrixXf& m = t.channel[0];
  const int w = t.width;
  const double far_px = std::max(4.0, 6.0 * blur_px);
  double diag = 0, far = 0, total = 0;
  int64_t far_count = 0;
  for (Eigen::Index j = 0; j < m.cols(); ++j) {
    const double xj = double(j % w), yj = double(j / w);
    for (Eigen::Index i = 0; i < m.rows(); ++i) {
      const double v = double(m(i, j));
      total += v;
      if (i == j) diag += v;
      if (std::hypot(double(i % w) - xj, double(i / w) - yj) > far_px) {
        far += v;
        ++far_count;
      }
    }
  }
  BandStats s;
  s.diag_mean = diag / double(m.rows());
  s.far_mean = far_count > 0 ? far / double(far_count) : 0;
  s.far_fraction = total > 0 ? far / total : 0;
  return s;
}

double SecondsToMake(const ForeignSceneParams& p, DenseTransport* out) {
  const auto t0 = std::chrono::steady_clock::now();
  *out = sp::foreign::MakeForeignScene(p);
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

// The checks every member must pass.
void CheckMember(const ForeignSceneParams& p, const DenseTransport& t) {
  const std::string name = sp::foreign::Describe(p);
  Expect(t.width == p.width && t.height == p.height && t.channels() == p.channels &&
             t.channel[0].rows() == t.rays() && t.channel[0].cols() == t.rays(),
         name + ": shape");
  Expect(ExactlySymmetric(t), name + ": exactly symmetric");
  Expect(NonNegativeFinite(t), name + ": non-negative and finite");
  const double flood = FloodlitMax(t);
  Expect(std::abs(flood - 1.0) < 1e-3, name + ": floodlit max " + std::to_string(flood));
  const BandStats b = Band(t, p.blur_px);
  Expect(b.diag_mean > 50 * b.far_mean,
         name + ": diagonal band bright, diag mean / far mean " +
             std::to_string(b.diag_mean / std::max(b.far_mean, 1e-30)));
  if (p.kind == 0)
    Expect(b.far_fraction > 0.01,
           name + ": indirect light, far share " + std::to_string(b.far_fraction));
  if (p.channels == 3)
    Expect(RelativeDifference(t.channel[0], t.channel[1]) > 0.05 &&
               RelativeDifference(t.channel[1], t.channel[2]) > 0.05,
           name + ": RGB channels differ");
  const double sigma = sp::foreign::NoiseSigma(t, p.noise_relative);
  Expect(std::abs(sigma - p.noise_relative) <= 1e-3 * p.noise_relative,
         name + ": NoiseSigma is noise_relative times the floodlit max");
}

}  // namespace

int RunForeignSceneChecks() {
  failures = 0;
  constexpr uint64_t kFamily = 20240611;

  // Draw: ranges, kinds and seeds of 20 members.
  {
    bool ranges = true;
    std::set<uint64_t> seeds;
    int kinds[2] = {0, 0};
    for (int i = 0; i < 20; ++i) {
      const ForeignSceneParams p = sp::foreign::Draw(kFamily, i, 24, 20, 3);
      ranges = ranges && p.blur_px >= 0.5 && p.blur_px <= 1.5 && p.noise_relative >= 1e-5 &&
               p.noise_relative <= 1e-3 && (p.kind == 0 || p.kind == 1) && p.width == 24 &&
               p.height == 20 && p.channels == 3;
      seeds.insert(p.seed);
      if (p.kind == 0 || p.kind == 1) ++kinds[p.kind];
    }
    Expect(ranges, "Draw: blur, noise, kind and size within range for 20 indices");
    Expect(seeds.size() == 20, "Draw: 20 distinct seeds");
    Expect(kinds[0] > 0 && kinds[1] > 0, "Draw: both kinds occur");
    const ForeignSceneParams a = sp::foreign::Draw(kFamily, 3, 8, 8),
                             b = sp::foreign::Draw(kFamily, 3, 8, 8);
    Expect(a.seed == b.seed && a.blur_px == b.blur_px && a.noise_relative == b.noise_relative,
           "Draw: deterministic");
  }

  // Six members at 32 x 32.
  std::vector<DenseTransport> members;
  std::vector<ForeignSceneParams> params;
  for (int i = 0; i < 6; ++i) {
    const ForeignSceneParams p = sp::foreign::Draw(kFamily, i, 32, 32, 3);
    DenseTransport t;
    const double sec = SecondsToMake(p, &t);
    std::printf("%s: %.3f s\n", sp::foreign::Describe(p).c_str(), sec);
    CheckMember(p, t);
    members.push_back(std::move(t));
    params.push_back(p);
  }
  bool all_differ = true;
  for (size_t a = 0; a < members.size(); ++a)
    for (size_t b = a + 1; b < members.size(); ++b)
      all_differ =
          all_differ && RelativeDifference(members[a].channel[0], members[b].channel[0]) > 0.05;
  Expect(all_differ, "members differ from each other");

  // Same parameters, same matrix; the slab changes the matrix of the same room.
  {
    DenseTransport again;
    SecondsToMake(params[0], &again);
    bool same = true;
    for (int c = 0; c < 3; ++c)
      same = same && again.channel[size_t(c)] == members[0].channel[size_t(c)];
    Expect(same, "MakeForeignScene is deterministic");
    ForeignSceneParams slab = params[0];
    slab.kind = 1;
    DenseTransport with_slab;
    SecondsToMake(slab, &with_slab);
    Expect(RelativeDifference(with_slab.channel[0], members[0].channel[0]) > 1e-3,
           "the translucent slab changes the transport");
  }

  // One channel and a non-square grid.
  {
    ForeignSceneParams p = sp::foreign::Draw(kFamily, 7, 20, 12, 1);
    DenseTransport t;
    SecondsToMake(p, &t);
    CheckMember(p, t);
  }

  // Bad parameters are refused.
  {
    ForeignSceneParams p;
    p.channels = 2;
    bool threw = false;
    try {
      sp::foreign::MakeForeignScene(p);
    } catch (const std::invalid_argument&) {
      threw = true;
    }
    Expect(threw, "two channels are refused");
  }

  // Timing and checks at 64 x 64, both kinds.
  for (int i = 0; i < 2; ++i) {
    const ForeignSceneParams p = sp::foreign::Draw(kFamily, 100 + i, 64, 64, 3);
    DenseTransport t;
    const double sec = SecondsToMake(p, &t);
    std::printf("%s: %.3f s\n", sp::foreign::Describe(p).c_str(), sec);
    CheckMember(p, t);
  }

  std::printf("%s: %d failure(s)\n", failures == 0 ? "PASS" : "FAIL", failures);
  return failures;
}

int main() { return RunForeignSceneChecks() == 0 ? 0 : 1; }
