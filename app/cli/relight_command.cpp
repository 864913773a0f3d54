#include <cmath>
#include <cstdio>
#include <memory>
#include <stdexcept>
#include <string>

#include "app/cli/commands.h"
#include "app/cli/scene_source.h"
#include "core/io/image_file.h"
#include "core/io/tensor_file.h"
#include "core/tensor/tone_map.h"

namespace sp::app {

namespace {

struct RelightArgs {
  std::string tensor;
  std::string pattern;
  std::string out;
  bool dual = false;
  std::string tonemap = "linear";  // PNG: linear, reinhard, log, or raw (no display mapping)
  double exposure_stops = 0;       // PNG: display exposure relative to the white reference
  double white = 0;                // PNG: linear value shown as white at 0 stops (0: automatic)
  bool display_given = false;      // any of the three given
};

void RunRelight(const RelightArgs& args) {
  if (args.dual)
    throw std::runtime_error(
        "--dual: the tensor is symmetric (Helmholtz reciprocity, T = T^T), so the view from the projector "
        "p^T T is the same image as T p; drop --dual");
  const bool exr = HasExtension(args.out, ".exr"), png = HasExtension(args.out, ".png");
  if (!exr && !png) throw std::runtime_error("--out '" + args.out + "': the output must be .exr or .png");
  if (exr && args.display_given)
    throw std::runtime_error("--tonemap, --exposure and --white apply to PNG output; --out '" + args.out +
                             "' is EXR, which is always written as linear radiance");
  if (!std::isfinite(args.exposure_stops))
    throw std::runtime_error("--exposure: must be a finite number of stops");
  if (!(args.white >= 0) || !std::isfinite(args.white)) throw std::runtime_error("--white " + std::to_string(args.white) + ": must be >= 0 (0: automatic)");
  CheckWritable(args.out, "--out");
  CheckReadable(args.tensor, "--tensor");
  CheckReadable(args.pattern, "--pattern");
  const core::HierarchicalTensor t = core::ReadTensorFile(args.tensor);
  if (!t.suspect().empty())
    std::fprintf(stderr, "warning: --tensor %s is a suspect tensor: %s\n", args.tensor.c_str(), t.suspect().c_str());
  const core::ImageFile p = core::ReadImageFile(args.pattern);
  if (p.width != t.width() || p.height != t.height()) {
    throw std::runtime_error("--pattern " + args.pattern + ": the pattern is " + std::to_string(p.width) + "x" +
                             std::to_string(p.height) + ", the tensor " + args.tensor + " is " +
                             std::to_string(t.width()) + "x" + std::to_string(t.height()) +
                             "; make one of the tensor's size (symphoto-cli make-pattern --size " +
                             std::to_string(t.width()) + "x" + std::to_string(t.height()) + ")");
  }
  core::ImageFile out;
  out.width = t.width();
  out.height = t.height();
  out.pixels = t.Render(p.pixels);
  const double max = out.pixels.size() ? out.pixels.maxCoeff() : 0.0;
  std::string how = "linear radiance";
  if (png && args.tonemap != "raw") {
    core::ToneMapping tm;
    tm.curve = core::ParseToneCurve(args.tonemap);
    tm.white = args.white > 0 ? args.white : core::WhiteReference(out.pixels);
    tm.exposure_stops = args.exposure_stops;
    tm.srgb = true;
    out.pixels = core::ToneMapped(out.pixels, tm);
    char buf[160];
    std::snprintf(buf, sizeof buf, "%s tone curve, white %.6g%s, %+g stops, sRGB", args.tonemap.c_str(), tm.white,
                  args.white > 0 ? "" : " (99.5% quantile)", tm.exposure_stops);
    how = buf;
  } else if (png) {
    how = "linear values clamped to [0, 1], no display mapping";
  }
  if (exr) core::WriteExr(args.out, out);
  else core::WritePng(args.out, out);
  std::printf("%s: relit image of %dx%d, max %.6g (%s), written\n", args.out.c_str(), out.width, out.height, max,
              how.c_str());
}

}  // namespace

void AddRelightCommand(CLI::App& app) {
  auto args = std::make_shared<RelightArgs>();
  CLI::App* cmd = app.add_subcommand("relight", "Render the scene under a projector pattern from a tensor file");
  cmd->add_option("--tensor", args->tensor, "Hierarchical tensor (HDF5) written by `acquire --tensor`")->required();
  cmd->add_option("--pattern", args->pattern,
                  "Incident pattern, the tensor's size: .exr (linear) or .png (value / max as linear drive level)")
      ->required();
  cmd->add_option("--out", args->out,
                  "Output image: .exr (float, linear radiance) or .png (8-bit, for display: tone-mapped as the "
                  "GUI shows it, see --tonemap)")
      ->required();
  cmd->add_option("--tonemap", args->tonemap,
                  "PNG: tone curve, as in the GUI: linear, reinhard (keeps highlights), log (shows dim indirect "
                  "light), or raw (linear values clamped to [0, 1], no sRGB: drive levels, not for viewing)")
      ->check(CLI::IsMember({"linear", "reinhard", "log", "raw"}))
      ->capture_default_str();
  cmd->add_option("--exposure", args->exposure_stops, "PNG: display exposure, stops (+1 doubles the brightness)")
      ->capture_default_str();
  cmd->add_option("--white", args->white,
                  "PNG: the linear value shown as white at 0 stops (0: the image's 99.5% quantile)")
      ->capture_default_str();
  cmd->add_flag("--dual", args->dual, "")->group("");  // refused with the reason: T is symmetric
  cmd->callback([args, cmd] {
    args->display_given = cmd->count("--tonemap") + cmd->count("--exposure") + cmd->count("--white") > 0;
    RunRelight(*args);
  });
}

}  // namespace sp::app
