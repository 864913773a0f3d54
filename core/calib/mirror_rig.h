#pragma once

#include <Eigen/Core>
#include <Eigen/SparseCore>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "core/calib/calibrated_measurement.h"
#include "core/calib/raw_rig.h"
#include "core/engine/forwarding_measurement.h"
#include "core/sensor/camera_model.h"
#include "core/lab/scene_transport.h"

namespace sp::core {

// Options of the mirror-array rig model: a raw projector and a raw camera looking at a scene
// through a 3 x 3 mirror array, coaxially (through a beam splitter). Plain values; Check() says
// what is wrong in a sentence.
struct MirrorRigOptions {
  int projector_width = 0;  // projector image, pixels (0: from the ray size, see Resolve)
  int projector_height = 0;
  int camera_width = 0;  // camera image, pixels (0: from the ray size)
  int camera_height = 0;
  double projector_px_per_ray = 2.0;  // projector pixels per ray along a view's side
  double camera_px_per_ray = 2.5;     // camera pixels per ray along a view's side
  double view_fill = 0.8;             // share of a third of the frame one view spans (0.3..0.95)
  double keystone = 0.04;             // projective distortion of each view: ~ relative size change
  double view_rotation_deg = 2.0;     // largest tilt of a mirror's image (each view its own)
  double misalignment_x_px = 0;  // camera offset from its nominal coaxial position, camera pixels
  double misalignment_y_px = 0;
  double misalignment_deg = 0;  // camera rotation about its centre, degrees
  double vignetting =
      0.25;            // off-axis falloff 1 - v rho^2 (rho: 1 at the frame's corner), both ways
  double gamma = 2.2;  // projector response: emitted = black + (1 - black) drive^gamma
  double projector_black_level = 0.003;  // light the projector emits for black, fraction of white
  double ghost = 0;  // camera lens ghost: share of the image added point-reflected (asymmetric)
  double global_illumination = 0;  // extra wide indirect light: share of a box blur of the lit rays
  int global_radius_rays = 6;      // radius of that box blur, rays
  std::string camera_serial = "VLAB-MIRROR-0001";  // identity reported to calibration files
  std::string projector_serial = "VLAB-DLP-0001";
  uint64_t seed = 1;          // view layout and camera noise
  CameraModelOptions camera;  // the camera's sensor and HDR bracket (black level: see above)
  // Throws std::invalid_argument naming the first bad field and its value.
  void Check() const;
};

// The mirror-array rig of the virtual lab: a RawRig over a ray-space scene (for instance
// `lightfield-3x3`, whose 3 x 3 tiles are the views). Each view has a projector homography
// (tile -> projector pixels: its cell of the frame, a slight keystone and tilt) and a camera
// homography that is the projector's followed by the nominal projector-to-camera similarity and
// the adjustable misalignment; rays outside every view are dark gaps.
//
//   auto scene = MakeScene("lightfield-3x3", {.width = 48, .height = 48});
//   MirrorRig rig(std::move(scene), MirrorRigOptions{});
//   rig.Show(Image::Ones(rig.identity().projector_width * rig.identity().projector_height, 1));
//   Frame f = rig.Expose(10000);
//
// Physics of one frame: every ray has a basis function over its view's tile, bilinear between
// the ray centres (clamped to the tile), and both devices meet the rays through it, so the rig
// is reciprocal. Each ray receives the projector's emitted light weighted by its basis function
// (integrated over every projector pixel's area, 4 x 4 points per pixel), times its vignetting
// v; the scene transports it (T, plus the optional global term); the camera side sees v L plus
// the ghost g v' L' of the point-reflected ray; each camera pixel averages the basis functions
// at 3 x 3 points of its area (dark outside every view); the sensor adds shot and read
// noise (camera model). Noise of frame k depends only on (seed, k). Not thread-safe (one caller);
// truth() is immutable.
class MirrorRig : public RawRig, public RigTruth {
 public:
  // Throws std::invalid_argument for a null scene, bad options, or a scene smaller than 3 x 3.
  MirrorRig(std::shared_ptr<const SceneTransport> scene, MirrorRigOptions options);

  // The options with projector and camera sizes filled in for a ray image of width x height.
  static MirrorRigOptions Resolve(MirrorRigOptions options, int width, int height);

  // RawRig
  RigIdentity identity() const override;
  const CameraModelOptions& camera_model() const override { return options_.camera; }
  void Show(const Image& drive) override;
  void SetProjectorOn(bool on) override;
  Frame Expose(double exposure_us) override;
  double elapsed_s() const override { return elapsed_s_; }
  const RigTruth* truth() const override { return this; }

