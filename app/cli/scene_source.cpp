#include "app/cli/scene_source.h"

#include <cstdio>
#include <filesystem>
#include <stdexcept>

#include "core/io/npy.h"
#include "core/lab/scenes.h"
#include "core/lab/virtual_lab.h"

namespace sp::app {

bool HasExtension(const std::string& path, const std::string& extension) {
  return path.size() > extension.size() &&
         path.compare(path.size() - extension.size(), extension.size(), extension) == 0;
}

bool IsNpy(const std::string& s) { return HasExtension(s, ".npy"); }

void ParseSize(const std::string& text, int* width, int* height, const std::string& option) {
  int w = 0, h = 0;
  char x = 0, extra = 0;
  if (std::sscanf(text.c_str(), "%d%c%d%c", &w, &x, &h, &extra) != 3 || (x != 'x' && x != 'X') ||
      w < 1 || h < 1) {
    throw std::runtime_error(option + " '" + text + "' is not of the form WxH with W, H >= 1 (for example 32x32)");
  }
  *width = w;
  *height = h;
}

std::vector<std::string> BuiltInSceneNames() {
  std::vector<std::string> names;
  for (const auto& s : core::SceneCatalog()) names.push_back(s.name);
  return names;
}

namespace {

void Size(const SceneSpec& spec, int* w, int* h) {
  *w = spec.width;
  *h = spec.height;
  if (!spec.size.empty()) ParseSize(spec.size, w, h);
}

std::shared_ptr<const core::SceneTransport> BuildScene(const SceneSpec& spec) {
  int w = 0, h = 0;
  Size(spec, &w, &h);
  core::SceneOptions o;
  if (w > 0) o.width = w;
  if (h > 0) o.height = h;
  o.channels = spec.channels;
  try {
    return core::MakeScene(spec.scene, o);
  } catch (const std::invalid_argument& e) {
    throw std::runtime_error(std::string(e.what()) + " (a scene is a .npy file or a built-in name: see `symphoto-cli scenes`)");
  }
}

}  // namespace

std::function<std::unique_ptr<core::Measurement>()> MeasurementFactory(
    const SceneSpec& spec, const DenseNoise& noise, uint64_t seed,
    const std::function<void(const std::string&)>& log) {
  if (!IsNpy(spec.scene)) {
    if (noise.sigma > 0 || noise.relative > 0 || noise.symmetrize)
      throw std::runtime_error("--scene " + spec.scene + " is measured through the virtual lab's camera, whose "
                               "model sets the noise: --noise-sigma, --noise-relative and --symmetrize apply "
                               "to .npy files only");
    std::shared_ptr<const core::SceneTransport> scene = BuildScene(spec);
    return [scene, seed] { return std::make_unique<core::VirtualLab>(scene, core::CameraModelOptions{}, seed); };
  }
  int w = 0, h = 0;
  Size(spec, &w, &h);
  if (w < 1 || h < 1)
    throw std::runtime_error(spec.scene + ": give the ray image size with --width W --height H (or --size WxH)");
  CheckReadable(spec.scene, "--scene");
  auto t = std::make_shared<core::DenseTransport>(core::ReadNpyTransport(spec.scene, w, h));
  EnsureSymmetric(*t, spec.scene, noise.symmetry_tolerance, noise.symmetrize);
  core::DenseMeasurementOptions mo;
  mo.seed = seed;
  mo.noise_sigma = noise.sigma;
  if (noise.relative > 0) {
    const double flood_max = core::DenseMeasurement(*t, {}).Exact(core::Image::Ones(t->rays(), 1)).maxCoeff();
    mo.noise_sigma = noise.relative * flood_max;
    if (log) {
      char buf[200];
      std::snprintf(buf, sizeof buf, "noise sigma %.6g (%.3g of the brightest floodlit pixel, %.6g)",
                    mo.noise_sigma, noise.relative, flood_max);
      log(buf);
    }
  }
  try {
    mo.Check();
  } catch (const std::invalid_argument& e) {
    throw std::runtime_error(std::string("--noise-sigma: ") + e.what());
  }
  return [t, mo] { return std::make_unique<core::DenseMeasurement>(*t, mo); };
}

void EnsureSymmetric(core::DenseTransport& t, const std::string& name, double tolerance,
                     bool symmetrize) {
  const std::string why = core::AsymmetryText(t, name, tolerance);
  if (why.empty()) return;
  if (!symmetrize) throw std::runtime_error(why + "; pass --symmetrize to use (T + T^T) / 2");
  std::fprintf(stderr, "warning: %s; using (T + T^T) / 2 as asked by --symmetrize\n", why.c_str());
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

void CheckReadable(const std::string& path, const std::string& option) {
  std::error_code ec;
  const std::filesystem::file_status st = std::filesystem::status(path, ec);
  if (!std::filesystem::exists(st))
    throw std::runtime_error(option + " '" + path + "': no such file");
  if (std::filesystem::is_directory(st))
    throw std::runtime_error(option + " '" + path + "': is a directory, not a file");
  if (std::FILE* f = std::fopen(path.c_str(), "rb")) {
    std::fclose(f);
  } else {
    throw std::runtime_error(option + " '" + path + "': cannot be read (permissions?)");
  }
}

}  // namespace sp::app
