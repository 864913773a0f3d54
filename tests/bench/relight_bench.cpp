// relight_bench: how fast a painted stroke updates the relit image, at the size of the paper's
// Fig. 7 (lightfield-3x3, 3 x 3 views of 130 x 200: a 390 x 600 ray image). Against a 16 ms frame
// budget, for the incremental update alone (RenderDelta on the calling thread) and for the
// whole path the GUI takes (RelightRenderer: submit a delta, get the published frame back).
//
// It also times a full render against the bytes it must read over the machine's read bandwidth.
//
//   relight_bench                          acquire lightfield-3x3 at 390x600 to the end, bench
//   relight_bench --tensor lf.h5           bench a saved tensor
//   relight_bench --save lf.h5 --levels 5  acquire 5 levels, save, bench
//   options: --size WxH --levels N (-1, the default: complete) --updates N --radius PX

#include <algorithm>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "core/engine/acquisition.h"
#include "core/io/tensor_file.h"
#include "core/lab/scenes.h"
#include "core/lab/virtual_lab.h"
#include "ui/relight/light_pattern.h"
#include "ui/relight/relight_renderer.h"
#include "ui/session/acquisition_source.h"

using Clock = std::chrono::steady_clock;
using sp::core::Image;

namespace {

double Ms(Clock::time_point a, Clock::time_point b) {
  return std::chrono::duration<double, std::milli>(b - a).count();
}

struct Figures {
  double mean = 0, p50 = 0, p95 = 0, p99 = 0, max = 0, within = 0;
};

Figures Summarise(std::vector<double> t, double budget_ms) {
  Figures f;
  if (t.empty()) return f;
  for (double v : t) f.mean += v;
  f.mean /= double(t.size());
  f.within =
      double(std::count_if(t.begin(), t.end(), [budget_ms](double v) { return v <= budget_ms; })) /
      double(t.size());
  std::sort(t.begin(), t.end());
  auto at = [&t](double q) {
    return t[std::min(t.size() - 1, size_t(std::max(1.0, std::ceil(q * double(t.size())))) - 1)];
  };
  f.p50 = at(0.50);
  f.p95 = at(0.95);
  f.p99 = at(0.99);
  f.max = t.back();
  return f;
}

// The machine's read bandwidth, bytes per second: `threads` threads each summing its share of
// a 256 MB array of floats (eight running sums, so the loop waits on memory, not on additions),
// the best of 5. A full render reads its factors once, so this is the speed it is held to.
double ReadBandwidth(int threads) {
  const size_t n = size_t(64) << 20;
  std::vector<float> a(n, 1.0f);
  double best = 0, check = 0;
  for (int rep = 0; rep < 5; ++rep) {
    std::vector<double> sums(size_t(threads), 0.0);
    const auto t0 = Clock::now();
    std::vector<std::thread> pool;
    for (int t = 0; t < threads; ++t)
      pool.emplace_back([&, t] {
        const size_t lo = n * size_t(t) / size_t(threads), hi = n * size_t(t + 1) / size_t(threads);
        float s[8] = {};
        for (size_t i = lo; i + 8 <= hi; i += 8)
          for (int k = 0; k < 8; ++k) s[k] += a[i + size_t(k)];
        for (float v : s) sums[size_t(t)] += double(v);
      });
    for (std::thread& t : pool) t.join();
    best = std::max(best, double(n) * sizeof(float) / (Ms(t0, Clock::now()) / 1000));
    check = 0;
    for (double v : sums) check += v;
  }
  if (check != double(n)) std::printf("(read check: %.0f of %zu)\n", check, n);
  return best;
}

void Print(const char* what, const Figures& f, size_t n) {
  std::printf(
      "%-44s mean %7.2f ms   p50 %7.2f ms   p95 %7.2f ms   p99 %7.2f ms   max %7.2f ms   %5.1f%% "
      "of "
      "%zu within 16 ms\n",
      what, f.mean, f.p50, f.p95, f.p99, f.max, 100 * f.within, n);
}

[[noreturn]] void Usage(const char* bad) {
  std::fprintf(stderr,
               "relight_bench: bad argument '%s'\nusage: relight_bench [--tensor FILE] [--save "
               "FILE] [--size WxH] "
               "[--levels N] [--updates N] [--radius PX]\n",
               bad);
  std::exit(2);
}

}  // namespace

