// Ablation benchmark of the acquisition engine: each idea of the engine's pattern economy switched
// on and off alone, from the default options, on scenes through the virtual lab. Prints, per
// scene and setting, the patterns against brute force and the error by class of light (the
// headline, point, line and broad light), then per level the patterns beside the clique bound
// of G^2 and DSatur's colours. Not a test: it asserts nothing and prints figures.
//
//   ablation_bench [--scenes groove-textured,groove-white,groove-mixed,book] [--size 128x128]
//                  [--channels 1|3] [--seed 1] [--levels 0|1]
//
// With --levels 1, also one line per level and setting: its patterns, the nodes tested, the new
// rank-1, empty (of them left out by the bounds), pixel leaves and splits, and the point error
// and missing light after it.
//
// The ideas: iterated greedy recolouring (AcquisitionOptions::recolour) and the unlit child
// where the bound of n patterns needs it (AcquisitionOptions::unlit_child = kWhenNeeded).

#include <cstdio>
#include <functional>
#include <sstream>
#include <string>
#include <vector>

#include "core/engine/acquisition.h"
#include "core/lab/scenes.h"
#include "core/lab/virtual_lab.h"
#include "tests/bench/bench_args.h"

namespace {

using namespace sp::core;

struct Setting {
  const char* name;
  std::function<void(AcquisitionOptions&)> apply;  // from the defaults
};

std::string Pct(double e) {
  char buf[32];
  if (e < 0) return "-";
  std::snprintf(buf, sizeof buf, "%.2f%%", 100 * e);
  return buf;
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<std::string> scenes = {"groove-textured", "groove-white", "groove-mixed", "book"};
  int width = 128, height = 128, channels = 1;
  uint64_t seed = 1;
  bool levels_too = false;
  const bool parsed = sp::bench::ParseArgs(
      argc, argv,
      {{"--scenes",
        [&](const std::string& v) {
          scenes.clear();
          std::stringstream ss(v);
          for (std::string s; std::getline(ss, s, ',');) scenes.push_back(s);
          if (scenes.empty()) throw std::invalid_argument("no scene");
        }},
       {"--size", [&](const std::string& v) { sp::bench::ParseSize(v, width, height); }},
       {"--channels",
        [&](const std::string& v) {
          channels = std::stoi(v);
          if (channels != 1 && channels != 3) throw std::invalid_argument("channels");
        }},
       {"--seed", [&](const std::string& v) { seed = std::stoull(v); }},
       {"--levels", [&](const std::string& v) { levels_too = v == "1"; }}});
  if (!parsed) {
    std::fprintf(stderr,
                 "usage: %s [--scenes a,b,...] [--size WxH] [--channels 1|3] [--seed S] [--levels 0|1]\n",
                 argv[0]);
    return 2;
  }
  const std::vector<Setting> settings = {
      {"defaults", [](AcquisitionOptions&) {}},
      {"iterated greedy on", [](AcquisitionOptions& o) { o.recolour = true; }},
      {"bounds on", [](AcquisitionOptions& o) { o.prune_by_bounds = true; }},
      {"unlit child when needed", [](AcquisitionOptions& o) { o.unlit_child = UnlitChild::kWhenNeeded; }},
  };
  std::printf("ablation at %dx%d, %d channel(s), virtual lab seed %llu\n", width, height, channels,
              static_cast<unsigned long long>(seed));
  for (const std::string& scene : scenes) {
    SceneOptions so;
    so.width = width;
    so.height = height;
    so.channels = channels;
    std::shared_ptr<const SceneTransport> transport;
    try {
      transport = MakeScene(scene, so);
    } catch (const std::exception& e) {
      std::fprintf(stderr, "%s\n", e.what());
      return 2;
    }
    std::printf("\n%s\n", scene.c_str());
    std::printf("  %-26s %9s %7s %9s %9s %9s %9s %9s %10s  %s\n", "setting", "patterns", "ratio",
                "headline", "point", "line", "broad", "engine_s", "schedule_s",
                "per level: patterns/clique bound/DSatur");
    int64_t base = 0;
    for (const Setting& s : settings) {
      VirtualLab lab(transport, CameraModelOptions{}, seed);
      AcquisitionOptions o;
      s.apply(o);
      const AcquisitionResult r = Acquire(lab, o);
      if (base == 0) base = r.patterns;
      std::string levels;
      for (const LevelStats& l : r.levels)
        if (l.level > 0)
          levels += " " + std::to_string(l.patterns) + "/" + std::to_string(l.clique_bound) + "/" +
                    std::to_string(l.dsatur_colours);
      std::printf("  %-26s %9lld %6.1fx %9s %9s %9s %9s %9.2f %10.2f %s\n", s.name,
                  static_cast<long long>(r.patterns), double(r.brute_force_patterns) / double(r.patterns),
                  Pct(r.error.headline).c_str(), Pct(r.error.of(LightClass::kPoint).rms).c_str(),
                  Pct(r.error.of(LightClass::kLine).rms).c_str(), Pct(r.error.broad).c_str(), r.engine_s,
                  r.phases.schedule_s, levels.c_str());
      if (s.name != settings.front().name)
        std::printf("  %-26s %+9lld patterns against the defaults\n", "", static_cast<long long>(r.patterns - base));
      if (levels_too)
        for (const LevelStats& l : r.levels)
          std::printf("    level %2d: %5lld patterns, %7lld tested, %7lld rank-1, %8lld empty (%7lld by bounds), "
                      "%8lld pixel, %7lld split; point %s, missing light %.4f%%\n",
                      l.level, static_cast<long long>(l.patterns), static_cast<long long>(l.tested),
                      static_cast<long long>(l.rank1), static_cast<long long>(l.empty),
                      static_cast<long long>(l.pruned), static_cast<long long>(l.pixel),
                      static_cast<long long>(l.subdivided), Pct(l.error.of(LightClass::kPoint).rms).c_str(),
                      100 * l.missing_light);
      std::fflush(stdout);
    }
  }
  return 0;
}
