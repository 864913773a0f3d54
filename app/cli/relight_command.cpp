#include <cstdio>
#include <memory>
#include <stdexcept>
#include <string>

#include "app/cli/commands.h"
#include "app/cli/scene_source.h"
#include "core/io/image_file.h"
#include "core/io/tensor_file.h"

namespace sp::app {

namespace {

struct RelightArgs {
  std::string tensor;
  std::string pattern;
  std::string out;
  bool dual = false;
};

bool EndsWith(const std::string& s, const std::string& suffix) {
  return s.size() >= suffix.size() && s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

void RunRelight(const RelightArgs& args) {
  const bool exr = EndsWith(args.out, ".exr"), png = EndsWith(args.out, ".png");
  if (!exr && !png) throw std::runtime_error("--out '" + args.out + "': the output must be .exr or .png");
  CheckWritable(args.out, "--out");
  const core::HierarchicalTensor t = core::ReadTensorFile(args.tensor);
  const core::ImageFile p = core::ReadImageFile(args.pattern);
  if (p.width != t.width() || p.height != t.height()) {
    throw std::runtime_error(args.pattern + ": the pattern is " + std::to_string(p.width) + "x" +
                             std::to_string(p.height) + ", the tensor " + args.tensor + " is " +
                             std::to_string(t.width()) + "x" + std::to_string(t.height()));
  }
  core::ImageFile out;
  out.width = t.width();
  out.height = t.height();
  out.pixels = args.dual ? t.RenderTranspose(p.pixels) : t.Render(p.pixels);
  if (exr) core::WriteExr(args.out, out);
  else core::WritePng(args.out, out);
  std::printf("%s: %s image of %dx%d, max %.6g, written\n", args.out.c_str(),
              args.dual ? "dual" : "relit", out.width, out.height, out.pixels.maxCoeff());
}

}  // namespace

void AddRelightCommand(CLI::App& app) {
  auto args = std::make_shared<RelightArgs>();
  CLI::App* cmd = app.add_subcommand("relight", "Render the scene under a projector pattern from a tensor file");
  cmd->add_option("--tensor", args->tensor, "Hierarchical tensor (HDF5) written by `acquire --tensor`")->required();
  cmd->add_option("--pattern", args->pattern,
                  "Incident pattern, the tensor's size: .exr (linear) or .png (value / max as linear drive level)")
      ->required();
  cmd->add_option("--out", args->out, "Output image: .exr (float, linear) or .png (8-bit, clamped to [0, 1])")
      ->required();
  cmd->add_flag("--dual", args->dual, "Render the dual image p^T T (the view from the projector)");
  cmd->callback([args] { RunRelight(*args); });
}

}  // namespace sp::app