int main(int argc, char** argv) {
  std::string tensor_path, save_path;
  int width = 390, height = 600, levels = -1, updates = 400;
  double radius = 8;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto next = [&]() -> std::string {
      if (i + 1 >= argc) Usage(argv[i]);
      return argv[++i];
    };
    if (a == "--tensor")
      tensor_path = next();
    else if (a == "--save")
      save_path = next();
    else if (a == "--size") {
      const std::string s = next();
      if (std::sscanf(s.c_str(), "%dx%d", &width, &height) != 2 || width < 3 || height < 3)
        Usage(s.c_str());
    } else if (a == "--levels")
      levels = std::atoi(next().c_str());
    else if (a == "--updates")
      updates = std::max(1, std::atoi(next().c_str()));
    else if (a == "--radius")
      radius = std::max(0.5, std::atof(next().c_str()));
    else
      Usage(a.c_str());
  }

  // The tensor: read, or acquired from the virtual lab.
  std::shared_ptr<const sp::core::HierarchicalTensor> tensor;
  if (!tensor_path.empty()) {
    tensor =
        std::make_shared<const sp::core::HierarchicalTensor>(sp::core::ReadTensorFile(tensor_path));
    std::printf("tensor %s: %dx%d rays\n", tensor_path.c_str(), tensor->width(), tensor->height());
  } else {
    sp::core::SceneOptions so;
    so.width = width;
    so.height = height;
    const auto t0 = Clock::now();
    sp::core::VirtualLab lab(sp::core::MakeScene("lightfield-3x3", so),
                             sp::core::CameraModelOptions{}, 1);
    const auto t1 = Clock::now();
    sp::core::AcquisitionOptions ao;
    ao.max_levels = levels;
    ao.evaluate_error = false;
    const sp::core::AcquisitionResult r = sp::core::Acquire(lab, ao);
    const auto t2 = Clock::now();
    tensor = r.tensor;
    std::printf(
        "lightfield-3x3 %dx%d: scene built in %.1f s; acquired %s%d levels in %.1f s: %lld "
        "patterns\n",
        width, height, Ms(t0, t1) / 1000, r.complete ? "all " : "the first ", int(r.levels.size()),
        Ms(t1, t2) / 1000, static_cast<long long>(r.patterns));
    if (!save_path.empty()) {
      sp::core::WriteTensorFile(save_path, *tensor);
      std::printf("saved %s\n", save_path.c_str());
    }
  }
  const sp::core::TensorCounts c = tensor->counts();
  std::printf(
      "nodes: %lld rank-1, %lld empty, %lld pixel, %lld unresolved, %lld subdivided; storage %.1f "
      "MB\n",
      static_cast<long long>(c.rank1), static_cast<long long>(c.empty),
      static_cast<long long>(c.pixel), static_cast<long long>(c.unresolved),
      static_cast<long long>(c.subdivided), double(tensor->storage_bytes()) / (1024.0 * 1024.0));

  const int W = tensor->width(), H = tensor->height();
  const sp::ui::ViewLayout layout = sp::ui::ViewLayout::Grid3x3(W, H);
  const sp::core::Block tile = layout.tiles[4];
  sp::ui::Brush brush;
  brush.radius_px = radius;
  brush.rgb[1] = 0.8;
  brush.rgb[2] = 0.6;
  // The mouse path: a Lissajous curve inside the centre tile, ~3 ray pixels per update (one
  // mouse-move event of a steady hand).
  std::vector<std::pair<double, double>> path;
  {
    double px = 0, py = 0;
    for (int k = 0; int(path.size()) < updates; ++k) {
      const double t = 0.004 * k;
      const double x = tile.x + tile.w * (0.5 + 0.4 * std::sin(3 * t)),
                   y = tile.y + tile.h * (0.5 + 0.4 * std::sin(2 * t + 0.7));
      if (path.empty() || std::hypot(x - px, y - py) >= 3) {
        path.emplace_back(x, y);
        px = x;
        py = y;
      }
    }
  }

  // A full render against the memory bandwidth: the least time in which the tensor's factors
  // (storage_bytes) and the pattern and image (double, rays x 3) can be read at the read
  // bandwidth this machine measures now, on as many threads as the render uses.
  const Image ambient = Image::Constant(tensor->rays(), 3, 0.15);
  Image out = tensor->Render(ambient);  // builds the list of leaves once
  auto full_render_ms = [&](int threads) {
    sp::core::HierarchicalTensor::SetRenderThreads(threads);
    std::vector<double> ms;
    for (int k = 0; k < 7; ++k) {
      const auto f0 = Clock::now();
      out = tensor->Render(ambient);
      ms.push_back(Ms(f0, Clock::now()));
    }
    sp::core::HierarchicalTensor::SetRenderThreads(0);
    std::sort(ms.begin(), ms.end());
    return ms[3];
  };
  // The same image by the tree walk (any region of interest other than Everywhere takes it).
  auto walk_ms = [&]() {
    const std::vector<uint8_t> all(size_t(tensor->rays()), 1);
    const sp::core::Coverage roi(all.data(), tensor->width(), tensor->height());
    std::vector<double> ms;
    for (int k = 0; k < 3; ++k) {
      Image walked = Image::Zero(tensor->rays(), 3);
      const auto f0 = Clock::now();
      tensor->RenderInto(ambient, roi, true, walked);
      ms.push_back(Ms(f0, Clock::now()));
    }
    std::sort(ms.begin(), ms.end());
    return ms[1];
  };
  const int threads = sp::core::HierarchicalTensor::RenderThreads();
  const double one_ms = full_render_ms(1), all_ms = full_render_ms(threads), tree_ms = walk_ms();
  const double bandwidth = ReadBandwidth(threads);
  const double bytes =
      double(tensor->storage_bytes()) + 2.0 * double(ambient.size()) * sizeof(double);
  const double bound_ms = 1000 * bytes / bandwidth;
  std::printf(
      "full render of the %dx%d image (median of 7): %.1f ms on 1 thread, %.1f ms on %d; %.1f MB "
      "at a read bandwidth of %.1f GB/s (%d threads) take %.2f ms: %.1fx the bandwidth bound\n",
      W, H, one_ms, all_ms, threads, bytes / 1e6, bandwidth / 1e9, threads, bound_ms,
      all_ms / bound_ms);
  std::printf("the same image by the tree walk (median of 3, 1 thread): %.1f ms\n", tree_ms);

  // 1. The incremental update on this thread: dab + RenderDelta.
  std::vector<double> sync_ms;
  {
    sp::ui::LightPattern p(W, H);
    p.Assign({0, 0, W, H}, ambient);
    p.SetBrush(brush);
    p.SetClip(tile);
    Image scratch = Image::Zero(tensor->rays(), 3);
    p.BeginStroke();
    for (const auto& [x, y] : path) {
      const auto t0 = Clock::now();
      const sp::ui::PatternDelta d = p.StrokeTo(x, y);
      if (!d.empty()) {
        for (int r = 0; r < d.block.h; ++r)
          scratch.middleRows(int64_t(d.block.y + r) * W + d.block.x, d.block.w) =
              d.delta.middleRows(int64_t(r) * d.block.w, d.block.w);
        tensor->RenderDelta(scratch, d.block, out);
        for (int r = 0; r < d.block.h; ++r)
          scratch.middleRows(int64_t(d.block.y + r) * W + d.block.x, d.block.w).setZero();
      }
      sync_ms.push_back(Ms(t0, Clock::now()));
    }
    p.EndStroke();
    const Image full = tensor->Render(p.image());
    const double err =
        (out - full).cwiseAbs().maxCoeff() / std::max(1e-300, full.cwiseAbs().maxCoeff());
    std::printf(
        "after %zu incremental updates: largest difference to a full render %.2e (relative)\n",
        path.size(), err);
  }

  // 2. The GUI's path: submit the delta to the renderer thread, wait for the published frame.
  std::vector<double> worker_ms, render_ms;
  {
    std::mutex m;
    std::condition_variable cv;
    uint64_t seen = 0;
    double last_update = 0;
    sp::ui::RelightRenderer renderer([&](const sp::ui::RelitFrame& f) {
      std::lock_guard<std::mutex> lock(m);
      seen = f.generation;
      last_update = f.update_ms;
      cv.notify_all();
    });
    sp::ui::LightPattern p(W, H);
    p.Assign({0, 0, W, H}, ambient);
    p.SetBrush(brush);
    p.SetClip(tile);
    renderer.SetTensor(tensor, p.image());
    renderer.WaitIdle();
    p.BeginStroke();
    for (const auto& [x, y] : path) {
      const auto t0 = Clock::now();
      const uint64_t g = renderer.SubmitDelta(p.StrokeTo(x, y));
      std::unique_lock<std::mutex> lock(m);
      cv.wait(lock, [&] { return seen >= g; });
      worker_ms.push_back(Ms(t0, Clock::now()));
      render_ms.push_back(last_update);
    }
    p.EndStroke();
  }

  std::printf(
      "\nper stroke update (brush radius %.1f px, %zu updates along a path in the centre tile):\n",
      radius, path.size());
  Print("dab + RenderDelta (calling thread)", Summarise(sync_ms, 16), sync_ms.size());
  Print("renderer thread: RenderDelta + publish", Summarise(render_ms, 16), render_ms.size());
  Print("submit -> frame back (the GUI's latency)", Summarise(worker_ms, 16), worker_ms.size());
  return 0;
}
