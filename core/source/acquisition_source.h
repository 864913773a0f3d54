#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <stdexcept>
#include <string>

#include "core/engine/dense_measurement.h"
#include "core/engine/measurement.h"
#include "core/sensor/camera_model.h"
#include "core/lab/scene_transport.h"
#include "core/source/view_layout.h"

namespace sp::core {

class CalibratedMirrorRig;

// Where the transport being measured comes from.
enum class SourceKind {
  kScene,  // a built-in virtual-lab scene, measured through the simulated camera
  kNpy,    // a dense transport matrix from a .npy file, measured with Gaussian noise
};

// What to measure, for the GUI and the command line alike: the GUI's acquisition form binds to
// these fields and `acquire`'s and `bench`'s options map onto them. A plain value.
struct SourceSpec {
  SourceKind kind = SourceKind::kScene;
  std::string scene = "groove-textured";  // built-in scene name (kScene)
  std::string npy_path;                   // dense transport file (kNpy)
  int width = 64;                         // ray image width, pixels
  int height = 64;                        // ray image height, pixels
  int channels = 3;                       // built-in scenes: 1 (grey) or 3 (RGB)
  uint64_t seed = 1;                      // noise seed of the measurements
  double npy_noise_relative = 1e-3;       // .npy: noise sigma / brightest floodlit pixel
  // .npy: the noise sigma in units of T, when npy_noise_relative is 0 (then 0: no noise).
  double npy_noise_sigma = 0;
  bool npy_symmetrize = false;            // .npy: accept an asymmetric T as (T + T^T) / 2
  // .npy: the largest |T - T^T| accepted as symmetric, relative to max |T| (AsymmetryText).
  double symmetry_tolerance = kSymmetryTolerance;
  // A calibration file of the virtual lab's mirror-array rig (kScene, lightfield-3x3 only):
  // the scene is measured through the rig's raw projector and camera in the calibration's ray
  // space, at the calibration's size (width and height are then not used). Empty: on ideal
  // rays.
  std::string calibration;
  // Through a calibration: the mirror-array rig's seed (its view layout and camera noise,
  // MirrorRigOptions::seed), which must be the one it was calibrated with. The GUI's wizard
  // calibrates the default rig; `calibrate --seed S` and `acquire --seed S` use S.
  uint64_t rig_seed = 1;

  // Throws SourceError naming the first bad field (SourceError::field) and its value.
  void Check() const;
  // "groove-textured 64x64" or "transport.npy 32x32".
  std::string Label() const;
  bool operator==(const SourceSpec& o) const;
  bool operator!=(const SourceSpec& o) const { return !(*this == o); }
};

// Why a source cannot be built: `field` says which part of the SourceSpec is at fault, so that a
// caller can name its own option or form field ("size": width and height; "channels"; "scene";
// "npy": the file, its reading or its size; "noise"; "symmetry": an asymmetric transport not to
// be symmetrized; "calibration"). what() is a sentence that names the value.
class SourceError : public std::runtime_error {
 public:
  SourceError(std::string field, const std::string& message)
      : std::runtime_error(message), field_(std::move(field)) {}
  const std::string& field() const { return field_; }

 private:
  std::string field_;
};

// A scene (or dense matrix) ready to be measured: built once, immutable, shared by the views.
// It hands out fresh measurements (each with its own noise state, for one thread) and answers
// the noise-free T p from any thread.
//
//   std::shared_ptr<const AcquisitionSource> s = AcquisitionSource::Build(spec);  // seconds
//   std::unique_ptr<core::Measurement> m = s->NewMeasurement(spec.seed);
//   core::Image truth = s->Exact(pattern);
class AcquisitionSource {
 public:
  // Builds the scene (ray tracing; seconds at 310 x 350) or reads and checks the .npy file.
  // Throws SourceError with a sentence saying what is wrong. Any thread.
  static std::shared_ptr<const AcquisitionSource> Build(const SourceSpec& spec);

  const SourceSpec& spec() const { return spec_; }
  int width() const { return width_; }
  int height() const { return height_; }
  int channels() const { return channels_; }
  int64_t rays() const { return int64_t(width_) * height_; }
  const ViewLayout& layout() const { return layout_; }
  // A one-line description of the scene.
  const std::string& description() const { return description_; }
  // .npy: the noise sigma the measurements add, units of T; the brightest floodlit pixel it was
  // set from (npy_noise_relative); whether T was symmetrized, and why it had to be.
  double dense_sigma() const { return dense_sigma_; }
  double flood_max() const { return flood_max_; }
  const std::string& symmetrized() const { return symmetrized_; }
  // True for the simulated camera and projector (built-in scenes).
  bool virtual_lab() const { return scene_ != nullptr; }
  // The simulated camera's model (defaults of a real rig).
  const core::CameraModelOptions& camera() const { return camera_; }

  // True when measured through the mirror-array rig and a calibration (SourceSpec::calibration).
  bool calibrated() const { return calibrated_ != nullptr; }
  // Through a calibration: how far its ray space is from the rig's ideal rays (a fraction;
  // CalibratedMeasurement::RaySpaceError), else -1.
  double ray_space_error() const;

  // A fresh measurement: the virtual lab (built-in scenes; through the mirror-array rig and the
  // calibration when there is one, its noise seeded by SourceSpec::rig_seed, not `seed`) or the
  // dense matrix with noise.
  std::unique_ptr<core::Measurement> NewMeasurement(uint64_t seed) const;
  // The noise-free T p (rays x channels) of a pattern (rays x 1 or rays x channels); through a
  // calibration, what the calibrated rig reads without noise. Any thread.
  core::Image Exact(const core::Image& pattern) const;
  // What the camera receives while the projector shows `pattern`: T (b + (1 - b) p) with the
  // projector's black level b (virtual lab), or T p (dense; and through a calibration, its
  // black level removed as it reads). Any thread.
  core::Image Radiance(const core::Image& pattern) const;

 private:
  AcquisitionSource() = default;

  SourceSpec spec_;
  int width_ = 0;
  int height_ = 0;
  int channels_ = 0;
  ViewLayout layout_;
  std::string description_;
  core::CameraModelOptions camera_;
  std::shared_ptr<const core::SceneTransport> scene_;
  std::shared_ptr<const core::DenseTransport> dense_;
  std::shared_ptr<const core::DenseMeasurement> dense_exact_;  // const use only: Exact()
  double dense_sigma_ = 0;
  double flood_max_ = 0;
  std::string symmetrized_;
  std::shared_ptr<const core::CalibratedMirrorRig> calibrated_;  // the rig and measurement Exact() reads
};

// The capture clock a journal needs of a simulated or calibrated measurement
// (JournaledMeasurement::set_capture_clock): the seconds of its pattern captures without the
// one-time black-level frames of its first (a VirtualLab's simulated_s(), a calibrated
// measurement's pattern_capture_s(), also inside a CalibratedMirrorRig). Empty for any other
// measurement. The measurement must outlive the clock.
std::function<double()> CaptureClock(const Measurement& measurement);

}  // namespace sp::core
