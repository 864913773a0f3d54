#include <cstdio>
#include <memory>
#include <string>

#include "app/cli/commands.h"
#include "app/cli/scene_source.h"
#include "core/engine/relit_error.h"
#include "core/io/image_file.h"
#include "core/io/npy.h"
#include "core/lab/scenes.h"

namespace sp::app {

namespace {

struct ExportArgs {
  std::string scene;
  std::string size = "32x32";
  std::string out;
  int channels = 1;
  double psf_sigma_px = core::SceneOptions{}.psf_sigma_px;
};

void RunExport(const ExportArgs& args) {
  if (!HasExtension(args.out, ".npy"))
    throw std::runtime_error("--out '" + args.out + "': the dense transport is written as NumPy .npy; name it FILE.npy");
  CheckWritable(args.out, "--out");
  core::SceneOptions o;
  ParseSize(args.size, &o.width, &o.height);
  o.channels = args.channels;
  o.psf_sigma_px = args.psf_sigma_px;
  core::DenseTransport t;
  try {
    if (int64_t(o.width) * o.height > 16384)
      throw std::invalid_argument("--size " + args.size + ": a dense export is limited to 16384 rays (128x128)");
    t = core::ToDense(*core::MakeScene(args.scene, o));
  } catch (const std::invalid_argument& e) {
    throw std::runtime_error(std::string(e.what()) + " (see `symphoto-cli scenes`)");
  }
  core::WriteNpyTransport(args.out, t);
  std::printf("%s: %s, %dx%d rays, %d channel(s), dense (%lld x %lld)\n", args.out.c_str(),
              args.scene.c_str(), o.width, o.height, o.channels, static_cast<long long>(t.rays()),
              static_cast<long long>(t.rays()));
}

struct PatternArgs {
  std::string kind = "bar";
  std::string size = "32x32";
  std::string out;
};

void RunMakePattern(const PatternArgs& args) {
  const bool exr = HasExtension(args.out, ".exr");
  if (!exr && !HasExtension(args.out, ".png"))
    throw std::runtime_error("--out '" + args.out + "': a pattern is written as .png (8-bit drive levels) or .exr (float)");
  CheckWritable(args.out, "--out");
  core::ImageFile img;
  ParseSize(args.size, &img.width, &img.height);
  const auto patterns = core::RelitTestPatterns(img.width, img.height);
  const char* kinds[] = {"flood", "bar", "blocks", "random"};
  for (size_t k = 0; k < 4; ++k)
    if (args.kind == kinds[k]) img.pixels = patterns[k];
  if (exr) core::WriteExr(args.out, img);
  else core::WritePng(args.out, img);
  std::printf("%s: %s pattern, %dx%d\n", args.out.c_str(), args.kind.c_str(), img.width, img.height);
}

}  // namespace

void AddSceneCommands(CLI::App& app) {
  CLI::App* list = app.add_subcommand("scenes", "List the built-in scenes");
  list->callback([] {
    for (const auto& s : core::SceneCatalog()) std::printf("%-16s %s\n", s.name.c_str(), s.description.c_str());
  });

  auto args = std::make_shared<ExportArgs>();
  CLI::App* cmd = app.add_subcommand("export-scene", "Write a built-in scene's dense transport (noise-free) as .npy");
  cmd->add_option("--scene", args->scene, "Built-in scene name")->required();
  cmd->add_option("--size", args->size, "Ray image size WxH (at most 16384 rays)")->capture_default_str();
  cmd->add_option("--channels", args->channels, "1 (grey) or 3 (RGB)")->check(CLI::IsMember({1, 3}))->capture_default_str();
  cmd->add_option("--psf-sigma", args->psf_sigma_px, "Optics blur, pixels")->capture_default_str();
  cmd->add_option("--out", args->out, "Output .npy file")->required();
  cmd->callback([args] { RunExport(*args); });

  auto pargs = std::make_shared<PatternArgs>();
  CLI::App* pat = app.add_subcommand(
      "make-pattern", "Write one of the relit-error test patterns as an image (.png or .exr)");
  pat->add_option("--kind", pargs->kind, "flood (every ray on), bar (a vertical bar), blocks (random blocks) or random (uniform random drive levels)")
      ->check(CLI::IsMember({"flood", "bar", "blocks", "random"}))
      ->capture_default_str();
  pat->add_option("--size", pargs->size, "Image size WxH")->capture_default_str();
  pat->add_option("--out", pargs->out, "Output .png or .exr")->required();
  pat->callback([pargs] { RunMakePattern(*pargs); });
}

}  // namespace sp::app
