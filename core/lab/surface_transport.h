#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

#include "core/lab/optics.h"
#include "core/lab/ray_rig.h"
#include "core/lab/scene_geometry.h"
#include "core/lab/scene_options.h"
#include "core/lab/scene_transport.h"

namespace sp::core {

// What a simulated scene is made of, as the scene catalogue hands it to SurfaceTransport.
struct SceneSetup {
  std::string name;
  std::string description;
  SceneGeometry geometry;
  std::vector<RigView> views;   // the tiles of the ray image (one for a plain rig, 9 for 3x3)
  double scale = 1;             // multiplies all of T (the `dark` scene), dimensionless
  double ghost = 0;             // lens-ghost strength: T = (I + ghost G) T_sym, dimensionless
  bool interreflection = true;  // include one diffuse bounce between surfaces
};

// Figures from which a bound on the light that one projector ray can return is assembled (see
// ColumnSumBound); computed from the parts of the operator, independently of Apply().
struct TransportSummary {
  int views = 1;               // distinct views (tile x mirror path) that see a diffuse surface
  double irradiance_gain = 0;  // q_max = max a_ref / beam area over all hits (1: orthographic)
  double gain_max = 0;         // max diffuse albedo + retroreflective gain over all hits
  double albedo_max = 0;       // max diffuse albedo over all hits
  double interreflection_max =
      0;  // max_y sum_x K_xy c_x: kernel K (1/area) times coverage c (area)
  double form_factor_max =
      0;  // max_y sum_x F_{y->x}: largest share of a patch's light reaching others
  double subsurface_max = 0;  // max over rays of t^2 = w^2 q cos alpha (subsurface albedo alpha)
  double scale = 1;           // SceneSetup::scale
  double ghost = 0;           // SceneSetup::ghost
  int64_t cells = 0;          // fine surface cells carrying transport between views
  int64_t patches = 0;        // coarse patches carrying the inter-reflection
  double patch_size = 0;      // side of a patch, scene units
  // Upper bound of sum_i T_ij for any projector ray j:
  //   scale (1 + ghost) / pi * [ q_max (gain_max + (views - 1) albedo_max)     direct, all views
  //                              + albedo_max^2 interreflection_max            one diffuse bounce
  //                              + subsurface_max ]                            subsurface
  // The optics blur cannot raise it (its taps sum to at most 1 and are non-negative).
  double ColumnSumBound() const;
};

// The symmetric-by-construction transport of a scene of diffuse (optionally retroreflective or
// translucent) surfaces and mirrors, seen by a coaxial projector/camera:
//   T = (I + ghost G) scale K (D + X + B^T F B + diag(t) S diag(t)) K
// K the optics blur; D the direct bounce of each ray (albedo, cosine and inverse square averaged
// over sub-samples of its footprint); X the direct transport between rays of different views that
// meet the same fine surface cell; F the one-bounce kernel V cos cos / (pi r^2) between coarse
// patches, with visibility by ray casting, and B the ray-to-patch flux weighted by the albedo at
// each sub-sample (so texture stays sharp); S sums of Gaussians within each translucent object.
// All terms are symmetric, so T = T^T up to rounding when ghost = 0. Immutable after construction;
// Apply() is const and may run on several threads at once.
//
//   SurfaceTransport t(std::move(setup), options);
//   Image relit = t.Apply(Image::Ones(t.rays(), 1));
class SurfaceTransport : public SceneTransport {
 public:
  SurfaceTransport(SceneSetup setup, const SceneOptions& options);
  int width() const override { return width_; }
  int height() const override { return height_; }
  int channels() const override { return channels_; }
  std::string name() const override { return name_; }
  std::string description() const override { return description_; }
  bool symmetric() const override { return ghost_ == 0; }
  // T p for p rays x 1 (the same pattern in every channel) or rays x channels; throws
  // std::invalid_argument for another shape or for non-finite values.
  Image Apply(const Image& pattern) const override;
  const TransportSummary& summary() const { return summary_; }

 private:
  struct CellEntry {
    int32_t ray;
    int32_t view;
    double flux;  // share of the ray's flux landing in the cell (mirror weights included)
  };
  struct PatchEntry {
    int32_t ray;
    int32_t patch;
    float weight[3];  // share of the ray's flux in the patch times the albedo where it lands
  };
  struct TranslucentObject {
    PixelRect rect;                         // bounding box of its rays
    std::vector<std::vector<double>> taps;  // one set per Gaussian lobe
    std::vector<double> lobe_weight;
  };

  struct Traced;  // what tracing the rays hands to the later steps (in the .cpp)

  // Precomputes the operator in four steps, one per term of T.
  void Build(const SceneSetup& setup, const SceneOptions& options);
  // D and diag(t): traces the rays' sub-samples (also the summary's per-hit figures).
  Traced TraceRays(const SceneSetup& setup, const SceneOptions& options, const RayRig& rig);
  // X: the fine cells shared by several views (none with a single view).
  void BuildCrossView(const SceneSetup& setup, double a_ref, const Traced& traced);
  // B and F: the coarse patches and their one-bounce kernel (none without inter-reflection).
  void BuildInterreflection(const SceneSetup& setup, const SceneOptions& options, double a_ref,
                            const Traced& traced);
  // S: the translucent objects' rectangles and Gaussian lobes.
  void BuildSubsurface(const SceneSetup& setup, const Traced& traced);

  void AddCrossView(const Image& q, Image& out) const;
  void AddInterreflection(const Image& q, Image& out) const;
  void AddSubsurface(const Image& q, Image& out) const;

  std::string name_, description_;
  int width_ = 0, height_ = 0, channels_ = 1;
  double scale_ = 1, ghost_ = 0;
  std::vector<double> psf_taps_;
  Image direct_;  // D: rays x channels
  // X: fine cells, entries sorted by (cell, view).
  std::vector<int64_t> cell_begin_;  // cells + 1
  std::vector<CellEntry> cell_entries_;
  Eigen::MatrixXd cell_gain_;  // cells x channels: a_ref rho / (pi a')
  // B^T F B.
  std::vector<PatchEntry> patch_entries_;
  Eigen::MatrixXf kernel_;  // patches x patches, a_ref / pi * V cos cos / (pi r^2)
  // Subsurface.
  Image subsurface_t_;                  // rays x channels (zero off translucent objects)
  std::vector<int32_t> object_of_ray_;  // index into objects_, -1 if none
  std::vector<TranslucentObject> objects_;
  LensGhost lens_ghost_;
  TransportSummary summary_;
};

}  // namespace sp::core
