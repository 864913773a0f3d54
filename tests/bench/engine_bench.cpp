// Benchmark of the acquisition engine on dense scenes: prints, per size and noise level, the
// patterns used against brute force, engine time and relit error. Not a test: it asserts
// nothing and prints figures.
//
// With --lab, the scene is measured through the virtual lab instead (its camera's noise and
// capture time, at any size, e.g. the paper's 310x350). Each run prints its engine time by phase
// and against the capture time.
//
//   engine_bench [--scene groove-textured] [--sizes 16,32,64,128] [--lab 310x350,...]
//                [--channels 1|3] [--tolerance 0.05] [--threads N] [--shrink-totals 0|1]
//                [--patches N] [--levels]
// --threads N: the engine's tests and the renders on N threads (0, the default: one per core);
// the tensor is the same on any number.
// --patches N: with --lab, the most coarse patches that carry the scene's inter-reflection
// (SceneOptions::max_patches, 16 to 16384; the lab's default 4096); the run prints how many it
// made and their side.

#include <chrono>
#include <cstdio>
#include <cstring>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "core/base/parallel.h"
#include "core/engine/acquisition.h"
#include "core/engine/dense_measurement.h"
#include "core/lab/scenes.h"
#include "core/lab/surface_transport.h"
#include "core/lab/virtual_lab.h"

namespace {

// Engine time by phase (docs/ENGINE.md, "The report": engine_phases_s).
void PrintPhases(const sp::core::AcquisitionResult& r) {
  const sp::core::EnginePhases& p = r.phases;
  const double sum =
      p.plan_s + p.schedule_s + p.predict_s + p.subtract_s + p.test_s + p.missing_light_s;
  std::printf(
      "    engine s by phase: plan %.3f, schedule %.3f, predict %.3f, subtract %.3f, test %.3f, "
      "missing light %.3f (%.3f of %.3f; capture %.1f s, engine %.2f%% of it)\n",
      p.plan_s, p.schedule_s, p.predict_s, p.subtract_s, p.test_s, p.missing_light_s, sum,
      r.engine_s, r.capture_s, r.capture_s > 0 ? 100 * r.engine_s / r.capture_s : 0.0);
}

}  // namespace

