#pragma once

#include <array>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "core/engine/measurement.h"
#include "core/tensor/hierarchical_tensor.h"

namespace sp::core {

// Kinds of light a scene is relit with. Broad light averages a tensor's errors away; point and
// line light see single columns of T, where a hierarchical acquisition is weakest.
enum class LightClass : int {
  kPoint = 0,   // one ray lit
  kLine,        // one full row or one full column of rays
  kEdge,        // a half-plane (sharp shadow boundary) at a random angle and offset
  kBlock2,      // a random binary mosaic of 2x2-ray tiles (each lit with probability 1/2)
  kBlock4,      // ... of 4x4 tiles
  kBlock8,      // ... of 8x8 tiles
  kBlock16,     // ... of 16x16 tiles
  kSmooth,      // band-limited random light: a few low-frequency cosines, in [0, 1]
  kFloodlit,    // every ray lit: the acquisition's own first capture (the training image)
};
constexpr int kLightClassCount = 9;

// "point", "line", "edge", "block2", "block4", "block8", "block16", "smooth", "floodlit".
const char* LightClassName(LightClass c);
// The inverse of LightClassName; throws std::invalid_argument naming the known classes.
LightClass ParseLightClass(const std::string& name);
// All classes in enum order.
std::array<LightClass, kLightClassCount> AllLightClasses();
// True for the block classes and smooth light (the "broad" summary).
bool IsBroad(LightClass c);

// One probe pattern of a class. Point and line probes are the rays of `lit` at 1 (their image
// is left empty, so that thousands of them stay small); the others are `image` (rays x 1, values
// in [0, 1]).
struct ClassPattern {
  LightClass cls = LightClass::kFloodlit;
  Block lit{0, 0, 0, 0};
  Image image;
  // The pattern as an image over a width x height ray space (rays x 1).
  Image Rasterize(int width, int height) const;
};

// Which probes to draw. Point light: every ray when the ray space has at most
// `all_points_up_to` rays, else `point_samples` rays drawn at random. Line light: every row and
// column when there are at most `all_lines_up_to` of them, else that many drawn at random.
struct LightProbeOptions {
  int64_t all_points_up_to = 4096;
  int point_samples = 64;
  int all_lines_up_to = 256;
  int edges = 16;
  int blocks_per_scale = 4;
  int smooth = 8;
  uint64_t seed = 20061;
  void Check() const;
};

// The probe set over a W x H ray space, in class order; deterministic for given options.
std::vector<ClassPattern> LightProbes(int width, int height, const LightProbeOptions& options = {});

// `count` probes of the classes in `classes` (round robin, in the given order), drawn with
// `seed`: patterns that the acquisition never captured (point and line positions, edge angles
// and mosaics are random), for self-validation.
std::vector<ClassPattern> DrawProbes(int width, int height, const std::vector<LightClass>& classes,
                                     int count, uint64_t seed);

// Error of one class: the RMS over its patterns of ||T_hat p - T p|| / ||T p||, and the worst
// pattern. Patterns that see nothing are skipped: their exact image is black, or holds less than
// 1e-6 of the energy of the class's median pattern (a ray in a dark corner). `rms` and
// `worst` are -1 when the class has no pattern with light.
struct ClassError {
  LightClass cls = LightClass::kFloodlit;
  int64_t patterns = 0;  // patterns with light that were compared
  int64_t skipped = 0;   // patterns that see nothing
  double rms = -1;
  double worst = -1;
};

// Errors by class of light, with the headline figure.
struct ErrorByClass {
  std::array<ClassError, kLightClassCount> classes{};
  // The headline relit error: the largest class RMS among every class but floodlit (floodlit is
  // the acquisition's own first capture, reported on its own). -1 without ground truth.
  double headline = -1;
  // The largest RMS among the broad classes (blocks and smooth light), -1 when none.
  double broad = -1;
  // Where every column of T was compared (all rays probed): ||T_hat - T||_F / ||T||_F, and the
  // same over the entries farther than `near_radius` rays (Chebyshev) from the diagonal (the
  // indirect light). -1 when not computed.
  double entrywise = -1;
  double indirect = -1;
  // Dim light on its own terms: the pixels whose exact floodlit value is below 1e-3 of the
  // brightest (`dim_pixels` of them). Under broad and floodlit light, the RMS over probes of
  // the error over those pixels relative to their own energy (`dim`), and over the other pixels
  // relative to theirs (`bright`). -1 when the scene has no dim pixel with light.
  int64_t dim_pixels = 0;
  double dim = -1;
  double bright = -1;
  bool valid() const { return headline >= 0; }
  const ClassError& of(LightClass c) const { return classes[size_t(c)]; }
};

// Ground truth for the class errors: the exact T p of every probe, computed once from a
// measurement with ground truth (Measurement::Exact).
class ErrorReference {
 public:
  ErrorReference() = default;
  // near_radius: how far from the diagonal (in rays, Chebyshev distance) an entry counts as
  // direct light for the indirect-only error (the optics blur); >= 0.
  static ErrorReference From(const Measurement& measurement, const LightProbeOptions& options = {},
                             int near_radius = 3);
  // The same from any exact model of T: `exact` maps a pattern (rays x 1) to T p (rays x
  // channels); for a ground truth that is not a Measurement's (a scene seen through a rig).
  static ErrorReference FromExact(int width, int height, int channels,
                                  const std::function<Image(const Image& pattern)>& exact,
                                  const LightProbeOptions& options = {}, int near_radius = 3);
  bool empty() const { return probes_.empty(); }
  const std::vector<ClassPattern>& probes() const { return probes_; }
  // The tensor's errors against the reference. include_unresolved: render the estimates of
  // unresolved nodes too (the progressive approximation after a level).
  ErrorByClass Evaluate(const HierarchicalTensor& tensor, bool include_unresolved = true) const;
  // The same for any model of T that renders a pattern (rays x 1) to its image (rays x channels):
  // a low-rank model, the columns of a brute-force sweep.
  ErrorByClass Evaluate(const std::function<Image(const Image& pattern)>& render) const;
  // The same from the model's image of every probe, in probes() order (rays x channels each).
  ErrorByClass Evaluate(const std::vector<Eigen::MatrixXf>& images) const;

 private:
  ErrorByClass Score(const std::function<Image(size_t probe)>& image_of) const;

  int width_ = 0;
  int height_ = 0;
  int channels_ = 0;
  int near_radius_ = 3;
  bool all_points_ = false;
  std::vector<ClassPattern> probes_;
  std::vector<Eigen::MatrixXf> exact_;  // per probe: rays x channels, float to keep it small
};

}  // namespace sp::core
