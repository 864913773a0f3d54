#pragma once

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "core/calib/calibration.h"
#include "core/calib/gray_code.h"
#include "core/calib/homography.h"
#include "core/calib/raw_rig.h"
#include "core/engine/measurement.h"

namespace sp::core {

// The steps of calibrating a coaxial projector-camera rig (with or without a mirror array),
// each a plain function over a RawRig that returns an immutable result with its verdict and its
// numbers. They run in order (calibration_session.h holds them together); each may be redone.
// Where the rig knows its ground truth (the virtual lab), results also carry the true figures
// for comparison; the verdicts never use them.

// What every step reports: pass or fail, one line of figures, and an image for the preview.
struct StepReport {
  bool passed = false;
  std::string summary;  // the figures and, on failure, why
  Image preview;  // camera pixels x 1 or 3 channels (radiance, or a false-colour map in [0, 1])
  int preview_width = 0;
  int preview_height = 0;
  bool preview_is_radiance = true;  // false: values already in [0, 1] (a map), show as is
};

// ---- 1. Exposure and black level ------------------------------------------------------------

struct ExposureOptions {
  double target_fraction = 0.6;   // white image's 99th percentile as a share of the usable range
  double max_black_level = 0.05;  // largest acceptable projector black level (share of white)
  int max_iterations = 8;         // auto-exposure rounds
  double lit_fraction =
      0.01;  // a camera pixel is lit when white - black exceeds this share of the p99
  int black_exposure_factor = 16;  // the black image is taken this many times longer (it is dim)
  int views_x = 3;                 // the mirror array's columns and rows (1 x 1: a plain rig)
  int views_y = 3;
  double min_area_share = 0.25;  // a lit region under this share of the median view is noise
};

struct ExposureResult {
  StepReport report;
  double exposure_us = 0;      // chosen exposure, microseconds
  double dark_level_dn = 0;    // mean DN with the projector off
  double black_level = 0;      // projector black level, share of white (over the lit pixels)
  // False when the rig cannot switch its projector off (RawRig::projector_switchable): "off"
  // then showed black, so the black level reads 0 and the projector's leak counts as dark.
  bool black_level_measured = true;
  double white_fraction = 0;   // white's 99th percentile, share of the usable range
  double saturated_share = 0;  // share of saturated values in the white image
  double contrast = 0;         // white / black over the lit pixels
  Image off, black, white;     // radiance (camera pixels x channels) at exposure_us
  std::vector<uint8_t> lit;    // per camera pixel: lit by the projector
  int64_t lit_pixels = 0;
  std::vector<int> view;         // per camera pixel: the view (lit region, row by row) or -1
  int views_found = 0;           // lit regions of view size
  int regions = 0;               // lit regions in all
  double true_black_level = -1;  // ground truth, when the rig has one
};
ExposureResult RunExposureStep(RawRig& rig, const ExposureOptions& options);

// ---- 1b. Camera noise (photon transfer) ----------------------------------------------------

// EMVA 1288's photon transfer: at a series of exposures from far below to beyond saturation,
// two frames of the projector's white and two with the projector off. The lit pixels' mean and
// temporal variance above the dark lie on a line whose slope is the system gain K (DN per
// electron) while no pixel clips; the dark frames' variance is the read noise (quantisation,
// 1/12 DN^2, removed). Pixels of different brightness may be pooled: the mean and the variance
// are both linear in each pixel's signal.
struct NoiseOptions {
  // The first exposure, as a share of the exposure step's, and the factor between exposures.
  double first_exposure_fraction = 1.0 / 128;
  double exposure_factor = 1.4142135623730951;  // half a stop
  int max_points = 32;            // exposures at most (the series stops once half the samples clip)
  // Fitted: unclipped points whose mean is below this share of the clip, whose signal is at
  // least min_signal_dn, and whose shot noise is at least the dark noise.
  double fit_up_to = 0.7;
  double min_signal_dn = 5;
  int min_fit_points = 4;         // fewer fitted points fail the step
  // Largest accepted deviation of a fitted point from the line beyond three of its standard
  // deviations, relative to the line.
  double max_nonlinearity = 0.05;
  // Measured pixels: the exposure step's lit pixels whose white is at least this share of the
  // lit pixels' 99th percentile (so that they clip at nearly the same exposure).
  double min_pixel_fraction = 0.5;
};

struct NoiseResult {
  StepReport report;
  CameraNoiseProfile profile;
  int64_t pixels = 0;  // camera pixels measured
  // The simulated camera's true figures, when the rig has ground truth (-1 otherwise).
  double true_gain_e_per_dn = -1;
  double true_read_noise_e = -1;
};
NoiseResult RunNoiseStep(RawRig& rig, const ExposureResult& exposure, const NoiseOptions& options);

// ---- 2. Coaxial alignment -------------------------------------------------------------------

// Dots are shown on a grid of projector pixels and located (centroids of the dot image divided
// by the white image, so that the scene's texture does not pull them) in the camera image; their
// displacement from where the nominal coaxial alignment puts them (the projector frame mapped
// onto the camera frame) is the misalignment. With a mirror array every surface point is seen by
// several views, so the dots are shown one view at a time (those whose nominal position lies
// well inside that view's camera region) and looked for in that view's region only. A grid of
// dots measures a displacement only up to half its spacing (beyond, a dot is matched to its
// neighbour), so each view first shows one dot at its nominal centre, found anywhere in its
// region: that coarse offset places the grid's windows and the view's dots.
struct AlignmentOptions {
  // Dot spacing, projector pixels (0: a twelfth of the projector's width, at least 12, so that
  // a dot's blurred tails stay out of its neighbours' windows).
  int spacing_px = 0;
  int dot_px = 3;  // dot side, projector pixels
  double tolerance_px = 2.0;  // largest accepted misalignment, camera pixels
};

struct AlignmentResult {
  StepReport report;
  int dots = 0;                     // dots shown
  int found = 0;                    // dots located wholly inside a view
  Eigen::Vector2d offset_px{0, 0};  // median displacement (the misalignment), camera pixels
  double misalignment_px = 0;       // |offset|
  double spread_px = 0;             // RMS of the displacements about the median
  std::vector<Eigen::Vector2d> expected, measured;  // per found dot, camera pixels
  Eigen::Vector2d true_offset_px{0, 0};
  bool has_truth = false;
};
AlignmentResult RunAlignmentStep(RawRig& rig, const ExposureResult& exposure,
                                 const AlignmentOptions& options);

// ---- 3. Projector-to-camera correspondence (Gray code) ---------------------------------------

// One view at a time: the patterns are shown only on the projector pixels whose (aligned)
// nominal camera position falls in that view's camera region, grown by margin_px, and decoded
// only over that region; other views see the same surface and would otherwise add their
// projector pixels' light to every camera pixel.
struct CorrespondenceOptions {
  int stripe_px = 2;       // finest stripe, projector pixels (a code names stripe x stripe pixels)
  double margin_px = 1.5;  // growth of a view's camera region for its projector mask, camera pixels
  double min_direct_fraction =
      0.03;                 // direct light needed to decode, share of the view's own white p99
  int separation_bits = 2;  // finest bits per axis used for the direct/global separation
  double min_decoded_share = 0.9;  // share of the lit pixels that must decode
  bool keep_images = false;        // keep the captured images in the result (tests, inspection)
  // Phase shifting below the Gray code's cell (phase_shift.h): steps per axis (0: Gray code
  // only), the sinusoid's period, and the amplitude a pixel needs, share of the view's white.
  // The sinusoid is coarse, so global light shifts its phase (where a view's lit region ends);
  // a pixel is refined only where the Gray code's separation finds global light below
  // max_phase_global times the direct.
  int phase_steps = 8;
  double phase_period_px = 32;
  double min_phase_amplitude_fraction = 0.03;
  double max_phase_global = 0.5;
};

struct CorrespondenceResult {
  StepReport report;
  // Per camera pixel, each from its own view's pass; `dark` counts the views' pixels with too
  // little direct light (undecided_bits is left at 0: the passes overlap outside their views).
  GrayCode::Decoded decoded;
  int patterns = 0;
  int stripe_px = 0;
  double decoded_share = 0;     // decoded / lit pixels
  double global_to_direct = 0;  // median L_g / L_d over the decoded pixels
  std::vector<Image> images;    // the pattern images (if kept; the pass of each pixel's view)
  Eigen::VectorXd own_white;  // per camera pixel: its own view's white (pattern + inverse - black)
  int64_t phase_refined = 0;  // decoded pixels refined by phase shifting
  // Against ground truth: share of decoded pixels within one code cell of the true position,
  // and the RMS distance of the decoded positions from the true ones (projector pixels).
  double true_within_cell = -1;
  double true_rms_px = -1;
};
// `alignment` (may be null) corrects the nominal coaxial map by the misalignment it found.
CorrespondenceResult RunCorrespondenceStep(RawRig& rig, const ExposureResult& exposure,
                                           const AlignmentResult* alignment,
                                           const CorrespondenceOptions& options);

// ---- 4. Segmentation of the views -----------------------------------------------------------

struct SegmentationOptions {
  double edge_trim = 0.15;  // share of each edge left out of its line fit at both ends
  // Decoded pixels nearer than this to their view's outline (camera pixels) are left out of
  // the camera-to-projector fit: the scene's blur mixes the dark outside into them. All are
  // used when fewer than 50 would remain.
  double fit_edge_margin_px = 4;
  // A coaxial rig has one camera-to-projector map for all views: a view takes the map fitted to
  // every view's pixels when it departs from the view's own fit by at most this much (RMS over
  // the view's fitted pixels, projector pixels); beyond (parallax) it keeps its own. 0: always
  // its own.
  double shared_map_tolerance_px = 0.4;
};

// One view found on the camera: its region (from the exposure step), its outline (four edges,
// each a line fitted to the sub-pixel edge positions along the region's boundary, where a
// pixel's share of its view's white level is the share of it inside the view; intersected) and
// the camera-to-projector homography fitted to its decoded pixels (or to every view's, when one
// map fits them all: SegmentationOptions::shared_map_tolerance_px).
struct ViewRegion {
  int64_t pixels = 0;
  Block bbox;                                  // camera pixels
  std::array<Eigen::Vector2d, 4> camera_quad;  // TL, TR, BR, BL, camera pixel coordinates
  Homography camera_to_projector;
  double fit_rms_px = 0;  // RMS residual of the fit, projector pixels
  int64_t points = 0;     // decoded pixels in the fit
  bool adjusted = false;  // the outline was corrected by the user
  bool shared_map = false;  // camera_to_projector is the map fitted to all views (coaxial)
};

struct SegmentationResult {
  StepReport report;
  std::vector<ViewRegion> views;  // row by row, left to right
  std::vector<int> label;         // per camera pixel: its view, or -1
  int camera_width = 0;
  int camera_height = 0;
  int shared_views = 0;  // views on the map fitted to all views (SegmentationOptions)
};
SegmentationResult RunSegmentationStep(const ExposureResult& exposure,
                                       const CorrespondenceResult& correspondence, int camera_width,
                                       int camera_height, int views,
                                       const SegmentationOptions& options);
// Replaces view `view`'s outline by `quad` (the user's correction, camera pixels). Throws
// std::invalid_argument for a view out of range or a degenerate quad.
void AdjustViewOutline(SegmentationResult& segmentation, int view,
                       const std::array<Eigen::Vector2d, 4>& quad);

// ---- 5. The ray space -----------------------------------------------------------------------

struct RaySpaceOptions {
  int ray_width = 0;  // the ray space, rays; its tiles are laid out as the views (3 x 3)
  int ray_height = 0;
  int views_x = 3;
  int views_y = 3;
  double min_coverage = 0.95;  // share of rays that must own at least one projector pixel
};

struct RaySpaceResult {
  StepReport report;
  std::vector<ViewCalibration> views;
  double coverage = 0;              // share of rays owning at least one projector pixel
  int64_t contested_pixels = 0;     // projector pixels claimed by two views
  double projector_px_per_ray = 0;  // mean
  // Against ground truth (RMS over the ray centres of the calibrated minus the true position).
  double projector_error_px = -1;
  double camera_error_px = -1;
  double worst_view_error_px = -1;
};
RaySpaceResult RunRaySpaceStep(const SegmentationResult& segmentation, const RigIdentity& rig,
                               const RaySpaceOptions& options, const RigTruth* truth);
// The tile of view (tx, ty) of a views_x x views_y layout of a width x height ray space (as
// the scenes lay them out: x from tx * width / views_x).
Block ViewTile(int width, int height, int views_x, int views_y, int tx, int ty);

// ---- 6. Symmetry check ----------------------------------------------------------------------

// Square blocks of rays are lit one at a time through the calibrated measurement; for every
// pair (i, j) of blocks, a_ij = light seen over block i while block j is lit. By reciprocity
// a_ij = a_ji; the residual is sqrt(sum (a_ij - a_ji)^2 / sum ((a_ij + a_ji) / 2)^2) over the
// pairs (i != j) whose mean transfer is at least min_snr times its noise.
struct SymmetryOptions {
  int block_rays = 0;           // block side, rays (0: a third of the tile side, at least 1)
  int blocks_per_view = 2;  // blocks sampled in each view (a diagonal; both for a single view)
  double max_asymmetry = 0.05;  // largest accepted residual
  double min_snr = 10;          // pairs weaker than this many noise deviations are left out
};

struct SymmetryResult {
  StepReport report;
  std::vector<Block> blocks;
  Eigen::MatrixXd transfer;        // a_ij (channel sum)
  Eigen::MatrixXd transfer_sigma;  // its noise deviation
  int pairs = 0;                   // pairs used
  double asymmetry = 0;
  double true_asymmetry = -1;  // the same residual on the exact transport (same pairs)
};
SymmetryResult RunSymmetryStep(RawRig& rig, const Calibration& calibration,
                               const SymmetryOptions& options);
// The blocks the check lights in a width x height ray space whose views are `tiles` (one tile:
// a plain coaxial rig), chosen as RunSymmetryStep chooses them.
std::vector<Block> SymmetryBlocks(const std::vector<Block>& tiles, int width, int height,
                                  const SymmetryOptions& options);
// The check over any measurement of the ray space (a calibrated one, or an uncalibrated rig's,
// whose ray (x, y) is projector and camera pixel (x, y)): lights `blocks` one at a time and
// compares a_ij with a_ji. `camera_pixels_per_ray` (the calibration's; 0: not known) lets a
// failure on small blocks say how many camera pixels they cover. Called on the measurement's
// thread.
SymmetryResult MeasureSymmetry(Measurement& measurement, const std::vector<Block>& blocks,
                               const SymmetryOptions& options, double camera_pixels_per_ray);

// ---- 7. Projector response ------------------------------------------------------------------

struct ResponseOptions {
  int levels = 11;            // uniform grey levels shown, 0 to 1
  double max_fit_rms = 0.02;  // largest accepted RMS misfit of the power law
};

struct ResponseResult {
  StepReport report;
  ProjectorResponse response;
  double true_gamma = -1;
};
ResponseResult RunResponseStep(RawRig& rig, const ExposureResult& exposure,
                               const ResponseOptions& options);

}  // namespace sp::core