int main(int argc, char** argv) {
  std::string scene = "groove-textured";
  std::vector<int> sizes = {16, 32, 64, 128};
  std::vector<std::pair<int, int>> lab_sizes;
  double tolerance = sp::core::Rank1TestOptions{}.tolerance;
  int channels = 1, threads = 0, patches = sp::core::SceneOptions{}.max_patches;
  bool levels = false, shrink_totals = true;
  for (int i = 1; i < argc; i += 2) {
    if (!std::strcmp(argv[i], "--levels")) {
      levels = true;
      --i;
    } else if (i + 1 >= argc) {
      std::fprintf(stderr, "%s needs a value\n", argv[i]);
      return 2;
    } else if (!std::strcmp(argv[i], "--scene"))
      scene = argv[i + 1];
    else if (!std::strcmp(argv[i], "--tolerance"))
      tolerance = std::stod(argv[i + 1]);
    else if (!std::strcmp(argv[i], "--threads")) {
      threads = std::atoi(argv[i + 1]);
      if (threads < 0) {
        std::fprintf(stderr, "--threads takes 0 (one per core) or more, not '%s'\n", argv[i + 1]);
        return 2;
      }
    }
    else if (!std::strcmp(argv[i], "--patches")) {
      patches = std::atoi(argv[i + 1]);
      if (patches < 16 || patches > 16384) {
        std::fprintf(stderr, "--patches takes 16 to 16384, not '%s'\n", argv[i + 1]);
        return 2;
      }
    }
    else if (!std::strcmp(argv[i], "--shrink-totals"))
      shrink_totals = std::strcmp(argv[i + 1], "1") == 0;
    else if (!std::strcmp(argv[i], "--channels")) {
      channels = std::atoi(argv[i + 1]);
      if (channels != 1 && channels != 3) {
        std::fprintf(stderr, "--channels takes 1 or 3, not '%s'\n", argv[i + 1]);
        return 2;
      }
    }
    else if (!std::strcmp(argv[i], "--sizes")) {
      sizes.clear();
      std::stringstream ss(argv[i + 1]);
      for (std::string v; std::getline(ss, v, ',');) sizes.push_back(std::stoi(v));
    } else if (!std::strcmp(argv[i], "--lab")) {
      std::stringstream ss(argv[i + 1]);
      for (std::string v; std::getline(ss, v, ',');) {
        int w = 0, h = 0;
        if (std::sscanf(v.c_str(), "%dx%d", &w, &h) != 2 || w < 1 || h < 1) {
          std::fprintf(stderr, "--lab takes sizes WxH[,WxH...], not '%s'\n", v.c_str());
          return 2;
        }
        lab_sizes.emplace_back(w, h);
      }
    } else {
      std::fprintf(
          stderr,
          "usage: %s [--scene NAME] [--sizes 16,32,64] [--lab 310x350,...] [--channels 1|3] "
          "[--tolerance X] [--threads N] [--shrink-totals 0|1] [--patches N] [--levels]\n",
          argv[0]);
      return 2;
    }
  }
  auto on_level = [levels](const sp::core::LevelStats& l) {
    if (!levels) return;
    std::printf(
        "    level %2d: %5lld patterns, %6lld lit, %6lld tested, %6lld rank1, %6lld empty, "
        "%6lld pixel, %6lld subdivided, %6lld left, engine %.3f s (plan %.3f, schedule %.3f, "
        "predict %.3f, subtract %.3f, test %.3f), error %.3f%%\n",
        l.level, static_cast<long long>(l.patterns), static_cast<long long>(l.lit_blocks),
        static_cast<long long>(l.tested), static_cast<long long>(l.rank1),
        static_cast<long long>(l.empty), static_cast<long long>(l.pixel),
        static_cast<long long>(l.subdivided), static_cast<long long>(l.unresolved), l.engine_s,
        l.phases.plan_s, l.phases.schedule_s, l.phases.predict_s, l.phases.subtract_s,
        l.phases.test_s, 100 * l.relit_error);
  };
  sp::core::HierarchicalTensor::SetRenderThreads(threads);
  std::printf("scene %s, tolerance %g, %d channel(s), %d thread(s)\n", scene.c_str(), tolerance, channels,
              sp::core::ThreadsFor(threads, sp::core::kMostThreads));
  std::printf("%9s %10s %9s %9s %7s %10s %10s %10s\n", "size", "noise", "patterns", "brute",
              "ratio", "storage_MB", "engine_s", "relit_err");
  auto print_row = [](int w, int h, const char* noise, const sp::core::AcquisitionResult& r) {
    std::printf("%4dx%-4d %10s %9lld %9lld %6.1fx %10.3f %10.3f %9.3f%%\n", w, h, noise,
                static_cast<long long>(r.patterns), static_cast<long long>(r.brute_force_patterns),
                double(r.brute_force_patterns) / double(r.patterns), double(r.storage_bytes) / 1e6,
                r.engine_s, 100 * r.relit_error);
    PrintPhases(r);
    std::fflush(stdout);
  };
  sp::core::AcquisitionOptions ao;
  ao.test.tolerance = tolerance;
  ao.threads = threads;
  ao.shrink_keeps_totals = shrink_totals;
  sp::core::AcquisitionCallbacks cb;
  cb.on_level = on_level;
  // Through the virtual lab: its camera's noise, HDR and capture time, at any size.
  for (const auto& [w, h] : lab_sizes) {
    sp::core::SceneOptions so;
    so.width = w;
    so.height = h;
    so.channels = channels;
    so.max_patches = patches;
    std::unique_ptr<sp::core::SurfaceTransport> transport = sp::core::MakeSurfaceScene(scene, so);
    const sp::core::TransportSummary& summary = transport->summary();
    std::printf("    inter-reflection on %lld patches of side %.4g (at most %d asked for)\n",
                static_cast<long long>(summary.patches), summary.patch_size, patches);
    sp::core::VirtualLab lab(std::move(transport), sp::core::CameraModelOptions{}, 1);
    print_row(w, h, "camera", sp::core::Acquire(lab, ao, cb));
  }
  // Dense scenes (exact transport in memory: up to about 128x128).
  if (!lab_sizes.empty()) return 0;
  for (int s : sizes) {
    sp::core::SceneOptions so;
    so.width = so.height = s;
    so.channels = channels;
    const sp::core::DenseTransport t = sp::core::ToDense(*sp::core::MakeScene(scene, so));
    const sp::core::Image flood =
        sp::core::DenseMeasurement(t, {}).Exact(sp::core::Image::Ones(t.rays(), 1));
    for (double rel_noise : {0.0, 1e-4}) {
      sp::core::DenseMeasurementOptions mo;
      mo.noise_sigma = rel_noise * flood.maxCoeff();
      mo.seed = 1;
      sp::core::DenseMeasurement m(t, mo);
      char noise[32];
      std::snprintf(noise, sizeof noise, "%.1e", mo.noise_sigma);
      print_row(s, s, noise, sp::core::Acquire(m, ao, cb));
    }
  }
  return 0;
}
