#include "app/cli/scene_source.h"

#include <cstdio>
#include <filesystem>
#include <stdexcept>

#include "core/io/npy.h"
#include "core/lab/dense_scenes.h"

namespace sp::app {

void ParseSize(const std::string& text, int* width, int* height) {
  int w = 0, h = 0;
  char x = 0, extra = 0;
  if (std::sscanf(text.c_str(), "%d%c%d%c", &w, &x, &h, &extra) != 3 || (x != 'x' && x != 'X') ||
      w < 1 || h < 1) {
    throw std::runtime_error("--size '" + text + "' is not of the form WxH with W, H >= 1");
  }
  *width = w;
  *height = h;
}

static bool EndsWith(const std::string& s, const std::string& suffix) {
  return s.size() >= suffix.size() && s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

core::DenseTransport LoadScene(const SceneSpec& spec) {
  int w = spec.width, h = spec.height;
  if (!spec.size.empty()) ParseSize(spec.size, &w, &h);
  if (EndsWith(spec.scene, ".npy")) {
    if (w < 1 || h < 1)
      throw std::runtime_error(spec.scene + ": give the ray image size with --width W --height H (or --size WxH)");
    return core::ReadNpyTransport(spec.scene, w, h);
  }
  core::DenseSceneOptions o;
  o.width = w > 0 ? w : 32;
  o.height = h > 0 ? h : 32;
  try {
    return core::MakeDenseScene(spec.scene, o);
  } catch (const std::invalid_argument& e) {
    std::string names;
    for (const auto& n : core::DenseSceneNames()) names += " " + n;
    throw std::runtime_error(std::string(e.what()) + " (a scene is a .npy file or one of:" + names + ")");
  }
}

std::vector<std::string> BuiltInSceneNames() { return core::DenseSceneNames(); }

std::function<std::unique_ptr<core::Measurement>()> MeasurementFactory(const SceneSpec& spec,
                                                                        double noise_relative,
                                                                        uint64_t seed) {
  auto t = std::make_shared<core::DenseTransport>(LoadScene(spec));
  EnsureSymmetric(*t, spec.scene, 1e-5, false);
  core::DenseMeasurementOptions mo;
  mo.seed = seed;
  mo.noise_sigma = noise_relative * core::DenseMeasurement(*t, {}).Exact(core::Image::Ones(t->rays(), 1)).maxCoeff();
  return [t, mo] { return std::make_unique<core::DenseMeasurement>(*t, mo); };
}

void EnsureSymmetric(core::DenseTransport& t, const std::string& name, double tolerance,
                     bool symmetrize) {
  const auto a = t.MeasureAsymmetry();
  if (a.worst <= tolerance * a.max_abs) return;
  char buf[512];
  std::snprintf(buf, sizeof buf,
                "%s is not symmetric: |T[%lld][%lld] - T[%lld][%lld]| = %.6g in channel %d (rays %lld = "
                "pixel (%lld, %lld) and %lld = pixel (%lld, %lld)), %.3g of max |T| = %.6g, above the "
                "tolerance %.3g",
                name.c_str(), static_cast<long long>(a.i), static_cast<long long>(a.j),
                static_cast<long long>(a.j), static_cast<long long>(a.i), a.worst, a.channel,
                static_cast<long long>(a.i), static_cast<long long>(a.i % t.width),
                static_cast<long long>(a.i / t.width), static_cast<long long>(a.j),
                static_cast<long long>(a.j % t.width), static_cast<long long>(a.j / t.width),
                a.max_abs > 0 ? a.worst / a.max_abs : 0.0, a.max_abs, tolerance);
  if (!symmetrize) throw std::runtime_error(std::string(buf) + "; pass --symmetrize to use (T + T^T) / 2");
  std::fprintf(stderr, "warning: %s; using (T + T^T) / 2 as asked by --symmetrize\n", buf);
  t.Symmetrize();
}

void CheckWritable(const std::string& path, const std::string& what) {
  if (path.empty()) return;
  const std::filesystem::path p(path);
  const std::filesystem::path dir = p.has_parent_path() ? p.parent_path() : ".";
  std::error_code ec;
  if (!std::filesystem::is_directory(dir, ec))
    throw std::runtime_error(what + " '" + path + "': the directory '" + dir.string() + "' does not exist");
}

}  // namespace sp::app
