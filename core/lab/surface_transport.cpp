#include "core/lab/surface_transport.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <glm/geometric.hpp>
#include <glm/vec4.hpp>
#include <limits>
#include <map>
#include <stdexcept>
#include <thread>
#include <tuple>
#include <unordered_map>
#include <utility>

namespace sp::core {

namespace {

constexpr double kPi = 3.14159265358979323846;

// Channel c of an RGB quantity; the grey channel is the mean of the three.
double Channel(const glm::dvec3& v, int c, int channels) {
  return channels == 1 ? (v.x + v.y + v.z) / 3 : v[c];
}

// One traced sub-sample of a ray: where its share of the ray's flux lands.
struct Sample {
  int32_t ray;
  int32_t surface;
  int32_t view;  // dense view id (tile x mirror path)
  glm::dvec2 uv;
  glm::dvec3 point;
  double flux;        // share of the ray's flux: mirror weights / sub-samples
  double beam;        // beam width at the hit, scene units
  glm::dvec3 albedo;  // diffuse albedo where it lands
};

uint64_t GridKey(int surface, int iu, int iv) {
  return (static_cast<uint64_t>(surface) << 40) | (static_cast<uint64_t>(iu) << 20) |
         static_cast<uint64_t>(iv);
}

int GridIndex(double u, int n) { return std::clamp(static_cast<int>(u * n), 0, n - 1); }

int GridCount(double extent, double size) {
  return std::clamp(static_cast<int>(std::ceil(extent / size - 1e-9)), 1, (1 << 20) - 1);
}

double Median(std::vector<double> v) {
  if (v.empty()) return 0;
  const auto mid = v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2);
  std::nth_element(v.begin(), mid, v.end());
  return *mid;
}

}  // namespace

double TransportSummary::ColumnSumBound() const {
  const double direct = irradiance_gain * (gain_max + (views - 1) * albedo_max);
  const double bounce = albedo_max * albedo_max * interreflection_max;
  return scale * (1 + ghost) / kPi * (direct + bounce + subsurface_max);
}

SurfaceTransport::SurfaceTransport(SceneSetup setup, const SceneOptions& options)
    : name_(setup.name), description_(setup.description) {
  options.Check();
  width_ = options.width;
  height_ = options.height;
  channels_ = options.channels;
  scale_ = setup.scale;
  ghost_ = setup.ghost;
  psf_taps_ = GaussianTaps(options.psf_sigma_px);
  Build(setup, options);
}

// What tracing the rays (the first step of Build) hands to the later steps.
struct SurfaceTransport::Traced {
  std::vector<Sample> samples;
  size_t views = 0;                               // distinct views (tile x mirror path) hit
  std::map<int, int> object_ids;                  // Surface::object -> objects_ index
  std::vector<std::vector<double>> object_beams;  // per translucent object: beams at its hits
  double median_beam = 0;                         // over all samples, scene units
};

void SurfaceTransport::Build(const SceneSetup& setup, const SceneOptions& options) {
  const RayRig rig(width_, height_, setup.views);
  summary_.scale = scale_;
  summary_.ghost = ghost_;
  const double a_ref = rig.reference_area();
  const Traced traced = TraceRays(setup, options, rig);
  BuildCrossView(setup, a_ref, traced);
  BuildInterreflection(setup, options, a_ref, traced);
  BuildSubsurface(setup, traced);
  if (ghost_ > 0) lens_ghost_ = LensGhost(width_, height_);
}

