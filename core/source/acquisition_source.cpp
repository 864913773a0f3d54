#include "core/source/acquisition_source.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <stdexcept>

#include "core/base/check.h"
#include "core/calib/calibration_file.h"
#include "core/calib/mirror_rig.h"
#include "core/io/npy.h"
#include "core/lab/scenes.h"
#include "core/lab/virtual_lab.h"

namespace sp::core {

namespace {

constexpr const char* kMirrorScene = "lightfield-3x3";

// The mirror-array rig a calibration was made on: the default rig, seeded as it was.
MirrorRigOptions RigOptions(const SourceSpec& spec) {
  MirrorRigOptions o;
  o.seed = spec.rig_seed;
  return o;
}

}  // namespace

void SourceSpec::Check() const {
  if (width < 1 || height < 1)
    throw SourceError("size", OptionMessage("size", "at least 1x1",
                                            std::to_string(width) + "x" + std::to_string(height)));
  if (channels != 1 && channels != 3)
    throw SourceError("channels", OptionMessage("channels", "1 or 3", channels));
  if (kind == SourceKind::kScene && scene.empty())
    throw SourceError("scene", OptionMessage("scene", "a built-in scene's name", scene));
  if (kind == SourceKind::kNpy && npy_path.empty())
    throw SourceError("npy", OptionMessage("npy_path", "a .npy file", npy_path));
  if (!(npy_noise_relative >= 0) || !std::isfinite(npy_noise_relative))
    throw SourceError(
        "noise", OptionMessage("npy_noise_relative", "a finite fraction >= 0", npy_noise_relative));
  if (!(npy_noise_sigma >= 0) || !std::isfinite(npy_noise_sigma))
    throw SourceError("noise",
                      OptionMessage("npy_noise_sigma", "finite and >= 0", npy_noise_sigma));
  if (!(symmetry_tolerance >= 0) || !std::isfinite(symmetry_tolerance))
    throw SourceError("symmetry",
                      OptionMessage("symmetry_tolerance", "finite and >= 0", symmetry_tolerance));
  if (!calibration.empty() && (kind != SourceKind::kScene || scene != kMirrorScene))
    throw SourceError("calibration",
                      OptionMessage("calibration",
                                    std::string("empty unless the source is the mirror-array "
                                                "scene ") +
                                        kMirrorScene,
                                    calibration));
}

std::string SourceSpec::Label() const {
  const std::string name =
      kind == SourceKind::kScene ? scene : std::filesystem::path(npy_path).filename().string();
  return name + " " + std::to_string(width) + "x" + std::to_string(height);
}

bool SourceSpec::operator==(const SourceSpec& o) const {
  return kind == o.kind && scene == o.scene && npy_path == o.npy_path && width == o.width &&
         height == o.height && channels == o.channels && seed == o.seed &&
         npy_noise_relative == o.npy_noise_relative && npy_noise_sigma == o.npy_noise_sigma &&
         npy_symmetrize == o.npy_symmetrize && symmetry_tolerance == o.symmetry_tolerance &&
         calibration == o.calibration && rig_seed == o.rig_seed;
}

std::shared_ptr<const AcquisitionSource> AcquisitionSource::Build(const SourceSpec& spec) {
  spec.Check();
  std::shared_ptr<AcquisitionSource> s(new AcquisitionSource);
  s->spec_ = spec;
  s->width_ = spec.width;
  s->height_ = spec.height;
  if (spec.kind == SourceKind::kScene) {
    std::shared_ptr<const core::Calibration> calibration;
    if (!spec.calibration.empty()) {
      try {
        calibration =
            std::make_shared<const core::Calibration>(core::ReadCalibration(spec.calibration));
      } catch (const std::exception& e) {
        throw SourceError("calibration", std::string("cannot use the calibration: ") + e.what());
      }
      s->width_ = calibration->ray_width;
      s->height_ = calibration->ray_height;
    }
    core::SceneOptions o;
    o.width = s->width_;
    o.height = s->height_;
    o.channels = spec.channels;
    try {
      s->scene_ = core::MakeScene(spec.scene, o);
    } catch (const std::invalid_argument& e) {
      throw SourceError("scene", std::string("cannot build the scene: ") + e.what());
    }
    s->channels_ = s->scene_->channels();
    s->description_ = s->scene_->description();
    s->layout_ = ViewLayout::ForScene(spec.scene, s->width_, s->height_);
    if (calibration) {
      try {
        s->calibrated_ = std::make_shared<const core::CalibratedMirrorRig>(
            s->scene_, RigOptions(spec), *calibration, spec.calibration);
      } catch (const std::exception& e) {
        throw SourceError("calibration", std::string("cannot use the calibration: ") + e.what());
      }
      char buf[200];
      std::snprintf(buf, sizeof buf,
                    "; through the mirror-array rig and the calibration %s (%dx%d rays; ray space "
                    "%.1f%% from the ideal rays)",
                    std::filesystem::path(spec.calibration).filename().c_str(), s->width_,
                    s->height_, 100 * s->calibrated_->calibrated().RaySpaceError());
      s->description_ += buf;
    }
    return s;
  }
  core::DenseTransport t;
  try {
    t = core::ReadNpyTransport(spec.npy_path, spec.width, spec.height);
  } catch (const std::exception& e) {
    throw SourceError("npy", e.what());
  }
  const std::string why = core::AsymmetryText(t, spec.npy_path, spec.symmetry_tolerance);
  if (!why.empty()) {
    if (!spec.npy_symmetrize) throw SourceError("symmetry", why);
    t.Symmetrize();
    s->symmetrized_ = why;
  }
  s->channels_ = t.channels();
  s->dense_ = std::make_shared<const core::DenseTransport>(std::move(t));
  s->dense_exact_ =
      std::make_shared<const core::DenseMeasurement>(*s->dense_, core::DenseMeasurementOptions{});
  s->flood_max_ = std::max(0.0, s->dense_exact_->Exact(core::Image::Ones(s->rays(), 1)).maxCoeff());
  s->dense_sigma_ =
      spec.npy_noise_relative > 0 ? spec.npy_noise_relative * s->flood_max_ : spec.npy_noise_sigma;
  char buf[160];
  if (spec.npy_noise_relative > 0)
    std::snprintf(buf, sizeof buf,
                  "dense transport from a .npy file, noise sigma %.3g (%.2g of the brightest "
                  "floodlit pixel)",
                  s->dense_sigma_, spec.npy_noise_relative);
  else
    std::snprintf(buf, sizeof buf, "dense transport from a .npy file, noise sigma %.3g",
                  s->dense_sigma_);
  s->description_ = buf;
  s->layout_ = ViewLayout::Single(spec.width, spec.height);
  return s;
}

std::unique_ptr<core::Measurement> AcquisitionSource::NewMeasurement(uint64_t seed) const {
  if (calibrated_)
    return std::make_unique<core::CalibratedMirrorRig>(
        scene_, RigOptions(spec_), calibrated_->calibrated().calibration(), spec_.calibration);
  if (scene_) return std::make_unique<core::VirtualLab>(scene_, camera_, seed);
  core::DenseMeasurementOptions o;
  o.noise_sigma = dense_sigma_;
  o.seed = seed;
  o.seconds_per_capture = 0;
  return std::make_unique<core::DenseMeasurement>(*dense_, o);
}

std::function<double()> CaptureClock(const Measurement& m) {
  if (const auto* lab = dynamic_cast<const VirtualLab*>(&m)) return [lab] { return lab->simulated_s(); };
  const CalibratedMeasurement* calibrated = dynamic_cast<const CalibratedMeasurement*>(&m);
  if (const auto* mirror = dynamic_cast<const CalibratedMirrorRig*>(&m)) calibrated = &mirror->calibrated();
  if (calibrated) return [calibrated] { return calibrated->pattern_capture_s(); };
  return {};
}

double AcquisitionSource::ray_space_error() const {
  return calibrated_ ? calibrated_->calibrated().RaySpaceError() : -1;
}

core::Image AcquisitionSource::Exact(const core::Image& pattern) const {
  if (calibrated_) return calibrated_->Exact(pattern);
  if (scene_) return scene_->Apply(pattern);
  return dense_exact_->Exact(pattern);
}

core::Image AcquisitionSource::Radiance(const core::Image& pattern) const {
  if (!scene_ || calibrated_) return Exact(pattern);
  const double b = camera_.projector_black_level;
  return scene_->Apply((pattern.array() * (1 - b) + b).matrix());
}

}  // namespace sp::core
