#pragma once

#include <cstdint>
#include <memory>
#include <string>

#include "core/engine/dense_measurement.h"
#include "core/engine/measurement.h"
#include "core/sensor/camera_model.h"
#include "core/lab/scene_transport.h"
#include "ui/session/view_layout.h"

namespace sp::core {
class CalibratedMirrorRig;
}  // namespace sp::core

namespace sp::ui {

// Where the transport being measured comes from.
enum class SourceKind {
  kScene,  // a built-in virtual-lab scene, measured through the simulated camera
  kNpy,    // a dense transport matrix from a .npy file, measured with Gaussian noise
};

// What to measure: the GUI's acquisition form binds to these fields. A plain value.
struct SourceSpec {
  SourceKind kind = SourceKind::kScene;
  std::string scene = "groove-textured";  // built-in scene name (kScene)
  std::string npy_path;                   // dense transport file (kNpy)
  int width = 64;                         // ray image width, pixels
  int height = 64;                        // ray image height, pixels
  int channels = 3;                       // built-in scenes: 1 (grey) or 3 (RGB)
  uint64_t seed = 1;                      // noise seed of the measurements
  double npy_noise_relative = 1e-3;       // .npy: noise sigma / brightest floodlit pixel
  bool npy_symmetrize = false;            // .npy: accept an asymmetric T as (T + T^T) / 2
  // A calibration file of the virtual lab's mirror-array rig (kScene, lightfield-3x3 only):
  // the scene is measured through the rig's raw projector and camera in the calibration's ray
  // space, at the calibration's size (width and height are then not used). Empty: on ideal
  // rays.
  std::string calibration;

  // Throws std::invalid_argument naming the first bad field and its value.
  void Check() const;
  // "groove-textured 64x64" or "transport.npy 32x32".
  std::string Label() const;
  bool operator==(const SourceSpec& o) const;
  bool operator!=(const SourceSpec& o) const { return !(*this == o); }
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
  // Throws std::runtime_error with a sentence saying what is wrong and what to do. Any thread.
  static std::shared_ptr<const AcquisitionSource> Build(const SourceSpec& spec);

  const SourceSpec& spec() const { return spec_; }
  int width() const { return width_; }
  int height() const { return height_; }
  int channels() const { return channels_; }
  int64_t rays() const { return int64_t(width_) * height_; }
  const ViewLayout& layout() const { return layout_; }
  // A one-line description of the scene.
  const std::string& description() const { return description_; }
  // True for the simulated camera and projector (built-in scenes).
  bool virtual_lab() const { return scene_ != nullptr; }
  // The simulated camera's model (defaults of a real rig).
  const core::CameraModelOptions& camera() const { return camera_; }

  // True when measured through the mirror-array rig and a calibration (SourceSpec::calibration).
  bool calibrated() const { return calibrated_ != nullptr; }

  // A fresh measurement: the virtual lab (built-in scenes; through the mirror-array rig and the
  // calibration when there is one, its noise seeded by the rig's layout, not `seed`) or the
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
  std::shared_ptr<const core::CalibratedMirrorRig> calibrated_;  // the rig and measurement Exact() reads
};

}  // namespace sp::ui
