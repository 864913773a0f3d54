#include "core/engine/light_classes.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <random>
#include <stdexcept>

#include "core/base/check.h"

namespace sp::core {

namespace {

constexpr const char* kNames[kLightClassCount] = {"point",  "line",   "edge",    "block2",  "block4",
                                                  "block8", "block16", "smooth", "floodlit"};

Image Zeros(int width, int height) { return Image::Zero(int64_t(width) * height, 1); }

// A half-plane through a random point of the inner 60% of the image, at a random angle.
Image EdgePattern(int width, int height, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> uni(0.0, 1.0);
  const double angle = 2 * M_PI * uni(rng);
  const double cx = width * (0.2 + 0.6 * uni(rng)), cy = height * (0.2 + 0.6 * uni(rng));
  const double nx = std::cos(angle), ny = std::sin(angle);
  Image p = Zeros(width, height);
  for (int y = 0; y < height; ++y)
    for (int x = 0; x < width; ++x)
      if ((x + 0.5 - cx) * nx + (y + 0.5 - cy) * ny > 0) p(int64_t(y) * width + x, 0) = 1;
  return p;
}

// Tiles of `size` rays at a random offset (so they do not line up with the quadtree's blocks),
// each lit with probability 1/2.
Image MosaicPattern(int width, int height, int size, std::mt19937_64& rng) {
  const int ox = int(rng() % uint64_t(size)), oy = int(rng() % uint64_t(size));
  const int tx = (width + ox + size - 1) / size, ty = (height + oy + size - 1) / size;
  std::vector<uint8_t> on(size_t(tx) * size_t(ty));
  for (auto& v : on) v = uint8_t(rng() & 1);
  on[size_t(rng() % on.size())] = 1;  // never all dark
  Image p = Zeros(width, height);
  for (int y = 0; y < height; ++y)
    for (int x = 0; x < width; ++x)
      p(int64_t(y) * width + x, 0) = on[size_t((y + oy) / size) * size_t(tx) + size_t((x + ox) / size)];
  return p;
}

// Six cosines of up to 3 cycles per image side with random phases, mapped onto [0, 1].
Image SmoothPattern(int width, int height, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> uni(0.0, 1.0);
  struct Wave { double fx, fy, phase, amp; };
  std::vector<Wave> waves(6);
  for (Wave& w : waves) w = {3 * uni(rng), 3 * uni(rng) - 1.5, 2 * M_PI * uni(rng), 0.5 + uni(rng)};
  Image p = Zeros(width, height);
  for (int y = 0; y < height; ++y)
    for (int x = 0; x < width; ++x) {
      double v = 0;
      for (const Wave& w : waves)
        v += w.amp * std::cos(2 * M_PI * (w.fx * (x + 0.5) / width + w.fy * (y + 0.5) / height) + w.phase);
      p(int64_t(y) * width + x, 0) = v;
    }
  const double lo = p.minCoeff(), hi = p.maxCoeff();
  if (hi - lo > 1e-12)
    p = (p.array() - lo) / (hi - lo);
  else
    p.setConstant(0.5);
  return p;
}

int BlockSize(LightClass c) {
  switch (c) {
    case LightClass::kBlock2: return 2;
    case LightClass::kBlock4: return 4;
    case LightClass::kBlock8: return 8;
    case LightClass::kBlock16: return 16;
    default: return 0;
  }
}

ClassPattern Probe(LightClass c, int width, int height, std::mt19937_64& rng) {
  ClassPattern p;
  p.cls = c;
  switch (c) {
    case LightClass::kPoint: {
      const int64_t ray = int64_t(rng() % uint64_t(int64_t(width) * height));
      p.lit = Block{int(ray % width), int(ray / width), 1, 1};
      break;
    }
    case LightClass::kLine: {
      const int64_t k = int64_t(rng() % uint64_t(width + height));
      p.lit = k < height ? Block{0, int(k), width, 1} : Block{int(k - height), 0, 1, height};
      break;
    }
    case LightClass::kEdge: p.image = EdgePattern(width, height, rng); break;
    case LightClass::kSmooth: p.image = SmoothPattern(width, height, rng); break;
    case LightClass::kFloodlit: p.image = Image::Ones(int64_t(width) * height, 1); break;
    default: p.image = MosaicPattern(width, height, BlockSize(c), rng); break;
  }
  return p;
}

}  // namespace

const char* LightClassName(LightClass c) {
  const int i = int(c);
  return i >= 0 && i < kLightClassCount ? kNames[i] : "unknown";
}

LightClass ParseLightClass(const std::string& name) {
  std::string known;
  for (int i = 0; i < kLightClassCount; ++i) {
    if (name == kNames[i]) return LightClass(i);
    known += (i ? ", " : "") + std::string(kNames[i]);
  }
  throw std::invalid_argument("unknown class of light '" + name + "' (known: " + known + ")");
}

std::array<LightClass, kLightClassCount> AllLightClasses() {
  std::array<LightClass, kLightClassCount> all{};
  for (int i = 0; i < kLightClassCount; ++i) all[size_t(i)] = LightClass(i);
  return all;
}

bool IsBroad(LightClass c) { return BlockSize(c) > 0 || c == LightClass::kSmooth; }

Image ClassPattern::Rasterize(int width, int height) const {
  if (image.size() > 0) return image;
  Image p = Zeros(width, height);
  for (int y = lit.y; y < lit.y + lit.h; ++y)
    for (int x = lit.x; x < lit.x + lit.w; ++x) p(int64_t(y) * width + x, 0) = 1;
  return p;
}

void LightProbeOptions::Check() const {
  CheckOption(all_points_up_to >= 0, "all_points_up_to", ">= 0", all_points_up_to);
  CheckOption(point_samples >= 0, "point_samples", ">= 0", point_samples);
  CheckOption(all_lines_up_to >= 0, "all_lines_up_to", ">= 0", all_lines_up_to);
  CheckOption(edges >= 0, "edges", ">= 0", edges);
  CheckOption(blocks_per_scale >= 0, "blocks_per_scale", ">= 0", blocks_per_scale);
  CheckOption(smooth >= 0, "smooth", ">= 0", smooth);
}

std::vector<ClassPattern> LightProbes(int width, int height, const LightProbeOptions& o) {
  o.Check();
  if (width <= 0 || height <= 0) throw std::invalid_argument("light probes need a non-empty ray space");
  const int64_t n = int64_t(width) * height;
  std::mt19937_64 rng(o.seed);
  std::vector<ClassPattern> out;
  auto point = [&](int64_t ray) {
    ClassPattern p;
    p.cls = LightClass::kPoint;
    p.lit = Block{int(ray % width), int(ray / width), 1, 1};
    out.push_back(std::move(p));
  };
  if (n <= o.all_points_up_to) {
    for (int64_t r = 0; r < n; ++r) point(r);
  } else {
    std::vector<int64_t> rays;
    while (int64_t(rays.size()) < std::min<int64_t>(o.point_samples, n)) {
      const int64_t r = int64_t(rng() % uint64_t(n));
      if (std::find(rays.begin(), rays.end(), r) == rays.end()) rays.push_back(r);
    }
    std::sort(rays.begin(), rays.end());
    for (int64_t r : rays) point(r);
  }
  // Lines: rows 0..H-1 then columns 0..W-1, all of them or a random subset.
  std::vector<int> lines(size_t(width + height));
  std::iota(lines.begin(), lines.end(), 0);
  if (int(lines.size()) > o.all_lines_up_to) {
    std::shuffle(lines.begin(), lines.end(), rng);
    lines.resize(size_t(o.all_lines_up_to));
    std::sort(lines.begin(), lines.end());
  }
  for (int k : lines) {
    ClassPattern p;
    p.cls = LightClass::kLine;
    p.lit = k < height ? Block{0, k, width, 1} : Block{k - height, 0, 1, height};
    out.push_back(std::move(p));
  }
  for (int k = 0; k < o.edges; ++k) out.push_back(Probe(LightClass::kEdge, width, height, rng));
  for (LightClass c : {LightClass::kBlock2, LightClass::kBlock4, LightClass::kBlock8, LightClass::kBlock16})
    for (int k = 0; k < o.blocks_per_scale; ++k) out.push_back(Probe(c, width, height, rng));
  for (int k = 0; k < o.smooth; ++k) out.push_back(Probe(LightClass::kSmooth, width, height, rng));
  out.push_back(Probe(LightClass::kFloodlit, width, height, rng));
  return out;
}

std::vector<ClassPattern> DrawProbes(int width, int height, const std::vector<LightClass>& classes,
                                     int count, uint64_t seed) {
  if (width <= 0 || height <= 0) throw std::invalid_argument("light probes need a non-empty ray space");
  if (count < 0) throw std::invalid_argument("the number of probes must be >= 0");
  if (count > 0 && classes.empty()) throw std::invalid_argument("no class of light to draw probes from");
  std::mt19937_64 rng(seed);
  std::vector<ClassPattern> out;
  for (int k = 0; k < count; ++k) out.push_back(Probe(classes[size_t(k) % classes.size()], width, height, rng));
  return out;
}

ErrorReference ErrorReference::From(const Measurement& m, const LightProbeOptions& options,
                                    int near_radius) {
  return FromExact(m.width(), m.height(), m.channels(), [&m](const Image& p) { return m.Exact(p); },
                   options, near_radius);
}

ErrorReference ErrorReference::FromExact(int width, int height, int channels,
                                         const std::function<Image(const Image&)>& exact,
                                         const LightProbeOptions& options, int near_radius) {
  if (near_radius < 0) throw std::invalid_argument("near radius must be >= 0");
  ErrorReference ref;
  ref.width_ = width;
  ref.height_ = height;
  ref.channels_ = channels;
  ref.near_radius_ = near_radius;
  ref.probes_ = LightProbes(ref.width_, ref.height_, options);
  ref.all_points_ = int64_t(ref.width_) * ref.height_ <= options.all_points_up_to;
  ref.exact_.reserve(ref.probes_.size());
  for (const ClassPattern& p : ref.probes_) {
    const Image e = exact(p.Rasterize(ref.width_, ref.height_));
    if (e.rows() != int64_t(width) * height || e.cols() != channels)
      throw std::invalid_argument("the exact image of a probe has the wrong size");
    ref.exact_.push_back(e.cast<float>());
  }
  return ref;
}

ErrorByClass ErrorReference::Evaluate(const HierarchicalTensor& tensor, bool include_unresolved) const {
  if (!probes_.empty() &&
      (tensor.width() != width_ || tensor.height() != height_ || tensor.channels() != channels_))
    throw std::invalid_argument("the tensor's size does not match the error reference");
  return Evaluate([&](const Image& p) { return tensor.Render(p, include_unresolved); });
}

ErrorByClass ErrorReference::Evaluate(const std::function<Image(const Image& pattern)>& render) const {
  return Score([&](size_t k) { return render(probes_[k].Rasterize(width_, height_)); });
}

ErrorByClass ErrorReference::Evaluate(const std::vector<Eigen::MatrixXf>& images) const {
  if (images.size() != probes_.size())
    throw std::invalid_argument("one image per probe is needed to score a model");
  return Score([&](size_t k) { return Image(images[k].cast<double>()); });
}

ErrorByClass ErrorReference::Score(const std::function<Image(size_t probe)>& image_of) const {
  ErrorByClass out;
  for (int i = 0; i < kLightClassCount; ++i) out.classes[size_t(i)].cls = LightClass(i);
  if (probes_.empty()) return out;
  // A probe sees nothing, and is skipped, when its exact image is black or holds less than
  // 1e-6 of the energy (1e-3 of the norm) of its class's median probe: a ray in the dark
  // corner of a mirror view, whose relative error would say nothing about the tensor.
  std::array<double, kLightClassCount> black{};
  {
    std::array<std::vector<double>, kLightClassCount> energies;
    for (size_t k = 0; k < probes_.size(); ++k)
      energies[size_t(probes_[k].cls)].push_back(double(exact_[k].squaredNorm()));
    for (int i = 0; i < kLightClassCount; ++i) {
      std::vector<double>& e = energies[size_t(i)];
      if (e.empty()) continue;
      std::nth_element(e.begin(), e.begin() + e.size() / 2, e.end());
      black[size_t(i)] = 1e-6 * e[e.size() / 2];
    }
  }
  // The dim region: pixels whose exact floodlit value (brightest channel) is below 1e-3 of the
  // brightest pixel's, and that see light.
  std::vector<uint8_t> dim;
  for (size_t k = 0; k < probes_.size(); ++k) {
    if (probes_[k].cls != LightClass::kFloodlit) continue;
    const Eigen::VectorXf v = exact_[k].rowwise().maxCoeff();
    const float top = v.maxCoeff();
    dim.assign(size_t(v.size()), 0);
    for (Eigen::Index r = 0; r < v.size(); ++r) dim[size_t(r)] = v[r] > 0 && v[r] < 1e-3f * top;
    out.dim_pixels = std::count(dim.begin(), dim.end(), uint8_t(1));
    break;
  }
  double dim_sum2 = 0, bright_sum2 = 0;
  int64_t dim_count = 0, bright_count = 0;
  std::array<double, kLightClassCount> sum2{};
  double entry_num = 0, entry_den = 0, indirect_num = 0, indirect_den = 0;
  for (size_t k = 0; k < probes_.size(); ++k) {
    const ClassPattern& p = probes_[k];
    const Image approx = image_of(k);
    const Image exact = exact_[k].cast<double>();
    const double den = exact.squaredNorm();
    const Image diff = approx - exact;
    const double num = diff.squaredNorm();
    if (all_points_ && p.cls == LightClass::kPoint) {
      entry_num += num;
      entry_den += den;
      // Column (px, py) of T: entries within near_radius of it are direct light.
      for (int y = 0; y < height_; ++y)
        for (int x = 0; x < width_; ++x) {
          if (std::max(std::abs(x - p.lit.x), std::abs(y - p.lit.y)) <= near_radius_) continue;
          const int64_t r = int64_t(y) * width_ + x;
          indirect_num += diff.row(r).squaredNorm();
          indirect_den += exact.row(r).squaredNorm();
        }
    }
    if (out.dim_pixels > 0 && (IsBroad(p.cls) || p.cls == LightClass::kFloodlit)) {
      double dn = 0, dd = 0, bn = 0, bd = 0;
      for (Eigen::Index r = 0; r < exact.rows(); ++r) {
        (dim[size_t(r)] ? dn : bn) += diff.row(r).squaredNorm();
        (dim[size_t(r)] ? dd : bd) += exact.row(r).squaredNorm();
      }
      if (dd > 0) {
        dim_sum2 += dn / dd;
        ++dim_count;
      }
      if (bd > 0) {
        bright_sum2 += bn / bd;
        ++bright_count;
      }
    }
    ClassError& e = out.classes[size_t(p.cls)];
    if (!(den > 0) || den < black[size_t(p.cls)]) {
      ++e.skipped;
      continue;
    }
    const double rel = std::sqrt(num / den);
    ++e.patterns;
    sum2[size_t(p.cls)] += rel * rel;
    e.worst = std::max(e.worst, rel);
  }
  for (int i = 0; i < kLightClassCount; ++i) {
    ClassError& e = out.classes[size_t(i)];
    if (e.patterns == 0) continue;
    e.rms = std::sqrt(sum2[size_t(i)] / double(e.patterns));
    if (LightClass(i) != LightClass::kFloodlit) out.headline = std::max(out.headline, e.rms);
    if (IsBroad(LightClass(i))) out.broad = std::max(out.broad, e.rms);
  }
  // An all-dark scene: nothing to compare; a tensor that renders black there is exact.
  if (out.headline < 0) {
    double stray = 0;
    for (size_t k = 0; k < probes_.size(); ++k)
      stray += image_of(k).squaredNorm();
    out.headline = stray == 0 ? 0.0 : 1.0;
  }
  if (dim_count > 0) out.dim = std::sqrt(dim_sum2 / double(dim_count));
  if (bright_count > 0) out.bright = std::sqrt(bright_sum2 / double(bright_count));
  if (all_points_ && entry_den > 0) {
    out.entrywise = std::sqrt(entry_num / entry_den);
    if (indirect_den > 0) out.indirect = std::sqrt(indirect_num / indirect_den);
  }
  return out;
}

}  // namespace sp::core
