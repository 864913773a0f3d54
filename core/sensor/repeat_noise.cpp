#include "core/sensor/repeat_noise.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace sp::core {

RepeatNoise MeanOfRepeats(const std::vector<HdrImage>& repeats, double floor_variance) {
  const size_t n = repeats.size();
  if (n < 2)
    throw std::invalid_argument("the noise from repeats needs at least 2 captures of a pattern, got " +
                                std::to_string(n));
  if (!(floor_variance >= 0) || !std::isfinite(floor_variance))
    throw std::invalid_argument("the variance floor of repeated captures must be finite and >= 0");
  const Eigen::Index rows = repeats[0].value.rows(), cols = repeats[0].value.cols();
  for (const HdrImage& h : repeats)
    if (h.value.rows() != rows || h.value.cols() != cols || h.variance.rows() != rows ||
        h.variance.cols() != cols)
      throw std::invalid_argument("repeated captures of one pattern differ in size");

  RepeatNoise out;
  HdrImage& m = out.image;
  m.value = Image::Zero(rows, cols);
  Image model = Image::Zero(rows, cols);  // the model's variance of one image, averaged
  m.saturated.setZero(rows, cols);
  for (const HdrImage& h : repeats) {
    m.value += h.value;
    model += h.variance;
    if (h.saturated.rows() == rows && h.saturated.cols() == cols) m.saturated = m.saturated.max(h.saturated);
    m.pilot_only_count = std::max(m.pilot_only_count, h.pilot_only_count);
    m.dropped_count += h.dropped_count;
  }
  const double dn = double(n);
  m.value /= dn;
  model /= dn;
  Image sample = Image::Zero(rows, cols);  // sample variance of one image, n - 1 in the denominator
  for (const HdrImage& h : repeats) sample += (h.value - m.value).cwiseAbs2();
  sample /= dn - 1;

  // Unsaturated values in order of the model's variance, pooled in runs of ~128 degrees of
  // freedom (all of them in one run when there are fewer).
  const int64_t total = int64_t(rows) * int64_t(cols);
  std::vector<int64_t> order;
  order.reserve(size_t(total));
  for (int64_t i = 0; i < total; ++i)
    if (m.saturated.data()[i] == 0) order.push_back(i);
  std::sort(order.begin(), order.end(), [&](int64_t a, int64_t b) {
    return model.data()[a] < model.data()[b] || (model.data()[a] == model.data()[b] && a < b);
  });
  const int64_t run = std::max<int64_t>(1, int64_t(std::ceil(128.0 / (dn - 1))));
  m.variance = model;  // saturated values: the model's, of one image
  const int64_t pooled = int64_t(order.size());
  for (int64_t start = 0; start < pooled;) {
    int64_t end = std::min(pooled, start + run);
    if (pooled - end < run) end = pooled;  // a short tail joins the last run
    double s = 0, mod = 0;
    for (int64_t k = start; k < end; ++k) {
      s += sample.data()[order[size_t(k)]];
      mod += model.data()[order[size_t(k)]];
    }
    const double ratio = mod > 0 ? s / mod : 0;
    for (int64_t k = start; k < end; ++k) {
      const int64_t i = order[size_t(k)];
      m.variance.data()[i] = std::max(ratio * model.data()[i] / dn, floor_variance);
    }
    out.measured_sum += s;
    out.model_sum += mod;
    start = end;
  }
  out.pooled = pooled;
  m.saturated_count = int64_t((m.saturated != 0).count());
  // Never a variance of 0 (a floor of 0 and repeats that agree): the engine divides by it.
  const double tiny = std::numeric_limits<double>::min();
  m.variance = m.variance.cwiseMax(tiny);
  if (!AllFinite(m.value) || !AllFinite(m.variance))
    throw std::invalid_argument("repeated captures of one pattern hold a non-finite value");
  return out;
}

}  // namespace sp::core
