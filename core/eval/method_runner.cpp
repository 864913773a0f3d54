#include "core/eval/method_runner.h"

#include <stdexcept>

namespace sp::core {

MethodRun RunMethod(Measurement& m, const MethodOptions& o,
                    const std::function<void(const LevelStats&)>& on_step) {
  MethodRun run;
  run.method = o.method;
  AcquisitionResult& r = run.result;
  const int64_t n = int64_t(m.width()) * m.height();
  switch (o.method) {
    case Method::kSymmetric:
    case Method::kDual: {
      AcquisitionOptions ao = o.hierarchical;
      ao.method = o.method;
      AcquisitionCallbacks cb;
      cb.on_level = on_step;
      r = Acquire(m, ao, cb);
      return run;
    }
    case Method::kLanczos: {
      int64_t previous = 0;
      double prev_engine = 0, prev_capture = 0;
      int step = 0;
      const LanczosResult lr = AcquireLanczos(m, o.lanczos, [&](const LanczosStep& s) {
        LevelStats l;
        l.level = step++;
        l.patterns = s.patterns - previous;
        l.engine_s = s.engine_s - prev_engine;
        l.capture_s = s.capture_s - prev_capture;
        l.error = s.error;
        l.relit_error = s.relit_error;
        l.storage_bytes = (int64_t(s.rank) * n + int64_t(s.rank) * s.rank) * m.channels() * 4;
        previous = s.patterns;
        prev_engine = s.engine_s;
        prev_capture = s.capture_s;
        r.levels.push_back(l);
        if (on_step) on_step(l);
      });
      run.lanczos = lr.model;
      r.patterns = lr.patterns;
      r.storage_bytes = lr.model.storage_bytes();
      r.error = lr.error;
      r.relit_error = lr.relit_error;
      r.engine_s = lr.engine_s;
      r.capture_s = lr.capture_s;
      r.complete = true;
      break;
    }
    case Method::kBrute: {
      const BruteForceResult br = AcquireBruteForce(m, o.brute);
      LevelStats l;
      l.patterns = br.patterns;
      l.engine_s = br.engine_s;
      l.capture_s = br.capture_s;
      l.error = br.error;
      l.relit_error = br.relit_error;
      l.storage_bytes = br.storage_bytes;
      l.pixel = br.measured ? n * n : 0;
      r.levels.push_back(l);
      if (on_step) on_step(l);
      r.patterns = br.patterns;
      r.storage_bytes = br.storage_bytes;
      r.error = br.error;
      r.relit_error = br.relit_error;
      r.engine_s = br.engine_s;
      r.capture_s = br.capture_s;
      r.complete = br.measured;
      run.measured = br.measured;
      break;
    }
  }
  r.brute_force_patterns = n;
  return run;
}

}  // namespace sp::core
