#pragma once

#include <cstdint>
#include <memory>

#include "core/engine/measurement.h"
#include "core/sensor/camera_model.h"
#include "core/sensor/hdr.h"
#include "core/lab/scene_transport.h"

namespace sp::core {

// The virtual lab: a simulated coaxial projector and camera in front of a simulated scene,
// behind the same Measurement interface as the real rig.
//
//   VirtualLab lab(MakeScene("groove-textured", {}), CameraModelOptions{}, /*seed=*/1);
//   Capture c = lab.Acquire(Pattern::Blocks({{0, 0, 8, 8}}));   // c.value ~ T p, c.variance
//   AcquisitionResult r = Acquire(lab, {});                        // the engine drives it
//
// Acquire(p): the projector emits b + (1 - b) p (b = projector_black_level); the camera takes
// an HDR image at the exposures the pattern needs (PlanExposures on the engine's prediction,
// the full bracket without one); the black-level frame (HDR image of the all-black pattern,
// averaged over black_frame_captures images, taken once at the first Acquire) is subtracted;
// the difference is divided by (1 - b), so value estimates T p, with the variances of both
// images in `variance`. Capture::simulated_s = CameraModelOptions::HdrSeconds of the exposures
// taken (the first capture also carries the black-level frames' time).
//
// A Bayer sensor (options.bayer, 3-channel scenes) records an RGGB mosaic that is demosaiced
// bilinearly: as on the paper's rig, a lit block's edges and single lit pixels are smeared
// across neighbours, an error the per-pixel noise variance does not include.
//
// Deterministic: the noise of pattern capture k depends only on (seed, k), k = the pattern's
// sequence number when the engine sets one (so a resumed acquisition sees the same noise), else
// the lab's own count of captures (0, 1, ...); the black frame's depends only on the seed. Called
// from the engine's thread only; Exact() may be called from any thread.
class VirtualLab : public Measurement {
 public:
  // Throws std::invalid_argument for a null scene, bad options, or a scene of other than 1 or
  // 3 channels, or a Bayer sensor on a scene smaller than 2 x 2.
  VirtualLab(std::shared_ptr<const SceneTransport> scene, CameraModelOptions options,
             uint64_t seed);

  int width() const override { return scene_->width(); }
  int height() const override { return scene_->height(); }
  int channels() const override { return scene_->channels(); }
  // Throws std::invalid_argument for a pattern of the wrong size or with values outside [0, 1],
  // MeasurementError if the scene returns non-finite radiance. Never returns NaN or Inf.
  Capture Acquire(const Pattern& pattern) override;
  bool wants_prediction() const override { return true; }
  bool has_ground_truth() const override { return true; }
  // The noise-free T p, from the scene.
  Image Exact(const Image& pattern) const override;

  const SceneTransport& scene() const { return *scene_; }
  const CameraModelOptions& options() const { return options_; }
  uint64_t seed() const { return seed_; }

  // Counters over the pattern captures (the black-level frames are not included).
  int64_t captures() const { return captures_; }
  int64_t exposures_taken() const override { return exposures_taken_; }
  // Exposures of the full bracket that patterns did not need, summed over the captures.
  int64_t exposures_skipped() const override { return exposures_skipped_; }
  // Exposures added because a capture was brighter than its prediction.
  int64_t exposures_extended() const { return exposures_extended_; }
  // Pixel channels saturated at every exposure (reported as lower bounds), summed.
  int64_t saturated_values() const { return saturated_values_; }
  // Simulated seconds of all pattern captures, and of the black-level frames.
  double simulated_s() const { return simulated_s_; }
  double black_frame_s() const { return black_frame_s_; }
  // The black-level frame (rays x channels, radiance b T 1) and its variance; empty before the
  // first Acquire.
  Image black_frame() const;
  Image black_frame_variance() const;

 private:
  bool mosaic() const { return options_.bayer && scene_->channels() == 3; }
  // rays x channels -> what the sensor records (the mosaic, rays x 1, for a Bayer sensor).
  Image ToSensor(const Image& radiance) const;
  // Scene radiance under projector pattern p (rays x 1 or rays x channels), black level included.
  Image Radiance(const Image& p);
  void TakeBlackFrame();
  ExposurePlan Plan(const Pattern& pattern, const Image& p) const;

  std::shared_ptr<const SceneTransport> scene_;
  CameraModelOptions options_;
  uint64_t seed_;
  bool have_black_ = false;
  Image flood_;  // T 1, exact (rays x channels), for the projector's black level
  Image black_;  // sensor domain: the black-level frame and its variance
  Image black_var_;
  int64_t captures_ = 0;
  int64_t exposures_taken_ = 0;
  int64_t exposures_skipped_ = 0;
  int64_t exposures_extended_ = 0;
  int64_t saturated_values_ = 0;
  double simulated_s_ = 0;
  double black_frame_s_ = 0;
};

}  // namespace sp::core