// 1. Trace S x S sub-samples per ray; accumulate the direct diagonal and the subsurface weights.
SurfaceTransport::Traced SurfaceTransport::TraceRays(const SceneSetup& setup,
                                                     const SceneOptions& options,
                                                     const RayRig& rig) {
  const int W = width_, H = height_, C = channels_, S = options.supersampling;
  const int64_t n = static_cast<int64_t>(W) * H;
  const SceneGeometry& geometry = setup.geometry;
  const std::vector<Surface>& surfaces = geometry.surfaces();
  const double a_ref = rig.reference_area();
  TransportSummary& sm = summary_;
  direct_ = Image::Zero(n, C);
  Image t2 = Image::Zero(n, C);
  object_of_ray_.assign(static_cast<size_t>(n), -1);
  Traced traced;
  std::vector<Sample>& samples = traced.samples;
  samples.reserve(static_cast<size_t>(n) * static_cast<size_t>(S * S));
  std::map<int64_t, int> view_ids;
  std::map<int, int>& object_ids = traced.object_ids;
  std::vector<std::vector<double>>& object_beams = traced.object_beams;
  const double sub = 1.0 / (S * S);
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < W; ++x) {
      const int v = rig.ViewOf(x, y);
      if (v < 0) continue;
      const int64_t ray = static_cast<int64_t>(y) * W + x;
      for (int sy = 0; sy < S; ++sy)
        for (int sx = 0; sx < S; ++sx) {
          const std::optional<PathHit> ph =
              geometry.Trace(rig.Generate(v, x, y, (sx + 0.5) / S, (sy + 0.5) / S));
          if (!ph) continue;
          const Surface& s = surfaces[static_cast<size_t>(ph->hit.surface)];
          const glm::dvec2 st = ph->hit.uv * s.extent();
          const glm::dvec3 albedo = s.material.albedo(st);
          const glm::dvec3 retro = s.material.retro ? s.material.retro(st) : glm::dvec3(0);
          const double beam = rig.BeamWidth(v, ph->distance);
          const double q = a_ref / (beam * beam);
          const double w = ph->weight * setup.views[static_cast<size_t>(v)].weight;
          const double cosine = std::max(0.0, ph->cosine);
          for (int c = 0; c < C; ++c) {
            const double a = Channel(albedo, c, C), g = Channel(retro, c, C);
            direct_(ray, c) += w * w * q * (a * cosine + g) * sub / kPi;
            sm.gain_max = std::max(sm.gain_max, a + g);
            sm.albedo_max = std::max(sm.albedo_max, a);
          }
          sm.irradiance_gain = std::max(sm.irradiance_gain, q);
          if (s.material.translucent()) {
            auto [it, fresh] = object_ids.emplace(s.object, static_cast<int>(object_ids.size()));
            if (fresh) object_beams.emplace_back();
            int32_t& label = object_of_ray_[static_cast<size_t>(ray)];
            if (label < 0) label = it->second;
            if (label == it->second) {
              for (int c = 0; c < C; ++c)
                t2(ray, c) += w * w * q * cosine * Channel(s.material.subsurface, c, C) * sub;
              object_beams[static_cast<size_t>(label)].push_back(beam);
            }
          }
          const int64_t view_key =
              static_cast<int64_t>(v) * (static_cast<int64_t>(surfaces.size()) + 1) +
              ph->mirror_path;
          const int view =
              view_ids.emplace(view_key, static_cast<int>(view_ids.size())).first->second;
          samples.push_back({static_cast<int32_t>(ray), ph->hit.surface, view, ph->hit.uv,
                             ph->hit.point, w * sub, beam, albedo});
        }
    }
  sm.views = std::max<int>(1, static_cast<int>(view_ids.size()));
  subsurface_t_ = t2.cwiseSqrt();
  sm.subsurface_max = t2.size() ? t2.maxCoeff() : 0;
  std::vector<double> beams(samples.size());
  for (size_t k = 0; k < samples.size(); ++k) beams[k] = samples[k].beam;
  traced.median_beam = Median(beams);
  traced.views = view_ids.size();
  return traced;
}

