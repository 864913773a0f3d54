// Benchmark of the virtual lab's scenes: prints, per scene, construction time, the operator's
// size (views, fine cells, patches) and the mean Apply() time per pattern over random block
// patterns, on one thread. Not a test: it asserts nothing and prints figures.
//
//   scene_bench [--size 310x350] [--scenes plane,book] [--patterns 5] [--channels 3]

#include <chrono>
#include <cstdio>
#include <cstring>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "core/lab/scenes.h"

namespace {

double Seconds(std::chrono::steady_clock::time_point since) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - since).count();
}

// A pattern lighting a few random rectangles, like one pattern of a level of the acquisition.
sp::core::Image BlockPattern(int w, int h, std::mt19937_64& rng) {
  sp::core::Image p = sp::core::Image::Zero(int64_t(w) * h, 1);
  std::uniform_int_distribution<int> count(1, 12);
  const int blocks = count(rng);
  for (int b = 0; b < blocks; ++b) {
    std::uniform_int_distribution<int> bw(1, std::max(1, w / 4)), bh(1, std::max(1, h / 4));
    const int rw = bw(rng), rh = bh(rng);
    std::uniform_int_distribution<int> bx(0, w - rw), by(0, h - rh);
    const int x0 = bx(rng), y0 = by(rng);
    for (int y = y0; y < y0 + rh; ++y)
      for (int x = x0; x < x0 + rw; ++x) p(int64_t(y) * w + x, 0) = 1;
  }
  return p;
}

}  // namespace

int main(int argc, char** argv) {
  sp::core::SceneOptions options;
  options.width = 310;
  options.height = 350;
  int patterns = 5;
  std::vector<std::string> scenes;
  for (int i = 1; i < argc; i += 2) {
    if (i + 1 >= argc) {
      std::fprintf(stderr, "%s needs a value\n", argv[i]);
      return 2;
    }
    if (!std::strcmp(argv[i], "--size")) {
      if (std::sscanf(argv[i + 1], "%dx%d", &options.width, &options.height) != 2) {
        std::fprintf(stderr, "--size wants WIDTHxHEIGHT, got %s\n", argv[i + 1]);
        return 2;
      }
    } else if (!std::strcmp(argv[i], "--patterns")) {
      patterns = std::max(1, std::stoi(argv[i + 1]));
    } else if (!std::strcmp(argv[i], "--channels")) {
      options.channels = std::stoi(argv[i + 1]);
    } else if (!std::strcmp(argv[i], "--scenes")) {
      std::stringstream ss(argv[i + 1]);
      for (std::string s; std::getline(ss, s, ',');) scenes.push_back(s);
    } else {
      std::fprintf(stderr,
                   "usage: %s [--size 310x350] [--scenes a,b] [--patterns 5] [--channels 1|3]\n",
                   argv[0]);
      return 2;
    }
  }
  if (scenes.empty())
    for (const sp::core::SceneInfo& s : sp::core::SceneCatalog()) scenes.push_back(s.name);
  std::printf("size %dx%d, %d channels, %d block patterns per scene, one thread per Apply\n",
              options.width, options.height, options.channels, patterns);
  std::printf("%-16s %8s %6s %8s %8s %11s %11s %12s\n", "scene", "build_s", "views", "cells",
              "patches", "apply_ms", "max_ms", "flood_range");
  try {
    for (const std::string& name : scenes) {
      const auto t0 = std::chrono::steady_clock::now();
      const std::unique_ptr<sp::core::SurfaceTransport> scene =
          sp::core::MakeSurfaceScene(name, options);
      const double build = Seconds(t0);
      std::mt19937_64 rng(1);
      double total = 0, worst = 0;
      for (int k = 0; k < patterns; ++k) {
        const sp::core::Image p = BlockPattern(options.width, options.height, rng);
        const auto t1 = std::chrono::steady_clock::now();
        const sp::core::Image out = scene->Apply(p);
        const double dt = Seconds(t1);
        total += dt;
        worst = std::max(worst, dt);
        if (!std::isfinite(out.sum())) std::printf("  (non-finite output!)\n");
      }
      const sp::core::Image flood = scene->Apply(sp::core::Image::Ones(scene->rays(), 1));
      double lo = 1e300, hi = 0;
      for (int64_t i = 0; i < flood.size(); ++i)
        if (flood.data()[i] > 0) {
          lo = std::min(lo, flood.data()[i]);
          hi = std::max(hi, flood.data()[i]);
        }
      const auto& sm = scene->summary();
      std::printf("%-16s %8.2f %6d %8lld %8lld %11.1f %11.1f %12.3g\n", name.c_str(), build,
                  sm.views, static_cast<long long>(sm.cells), static_cast<long long>(sm.patches),
                  1e3 * total / patterns, 1e3 * worst, hi > 0 ? hi / lo : 0.0);
      std::fflush(stdout);
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "scene_bench: %s\n", e.what());
    return 1;
  }
  return 0;
}