  // RigTruth
  int ray_width() const override { return scene_->width(); }
  int ray_height() const override { return scene_->height(); }
  int views() const override { return 9; }
  Block tile(int view) const override;
  Homography projector_map(int view) const override;
  Homography camera_map(int view) const override;
  double gamma() const override { return options_.gamma; }
  double black_level() const override { return options_.projector_black_level; }
  Eigen::Vector2d misalignment_px() const override;
  Image ExactRays(const Image& pattern) const override;
  Image CameraRadiance(const Image& drive) const override;

  // Puts another scene in front of the array (same rays and channels): the calibration target
  // for calibrating, the scene for acquiring. Throws std::invalid_argument otherwise.
  void SetScene(std::shared_ptr<const SceneTransport> scene);
  // Sets the camera's lens ghost (MirrorRigOptions::ghost): a flare that appears after calibration.
  void SetGhost(double ghost);
  // Moves the camera (the adjustable misalignment), camera pixels and degrees.
  void SetMisalignment(double dx_px, double dy_px, double degrees);
  const MirrorRigOptions& options() const { return options_; }
  const SceneTransport& scene() const { return *scene_; }
  int64_t frames() const { return frames_; }
  // The noise-free camera radiance (camera pixels x channels) of what is shown now.
  const Image& camera_radiance() const { return radiance_; }

 private:
  void BuildCamera();
  // Throws std::invalid_argument unless `drive` is a projector image (size, levels in [0, 1]).
  void CheckDrive(const Image& drive) const;
  // The noise-free camera radiance of a projector image, with the lamp on or off.
  Image RadianceOf(const Image& drive, bool lamp_on) const;
  // Scene radiance on the camera side for emitted ray light e (rays x cols).
  Image CameraSide(const Image& emitted) const;
  Image BoxBlur(const Image& rays) const;

  std::shared_ptr<const SceneTransport> scene_;
  MirrorRigOptions options_;
  std::vector<Block> tiles_;
  std::vector<Homography> projector_maps_;
  std::vector<Homography> camera_maps_;
  Eigen::VectorXd vignetting_;        // per ray
  Eigen::SparseMatrix<double> emit_;  // rays x projector pixels (3 x 3 point means)
  Eigen::SparseMatrix<double, Eigen::RowMajor> sample_;  // camera pixels x rays (bilinear)
  std::vector<int64_t> flip_;                            // per ray, its point reflection
  bool projector_on_ = true;
  Image drive_;
  Image radiance_;  // camera pixels x channels, noise-free, of the image shown
  int64_t frames_ = 0;
  double elapsed_s_ = 0;
};

namespace mirror_rig_detail {
// The parts of a CalibratedMirrorRig, constructed before the measurement that forwards to them.
struct CalibratedParts {
  CalibratedParts(std::shared_ptr<const SceneTransport> scene, MirrorRigOptions options,
                  const Calibration& calibration, const std::string& source)
      : rig(std::move(scene), std::move(options)), measurement(rig, calibration, source) {}
  MirrorRig rig;
  CalibratedMeasurement measurement;
};
}  // namespace mirror_rig_detail

// The mirror-array rig over a scene and a measurement through it in a calibration's ray space,
// owned together: what `acquire --calibration` and the GUI measure the virtual lab's light field
// with. Throws CalibrationError when the calibration does not fit the rig (`source` names the
// calibration in the message). Called from one thread, as the measurement.
class CalibratedMirrorRig : private mirror_rig_detail::CalibratedParts,
                            public ForwardingMeasurement {
 public:
  CalibratedMirrorRig(std::shared_ptr<const SceneTransport> scene, MirrorRigOptions options,
                      const Calibration& calibration, const std::string& source)
      : CalibratedParts(std::move(scene), std::move(options), calibration, source),
        ForwardingMeasurement(CalibratedParts::measurement) {}
  const CalibratedMeasurement& calibrated() const { return CalibratedParts::measurement; }
};

// The calibration target of the mirror array: a white diffuse board (albedo 0.8) large enough to
// fill the nine views, seen through the views of lightfield-3x3 (3 x 3 tiles of width x height
// rays). Every ray meets it, so each view's outline is lit to its edge.
std::unique_ptr<SceneTransport> MakeMirrorArrayTarget(int width, int height, int channels);

}  // namespace sp::core