// 2. Transport between views through fine surface cells (only when several views exist).
void SurfaceTransport::BuildCrossView(const SceneSetup& setup, double a_ref, const Traced& traced) {
  cell_begin_.assign(1, 0);
  if (traced.views <= 1) return;
  const int C = channels_;
  const std::vector<Surface>& surfaces = setup.geometry.surfaces();
  const std::vector<Sample>& samples = traced.samples;
  TransportSummary& sm = summary_;
  const double h = traced.median_beam;
  std::unordered_map<uint64_t, int32_t> index;
  struct Raw {
    int32_t cell, view, ray;
    double flux;
  };
  std::vector<Raw> raw;
  raw.reserve(samples.size());
  std::vector<double> cell_area, cell_flux;
  std::vector<glm::dvec3> cell_albedo;
  for (const Sample& s : samples) {
    const Surface& surf = surfaces[static_cast<size_t>(s.surface)];
    const glm::dvec2 ext = surf.extent();
    const int nu = GridCount(ext.x, h), nv = GridCount(ext.y, h);
    const int iu = GridIndex(s.uv.x, nu), iv = GridIndex(s.uv.y, nv);
    auto [it, fresh] =
        index.emplace(GridKey(s.surface, iu, iv), static_cast<int32_t>(cell_area.size()));
    if (fresh) {
      cell_area.push_back(
          surf.Area({static_cast<double>(iu) / nu, static_cast<double>(iv) / nv},
                    {static_cast<double>(iu + 1) / nu, static_cast<double>(iv + 1) / nv}));
      cell_flux.push_back(0);
      cell_albedo.emplace_back(0);
    }
    cell_flux[static_cast<size_t>(it->second)] += s.flux;
    cell_albedo[static_cast<size_t>(it->second)] += s.flux * s.albedo;
    raw.push_back({it->second, s.view, s.ray, s.flux});
  }
  std::sort(raw.begin(), raw.end(), [](const Raw& a, const Raw& b) {
    return std::tie(a.cell, a.view, a.ray) < std::tie(b.cell, b.view, b.ray);
  });
  const size_t cells = cell_area.size();
  cell_begin_.assign(cells + 1, 0);
  cell_gain_ = Eigen::MatrixXd::Zero(static_cast<int64_t>(cells), C);
  std::vector<double> coverage(cells, 0);  // max over views of the flux share landing in the cell
  for (size_t k = 0; k < raw.size();) {
    const Raw& r = raw[k];
    double per_view = 0;
    size_t e = k;
    for (; e < raw.size() && raw[e].cell == r.cell && raw[e].view == r.view; ++e)
      per_view += raw[e].flux;
    coverage[static_cast<size_t>(r.cell)] =
        std::max(coverage[static_cast<size_t>(r.cell)], per_view);
    // Merge the sub-samples of one ray.
    for (size_t j = k; j < e;) {
      CellEntry ce{raw[j].ray, raw[j].view, 0};
      for (; j < e && raw[j].ray == ce.ray; ++j) ce.flux += raw[j].flux;
      cell_entries_.push_back(ce);
      ++cell_begin_[static_cast<size_t>(r.cell) + 1];
    }
    k = e;
  }
  for (size_t c = 0; c < cells; ++c) cell_begin_[c + 1] += cell_begin_[c];
  for (size_t c = 0; c < cells; ++c) {
    // A cell hit by more sub-samples of one view than its area holds (sampling) is widened, so
    // that no view gathers more than q_max from it: this keeps the energy bound exact.
    const double area = std::max(cell_area[c], a_ref * coverage[c] / sm.irradiance_gain);
    const glm::dvec3 albedo = cell_albedo[c] / cell_flux[c];
    for (int ch = 0; ch < C; ++ch)
      cell_gain_(static_cast<int64_t>(c), ch) = a_ref * Channel(albedo, ch, C) / (kPi * area);
  }
  sm.cells = static_cast<int64_t>(cells);
}

