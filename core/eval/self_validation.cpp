#include "core/eval/self_validation.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <random>
#include <stdexcept>
#include <string>

namespace sp::core {

void ValidationOptions::Check(int64_t rays) const {
  if (captures < 0) throw std::invalid_argument("the number of validation captures must be >= 0");
  if (captures > rays)
    throw std::invalid_argument("validation captures (" + std::to_string(captures) +
                                ") must not exceed the rays (" + std::to_string(rays) +
                                "): brute force would measure T exactly with that many");
  if (captures > 0 && classes.empty()) throw std::invalid_argument("no class of light to validate with");
  for (LightClass c : classes)
    if (c == LightClass::kFloodlit)
      throw std::invalid_argument("floodlit light is the acquisition's own first capture; it cannot validate it");
  if (first_sequence < 0) throw std::invalid_argument("the first validation sequence number must be >= 0");
}

namespace {

// One validation pattern's figures: relative error squared (noise removed), and the noise
// floor squared, both relative to the capture's signal energy.
struct Sample {
  double error2 = 0;
  double floor2 = 0;
};

double Rms(const std::vector<Sample>& s, const std::vector<size_t>& pick) {
  double sum = 0;
  for (size_t i : pick) sum += s[i].error2;
  return std::sqrt(sum / double(pick.size()));
}

// The estimate over the samples with a 5%-95% bootstrap interval (fixed seed: repeatable).
void Summarise(const std::vector<Sample>& s, ClassEstimate& e) {
  e.captures = int64_t(s.size());
  if (s.empty()) return;
  std::vector<size_t> all(s.size());
  double floor2 = 0;
  for (size_t i = 0; i < s.size(); ++i) {
    all[i] = i;
    floor2 += s[i].floor2;
  }
  e.estimate = Rms(s, all);
  e.noise_floor = std::sqrt(floor2 / double(s.size()));
  std::mt19937_64 rng(7);
  std::vector<double> boot(1000);
  std::vector<size_t> pick(s.size());
  for (double& b : boot) {
    for (size_t& p : pick) p = size_t(rng() % s.size());
    b = Rms(s, pick);
  }
  std::sort(boot.begin(), boot.end());
  e.low = boot[size_t(0.05 * double(boot.size()))];
  e.high = boot[size_t(0.95 * double(boot.size())) - 1];
}

// Point and line probes go out as one lit block, the others as their image.
Pattern ToPattern(const ClassPattern& probe) {
  return probe.image.size() == 0 ? Pattern::Blocks({probe.lit}) : Pattern::Full(probe.image);
}

}  // namespace

ValidationReport SelfValidate(Measurement& m, const HierarchicalTensor& tensor,
                              const ValidationOptions& o, const ErrorByClass* truth,
                              const std::function<void(const ValidationSample&)>& on_sample) {
  if (tensor.width() != m.width() || tensor.height() != m.height() || tensor.channels() != m.channels())
    throw std::invalid_argument("the tensor's size does not match the measurement");
  return SelfValidate(m, [&](const Image& p) { return tensor.Render(p); }, o, truth, on_sample);
}

ValidationReport SelfValidate(Measurement& m, const std::function<Image(const Image&)>& render,
                              const ValidationOptions& o, const ErrorByClass* truth,
                              const std::function<void(const ValidationSample&)>& on_sample) {
  const int W = m.width(), H = m.height(), C = m.channels();
  const int64_t n = int64_t(W) * H;
  o.Check(n);
  ValidationReport report;
  const std::vector<ClassPattern> probes = DrawProbes(W, H, o.classes, o.captures, o.seed);
  std::map<LightClass, std::vector<Sample>> samples;
  std::map<LightClass, int64_t> below_noise;
  for (LightClass c : o.classes) samples[c];
  for (size_t k = 0; k < probes.size(); ++k) {
    const ClassPattern& probe = probes[k];
    const Image lit = probe.Rasterize(W, H);
    Pattern pattern = ToPattern(probe);
    pattern.sequence = o.first_sequence + int64_t(k);
    Image prediction = render(lit);
    if (prediction.rows() != n || prediction.cols() != C)
      throw std::invalid_argument("the model's image has the wrong size for the measurement");
    if (m.wants_prediction()) pattern.predicted = prediction;
    ValidationSample vs{probe, m.Acquire(pattern), std::move(prediction)};
    const std::string where = "validation capture " + std::to_string(k + 1);
    if (vs.capture.value.rows() != n || vs.capture.value.cols() != C ||
        vs.capture.variance.rows() != n || vs.capture.variance.cols() != C)
      throw MeasurementError(where + ": the image has the wrong size");
    if (!AllFinite(vs.capture.value) || !AllFinite(vs.capture.variance) ||
        (vs.capture.variance.array() < 0).any())
      throw MeasurementError(where + ": non-finite values or a negative noise variance; rejected");
    ++report.captures;
    report.capture_s += vs.capture.simulated_s;
    // E ||q - m||^2 = ||q - T p||^2 + sum var, and E ||m||^2 = ||T p||^2 + sum var.
    const double noise = vs.capture.variance.sum();
    const double raw = (vs.prediction - vs.capture.value).squaredNorm();
    const double signal = vs.capture.value.squaredNorm() - noise;
    // Only patterns whose light stands clear of the noise (3 sigma of the energy) are scored.
    const double sigma_energy = std::sqrt(2 * vs.capture.variance.array().square().sum() +
                                          4 * (vs.capture.value.array().square() * vs.capture.variance.array()).sum());
    if (signal > 3 * sigma_energy && signal > 0)
      samples[probe.cls].push_back({std::max(0.0, raw - noise) / signal, noise / signal});
    else
      ++below_noise[probe.cls];
    if (on_sample) on_sample(vs);
  }
  for (auto& [cls, s] : samples) {
    ClassEstimate e;
    e.cls = cls;
    Summarise(s, e);
    e.below_noise = below_noise[cls];
    if (truth && truth->valid()) e.truth = truth->of(cls).rms;
    if (e.estimate >= 0 && e.estimate > report.estimate) {
      report.estimate = e.estimate;
      report.low = e.low;
      report.high = e.high;
      report.noise_floor = e.noise_floor;
    }
    if (e.truth >= 0) report.truth = std::max(report.truth, e.truth);
    report.classes.push_back(e);
  }
  return report;
}

}  // namespace sp::core
