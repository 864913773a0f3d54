#include "app/cli/scene_source.h"

#include <cstdio>
#include <filesystem>
#include <stdexcept>

#include "core/lab/scenes.h"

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

}  // namespace

std::shared_ptr<const core::AcquisitionSource> BuildSource(const core::SourceSpec& source) {
  try {
    return core::AcquisitionSource::Build(source);
  } catch (const core::SourceError& e) {
    const std::string& field = e.field();
    if (field == "symmetry") throw std::runtime_error(std::string(e.what()) + "; pass --symmetrize to use (T + T^T) / 2");
    if (field == "scene")
      throw std::runtime_error(std::string(e.what()) +
                               " (a scene is a .npy file or a built-in name: see `symphoto-cli scenes`)");
    if (field == "noise") {
      // The message names npy_noise_relative or npy_noise_sigma: the option of either.
      const std::string what = e.what();
      const bool relative = what.rfind("npy_noise_relative", 0) == 0;
      throw std::runtime_error((relative ? "--noise-relative: " : "--noise-sigma: ") + what);
    }
    if (field == "size") throw std::runtime_error("--size: " + std::string(e.what()));
    if (field == "channels") throw std::runtime_error("--channels: " + std::string(e.what()));
    if (field == "calibration") throw std::runtime_error("--calibration: " + std::string(e.what()));
    throw std::runtime_error(e.what());
  }
}

std::function<std::unique_ptr<core::Measurement>()> MeasurementFactory(
    const SceneSpec& spec, const DenseNoise& noise, uint64_t seed,
    const std::function<void(const std::string&)>& log) {
  core::SourceSpec source;
  source.seed = seed;
  source.channels = spec.channels;
  int w = 0, h = 0;
  Size(spec, &w, &h);
  if (!IsNpy(spec.scene)) {
    if (noise.sigma > 0 || noise.relative > 0 || noise.symmetrize)
      throw std::runtime_error("--scene " + spec.scene + " is measured through the virtual lab's camera, whose "
                               "model sets the noise: --noise-sigma, --noise-relative and --symmetrize apply "
                               "to .npy files only");
    source.kind = core::SourceKind::kScene;
    source.scene = spec.scene;
    const core::SceneOptions defaults;
    source.width = w > 0 ? w : defaults.width;
    source.height = h > 0 ? h : defaults.height;
  } else {
    if (w < 1 || h < 1)
      throw std::runtime_error(spec.scene + ": give the ray image size with --width W --height H (or --size WxH)");
    CheckReadable(spec.scene, "--scene");
    source.kind = core::SourceKind::kNpy;
    source.npy_path = spec.scene;
    source.width = w;
    source.height = h;
    source.npy_noise_relative = noise.relative;
    source.npy_noise_sigma = noise.sigma;
    source.npy_symmetrize = noise.symmetrize;
    source.symmetry_tolerance = noise.symmetry_tolerance;
  }
  std::shared_ptr<const core::AcquisitionSource> built = BuildSource(source);
  if (!built->symmetrized().empty())
    std::fprintf(stderr, "warning: %s; using (T + T^T) / 2 as asked by --symmetrize\n", built->symmetrized().c_str());
  if (noise.relative > 0 && log) {
    char buf[200];
    std::snprintf(buf, sizeof buf, "noise sigma %.6g (%.3g of the brightest floodlit pixel, %.6g)", built->dense_sigma(),
                  noise.relative, built->flood_max());
    log(buf);
  }
  return [built, seed] { return built->NewMeasurement(seed); };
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