// 3. One diffuse bounce between coarse patches.
void SurfaceTransport::BuildInterreflection(const SceneSetup& setup, const SceneOptions& options,
                                            double a_ref, const Traced& traced) {
  if (!setup.interreflection || traced.samples.empty()) return;
  const int C = channels_;
  const SceneGeometry& geometry = setup.geometry;
  const std::vector<Surface>& surfaces = geometry.surfaces();
  const std::vector<Sample>& samples = traced.samples;
  TransportSummary& sm = summary_;
  // Patch side from the area that rays reach, so that at most max_patches are hit.
  std::vector<glm::dvec4> box(surfaces.size(), glm::dvec4(1, 1, 0, 0));  // u0, v0, u1, v1
  for (const Sample& s : samples) {
    glm::dvec4& b = box[static_cast<size_t>(s.surface)];
    b = {std::min(b.x, s.uv.x), std::min(b.y, s.uv.y), std::max(b.z, s.uv.x),
         std::max(b.w, s.uv.y)};
  }
  double hit_area = 0;
  for (size_t k = 0; k < surfaces.size(); ++k)
    if (box[k].z >= box[k].x) {
      const glm::dvec2 ext = surfaces[k].extent();
      hit_area +=
          std::max(box[k].z - box[k].x, 1e-6) * ext.x * std::max(box[k].w - box[k].y, 1e-6) * ext.y;
    }
  double h = std::max(std::sqrt(hit_area / options.max_patches), traced.median_beam);
  double max_extent = 0;
  for (const Surface& surf : surfaces)
    max_extent = std::max({max_extent, surf.extent().x, surf.extent().y});
  std::unordered_map<uint64_t, int32_t> index;
  std::vector<int32_t> patch_of(samples.size());
  std::vector<glm::ivec3> patch_cell;  // surface, iu, iv
  for (;;) {
    index.clear();
    patch_cell.clear();
    for (size_t k = 0; k < samples.size(); ++k) {
      const Sample& s = samples[k];
      const glm::dvec2 ext = surfaces[static_cast<size_t>(s.surface)].extent();
      const int nu = GridCount(ext.x, h), nv = GridCount(ext.y, h);
      const int iu = GridIndex(s.uv.x, nu), iv = GridIndex(s.uv.y, nv);
      auto [it, fresh] =
          index.emplace(GridKey(s.surface, iu, iv), static_cast<int32_t>(patch_cell.size()));
      if (fresh) patch_cell.emplace_back(s.surface, iu, iv);
      patch_of[k] = it->second;
    }
    // Stop when within budget, or when every surface is already a single patch.
    if (static_cast<int>(patch_cell.size()) <= options.max_patches || h > 4 * max_extent) break;
    h *= 1.15;
  }
  const size_t np = patch_cell.size();
  std::vector<double> flux(np, 0);
  std::vector<glm::dvec3> centroid(np, glm::dvec3(0)), normal(np);
  std::vector<double> area(np);
  struct Raw {
    int32_t ray, patch;
    double weight[3];
  };
  std::vector<Raw> raw;
  raw.reserve(samples.size());
  for (size_t k = 0; k < samples.size(); ++k) {
    const Sample& s = samples[k];
    const auto p = static_cast<size_t>(patch_of[k]);
    flux[p] += s.flux;
    centroid[p] += s.flux * s.point;
    Raw r{s.ray, patch_of[k], {0, 0, 0}};
    for (int c = 0; c < C; ++c) r.weight[c] = s.flux * Channel(s.albedo, c, C);
    raw.push_back(r);
  }
  for (size_t p = 0; p < np; ++p) {
    const Surface& surf = surfaces[static_cast<size_t>(patch_cell[p].x)];
    const glm::dvec2 ext = surf.extent();
    const int nu = GridCount(ext.x, h), nv = GridCount(ext.y, h);
    const int iu = patch_cell[p].y, iv = patch_cell[p].z;
    area[p] = surf.Area({static_cast<double>(iu) / nu, static_cast<double>(iv) / nv},
                        {static_cast<double>(iu + 1) / nu, static_cast<double>(iv + 1) / nv});
    centroid[p] /= flux[p];
    if (surf.shape == Surface::Shape::kQuad) {
      normal[p] = surf.Normal({0, 0});
    } else {  // the mean of points on a sphere lies inside it: put it back on the surface
      normal[p] = glm::normalize(centroid[p] - surf.origin);
      centroid[p] = surf.origin + surf.radius * normal[p];
    }
  }
  std::sort(raw.begin(), raw.end(), [](const Raw& a, const Raw& b) {
    return std::tie(a.ray, a.patch) < std::tie(b.ray, b.patch);
  });
  for (size_t k = 0; k < raw.size();) {
    PatchEntry e{raw[k].ray, raw[k].patch, {0, 0, 0}};
    double acc[3] = {0, 0, 0};
    for (; k < raw.size() && raw[k].ray == e.ray && raw[k].patch == e.patch; ++k)
      for (int c = 0; c < 3; ++c) acc[c] += raw[k].weight[c];
    for (int c = 0; c < 3; ++c) e.weight[c] = static_cast<float>(acc[c]);
    patch_entries_.push_back(e);
  }
  // The kernel V cos cos / (pi r^2), r^2 clamped from below by the mean patch area (the
  // singularity at a crease), rows split over threads (each pair belongs to its lower row).
  kernel_ = Eigen::MatrixXf::Zero(static_cast<int64_t>(np), static_cast<int64_t>(np));
  const unsigned threads = std::max(1u, std::min(8u, std::thread::hardware_concurrency()));
  std::vector<std::vector<double>> ff(threads, std::vector<double>(np, 0)), ir(ff);
  std::vector<int64_t> nonzero(threads, 0);
  const double lift = 1e-3 * h;  // off the surfaces, for the visibility rays
  auto work = [&](unsigned t) {
    for (size_t x = t; x < np; x += threads)
      for (size_t y = x + 1; y < np; ++y) {
        const glm::dvec3 d = centroid[y] - centroid[x];
        const double r2 = glm::dot(d, d);
        if (r2 <= 0) continue;
        const double r = std::sqrt(r2);
        const double cx = glm::dot(normal[x], d) / r, cy = -glm::dot(normal[y], d) / r;
        if (cx <= 0 || cy <= 0) continue;
        if (geometry.Occluded(centroid[x] + lift * normal[x], centroid[y] + lift * normal[y], 1e-9))
          continue;
        const double k = cx * cy / (kPi * std::max(r2, 0.5 * (area[x] + area[y])));
        const auto f = static_cast<float>(a_ref / kPi * k);
        kernel_(static_cast<int64_t>(x), static_cast<int64_t>(y)) = f;
        kernel_(static_cast<int64_t>(y), static_cast<int64_t>(x)) = f;
        ff[t][y] += k * area[x];
        ff[t][x] += k * area[y];
        ir[t][y] += k * a_ref * flux[x];
        ir[t][x] += k * a_ref * flux[y];
        ++nonzero[t];
      }
  };
  std::vector<std::thread> pool;
  for (unsigned t = 1; t < threads; ++t) pool.emplace_back(work, t);
  work(0);
  for (std::thread& th : pool) th.join();
  int64_t pairs = 0;
  for (unsigned t = 0; t < threads; ++t) {
    pairs += nonzero[t];
    for (size_t p = 0; p < np; ++p) {
      if (t > 0) {
        ff[0][p] += ff[t][p];
        ir[0][p] += ir[t][p];
      }
    }
  }
  for (size_t p = 0; p < np; ++p) {
    sm.form_factor_max = std::max(sm.form_factor_max, ff[0][p]);
    sm.interreflection_max = std::max(sm.interreflection_max, ir[0][p]);
  }
  if (pairs == 0) {  // nothing sees anything else (a single plane): drop the term
    patch_entries_.clear();
    kernel_.resize(0, 0);
  } else {
    sm.patches = static_cast<int64_t>(np);
    sm.patch_size = h;
  }
}

