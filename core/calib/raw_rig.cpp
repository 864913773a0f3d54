#include "core/calib/raw_rig.h"

#include <algorithm>
#include <vector>

namespace sp::core {

RawImage CaptureRaw(RawRig& rig, double exposure_us, double dark_dn) {
  const CameraModelOptions& o = rig.camera_model();
  const Frame f = rig.Expose(exposure_us);
  const double dark = dark_dn >= 0 ? dark_dn : o.dark_level_dn;
  RawImage r;
  r.exposure_us = f.exposure_us;
  r.value.resize(f.dn.rows(), f.dn.cols());
  r.variance.resize(f.dn.rows(), f.dn.cols());
  const double to_radiance = o.gain_e_per_dn / (o.sensitivity_e_per_unit_us * f.exposure_us);
  for (Eigen::Index c = 0; c < f.dn.cols(); ++c)
    for (Eigen::Index i = 0; i < f.dn.rows(); ++i) {
      const uint16_t dn = f.dn(i, c);
      if (IsSaturated(dn, o)) ++r.saturated;
      const double v = (double(dn) - dark) * to_radiance;
      r.value(i, c) = v;
      r.variance(i, c) = RadianceVariance(std::max(0.0, v), f.exposure_us, o);
    }
  return r;
}

HdrImage CaptureRawHdr(RawRig& rig, const ExposurePlan& plan, double* simulated_s, int* exposures) {
  const CameraModelOptions& o = rig.camera_model();
  const std::vector<double> bracket = o.Bracket();
  std::vector<Frame> frames;
  std::vector<double> taken;
  int shortest = -1;
  for (int k : plan.bracket_index) {
    frames.push_back(rig.Expose(bracket[size_t(k)]));
    taken.push_back(bracket[size_t(k)]);
    shortest = std::max(shortest, k);
  }
  while (shortest + 1 < o.max_exposures && !frames.empty() &&
         NeedsShorterExposure(frames.back(), o)) {
    ++shortest;
    frames.push_back(rig.Expose(bracket[size_t(shortest)]));
    taken.push_back(bracket[size_t(shortest)]);
  }
  if (simulated_s) *simulated_s = o.HdrSeconds(taken);
  if (exposures) *exposures = int(taken.size());
  return MergeExposures(frames, o);
}

}  // namespace sp::core
