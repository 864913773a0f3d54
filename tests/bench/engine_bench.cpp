// Benchmark of the acquisition engine on dense scenes: prints, per size and noise level, the
// patterns used against brute force, engine time and relit error. Not a test: it asserts
// nothing and prints figures.
//
//   engine_bench [--scene groove-textured] [--sizes 16,32,64,128] [--tolerance 0.05] [--levels]

#include <chrono>
#include <cstdio>
#include <cstring>
#include <sstream>
#include <string>
#include <vector>

#include "core/engine/acquisition.h"
#include "core/engine/dense_measurement.h"
#include "core/lab/scenes.h"

int main(int argc, char** argv) {
  std::string scene = "groove-textured";
  std::vector<int> sizes = {16, 32, 64, 128};
  double tolerance = sp::core::Rank1TestOptions{}.tolerance;
  bool levels = false;
  for (int i = 1; i < argc; i += 2) {
    if (!std::strcmp(argv[i], "--levels")) {
      levels = true;
      --i;
    } else if (i + 1 >= argc) {
      std::fprintf(stderr, "%s needs a value\n", argv[i]);
      return 2;
    } else if (!std::strcmp(argv[i], "--scene")) scene = argv[i + 1];
    else if (!std::strcmp(argv[i], "--tolerance")) tolerance = std::stod(argv[i + 1]);
    else if (!std::strcmp(argv[i], "--sizes")) {
      sizes.clear();
      std::stringstream ss(argv[i + 1]);
      for (std::string s; std::getline(ss, s, ',');) sizes.push_back(std::stoi(s));
    } else {
      std::fprintf(stderr, "usage: %s [--scene NAME] [--sizes 16,32,64] [--tolerance X] [--levels]\n", argv[0]);
      return 2;
    }
  }
  std::printf("scene %s, tolerance %g\n", scene.c_str(), tolerance);
  std::printf("%9s %10s %9s %9s %7s %10s %10s %10s\n", "size", "noise", "patterns", "brute", "ratio",
              "storage_MB", "engine_s", "relit_err");
  for (int s : sizes) {
    sp::core::SceneOptions so;
    so.width = so.height = s;
    so.channels = 1;
    const sp::core::DenseTransport t = sp::core::ToDense(*sp::core::MakeScene(scene, so));
    const sp::core::Image flood =
        sp::core::DenseMeasurement(t, {}).Exact(sp::core::Image::Ones(t.rays(), 1));
    for (double rel_noise : {0.0, 1e-4}) {
      sp::core::DenseMeasurementOptions mo;
      mo.noise_sigma = rel_noise * flood.maxCoeff();
      mo.seed = 1;
      sp::core::DenseMeasurement m(t, mo);
      sp::core::AcquisitionOptions ao;
      ao.test.tolerance = tolerance;
      sp::core::AcquisitionCallbacks cb;
      if (levels) {
        cb.on_level = [](const sp::core::LevelStats& l) {
          std::printf("    level %2d: %5lld patterns, %6lld lit, %6lld tested, %6lld rank1, %6lld empty, "
                      "%6lld pixel, %6lld subdivided, %6lld left, error %.3f%%\n",
                      l.level, static_cast<long long>(l.patterns), static_cast<long long>(l.lit_blocks),
                      static_cast<long long>(l.tested), static_cast<long long>(l.rank1),
                      static_cast<long long>(l.empty), static_cast<long long>(l.pixel),
                      static_cast<long long>(l.subdivided), static_cast<long long>(l.unresolved),
                      100 * l.relit_error);
        };
      }
      const sp::core::AcquisitionResult r = sp::core::Acquire(m, ao, cb);
      std::printf("%4dx%-4d %10.1e %9lld %9lld %6.1fx %10.3f %10.3f %9.3f%%\n", s, s, mo.noise_sigma,
                  static_cast<long long>(r.patterns), static_cast<long long>(r.brute_force_patterns),
                  double(r.brute_force_patterns) / double(r.patterns), double(r.storage_bytes) / 1e6,
                  r.engine_s, 100 * r.relit_error);
      std::fflush(stdout);
    }
  }
  return 0;
}