// 4. Translucent objects: Gaussian lobes in pixels of the object's own beam width.
void SurfaceTransport::BuildSubsurface(const SceneSetup& setup, const Traced& traced) {
  const int W = width_, H = height_;
  const int64_t n = static_cast<int64_t>(W) * H;
  const std::vector<Surface>& surfaces = setup.geometry.surfaces();
  const std::map<int, int>& object_ids = traced.object_ids;
  const std::vector<std::vector<double>>& object_beams = traced.object_beams;
  objects_.resize(object_ids.size());
  for (auto& o : objects_) o.rect = {W, H, 0, 0};
  std::vector<glm::ivec4> bounds(objects_.size(), glm::ivec4(W, H, -1, -1));
  for (int64_t ray = 0; ray < n; ++ray) {
    const int32_t o = object_of_ray_[static_cast<size_t>(ray)];
    if (o < 0) continue;
    const int x = static_cast<int>(ray % W), y = static_cast<int>(ray / W);
    glm::ivec4& b = bounds[static_cast<size_t>(o)];
    b = {std::min(b.x, x), std::min(b.y, y), std::max(b.z, x), std::max(b.w, y)};
  }
  for (const auto& [object, o] : object_ids) {
    const Surface* surf = nullptr;
    for (const Surface& s : surfaces)
      if (s.object == object && s.material.translucent()) surf = &s;
    assert(surf != nullptr);  // objects are numbered from translucent surfaces only
    TranslucentObject& obj = objects_[static_cast<size_t>(o)];
    const glm::ivec4& b = bounds[static_cast<size_t>(o)];
    obj.rect = {b.x, b.y, b.z - b.x + 1, b.w - b.y + 1};
    const double beam = Median(object_beams[static_cast<size_t>(o)]);
    for (int k = 0; k < 3; ++k) {
      if (!(surf->material.subsurface_weight[k] > 0)) continue;
      obj.taps.push_back(GaussianTaps(surf->material.subsurface_sigma[k] / beam));
      obj.lobe_weight.push_back(surf->material.subsurface_weight[k]);
    }
  }
}

Image SurfaceTransport::Apply(const Image& pattern) const {
  const int64_t n = rays();
  if (pattern.rows() != n || (pattern.cols() != 1 && pattern.cols() != channels_))
    throw std::invalid_argument("scene '" + name_ + "': a pattern must be " + std::to_string(n) +
                                " x 1 or " + std::to_string(n) + " x " + std::to_string(channels_) +
                                ", got " + std::to_string(pattern.rows()) + " x " +
                                std::to_string(pattern.cols()));
  if (!AllFinite(pattern))
    throw std::invalid_argument("scene '" + name_ + "': the pattern holds NaN or infinite values");
  Image q(n, channels_);
  for (int c = 0; c < channels_; ++c) q.col(c) = pattern.col(pattern.cols() == 1 ? 0 : c);
  BlurImage(q, width_, height_, psf_taps_);
  Image out = direct_.cwiseProduct(q);
  if (!cell_entries_.empty()) AddCrossView(q, out);
  if (!patch_entries_.empty()) AddInterreflection(q, out);
  if (!objects_.empty()) AddSubsurface(q, out);
  BlurImage(out, width_, height_, psf_taps_);
  if (ghost_ > 0) lens_ghost_.AddTo(out, ghost_);
  if (scale_ != 1) out *= scale_;
  return out;
}

void SurfaceTransport::AddCrossView(const Image& q, Image& out) const {
  const size_t cells = cell_begin_.size() - 1;
  for (size_t cell = 0; cell < cells; ++cell) {
    const auto b = static_cast<size_t>(cell_begin_[cell]),
               e = static_cast<size_t>(cell_begin_[cell + 1]);
    for (int c = 0; c < channels_; ++c) {
      double total = 0;
      for (size_t k = b; k < e; ++k) total += cell_entries_[k].flux * q(cell_entries_[k].ray, c);
      if (total == 0) continue;
      const double gain = cell_gain_(static_cast<int64_t>(cell), c);
      // Light from other views only: the total minus the own view's share.
      for (size_t k = b; k < e;) {
        size_t g = k;
        double own = 0;
        for (; g < e && cell_entries_[g].view == cell_entries_[k].view; ++g)
          own += cell_entries_[g].flux * q(cell_entries_[g].ray, c);
        for (; k < g; ++k)
          out(cell_entries_[k].ray, c) += gain * cell_entries_[k].flux * (total - own);
      }
    }
  }
}

void SurfaceTransport::AddInterreflection(const Image& q, Image& out) const {
  const int64_t np = kernel_.rows();
  Eigen::MatrixXd g = Eigen::MatrixXd::Zero(np, channels_);
  for (const PatchEntry& e : patch_entries_)
    for (int c = 0; c < channels_; ++c)
      g(e.patch, c) += static_cast<double>(e.weight[c]) * q(e.ray, c);
  const Eigen::MatrixXf gf = g.cast<float>();
  std::vector<int64_t> lit;
  for (int64_t p = 0; p < np; ++p)
    if (gf.row(p).cwiseAbs().maxCoeff() > 0) lit.push_back(p);
  Eigen::MatrixXf hf(np, channels_);
  if (static_cast<int64_t>(lit.size()) * 8 < np) {  // a sparse pattern: only the lit columns
    hf.setZero();
    for (int64_t p : lit) hf.noalias() += kernel_.col(p) * gf.row(p);
  } else {
    hf.noalias() = kernel_ * gf;
  }
  for (const PatchEntry& e : patch_entries_)
    for (int c = 0; c < channels_; ++c)
      out(e.ray, c) += static_cast<double>(e.weight[c]) * static_cast<double>(hf(e.patch, c));
}

void SurfaceTransport::AddSubsurface(const Image& q, Image& out) const {
  for (size_t o = 0; o < objects_.size(); ++o) {
    const TranslucentObject& obj = objects_[o];
    const PixelRect& r = obj.rect;
    const auto size = static_cast<size_t>(r.w) * static_cast<size_t>(r.h);
    std::vector<double> in(size), lobe(size), acc(size);
    auto ray_of = [&](int lx, int ly) {
      return static_cast<int64_t>(r.y0 + ly) * width_ + r.x0 + lx;
    };
    for (int c = 0; c < channels_; ++c) {
      bool any = false;
      for (int ly = 0; ly < r.h; ++ly)
        for (int lx = 0; lx < r.w; ++lx) {
          const int64_t ray = ray_of(lx, ly);
          const bool mine = object_of_ray_[static_cast<size_t>(ray)] == static_cast<int32_t>(o);
          const double v = mine ? subsurface_t_(ray, c) * q(ray, c) : 0.0;
          in[static_cast<size_t>(ly) * static_cast<size_t>(r.w) + static_cast<size_t>(lx)] = v;
          any = any || v != 0;
        }
      if (!any) continue;
      std::fill(acc.begin(), acc.end(), 0.0);
      for (size_t k = 0; k < obj.taps.size(); ++k) {
        lobe = in;
        BlurRect(lobe.data(), r.w, {0, 0, r.w, r.h}, obj.taps[k]);
        for (size_t i = 0; i < size; ++i) acc[i] += obj.lobe_weight[k] * lobe[i];
      }
      for (int ly = 0; ly < r.h; ++ly)
        for (int lx = 0; lx < r.w; ++lx) {
          const int64_t ray = ray_of(lx, ly);
          if (object_of_ray_[static_cast<size_t>(ray)] != static_cast<int32_t>(o)) continue;
          out(ray, c) +=
              subsurface_t_(ray, c) / kPi *
              acc[static_cast<size_t>(ly) * static_cast<size_t>(r.w) + static_cast<size_t>(lx)];
        }
    }
  }
}

}  // namespace sp::core
