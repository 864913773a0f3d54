#include "core/eval/bench.h"

#include "core/base/format.h"

#include <algorithm>
#include <cstdarg>
#include <cstdio>
#include <map>

namespace sp::core {

namespace {

std::string Error(double e) { return e < 0 ? "n/a" : Format("%.3f%%", 100 * e); }
std::string ErrorCsv(double e) { return e < 0 ? "" : Format("%.6g", e); }
std::string Pct(double e) { return e < 0 ? "-" : Format("%.2f%%", 100 * e); }

// The class figures of an error: point, line, edge, broad, floodlit.
struct ClassFigures {
  double point, line, edge, broad, floodlit;
};
ClassFigures Figures(const ErrorByClass& e) {
  if (!e.valid()) return {-1, -1, -1, -1, -1};
  return {e.of(LightClass::kPoint).rms, e.of(LightClass::kLine).rms, e.of(LightClass::kEdge).rms, e.broad,
          e.of(LightClass::kFloodlit).rms};
}
std::string ClassesCsv(const ErrorByClass& e) {
  const ClassFigures f = Figures(e);
  return ErrorCsv(f.point) + "," + ErrorCsv(f.line) + "," + ErrorCsv(f.edge) + "," + ErrorCsv(f.broad) + "," +
         ErrorCsv(f.floodlit);
}
std::string ClassesMarkdown(const ErrorByClass& e) {
  const ClassFigures f = Figures(e);
  return Pct(f.point) + " | " + Pct(f.line) + " | " + Pct(f.edge) + " | " + Pct(f.broad) + " | " + Pct(f.floodlit);
}
std::string ValidationMarkdown(const ValidationReport& v) {
  if (!v.valid()) return "- | -";
  return Format("%s [%s, %s] (%lld) | %s", Pct(v.estimate).c_str(), Pct(v.low).c_str(), Pct(v.high).c_str(),
                static_cast<long long>(v.captures), Pct(v.truth).c_str());
}

const BenchRow* Find(const BenchReport& r, const std::string& scene, Method m) {
  for (const BenchRow& row : r.rows)
    if (row.scene == scene && row.run.method == m) return &row;
  return nullptr;
}

std::vector<std::string> Scenes(const BenchReport& r) {
  std::vector<std::string> out;
  for (const BenchRow& row : r.rows)
    if (out.empty() || out.back() != row.scene) out.push_back(row.scene);
  return out;
}

}  // namespace

BenchReport RunBench(const std::vector<BenchScene>& scenes, const BenchOptions& o,
                     const std::function<void(const std::string&)>& log) {
  BenchReport report;
  for (const BenchScene& scene : scenes) {
    int64_t symmetric_patterns = 0;
    // Symmetric first: Lanczos is matched to its pattern count.
    std::vector<Method> order;
    for (Method m : o.methods)
      if (m == Method::kSymmetric) order.push_back(m);
    for (Method m : o.methods)
      if (m != Method::kSymmetric) order.push_back(m);
    for (Method m : order) {
      std::unique_ptr<Measurement> meas = scene.make();
      MethodOptions mo;
      mo.method = m;
      mo.hierarchical = o.hierarchical;
      const int64_t n = int64_t(meas->width()) * meas->height();
      mo.brute.measure = n <= o.brute_measure_max_rays;
      mo.lanczos.pattern_budget = o.lanczos_budget > 0 ? o.lanczos_budget : std::max<int64_t>(symmetric_patterns, 3);
      BenchRow row;
      row.scene = scene.name;
      row.width = meas->width();
      row.height = meas->height();
      row.channels = meas->channels();
      row.run = RunMethod(*meas, mo);
      row.exposures_taken = meas->exposures_taken();
      row.exposures_skipped = meas->exposures_skipped();
      if (o.validation.captures > 0 && m != Method::kBrute && row.run.result.complete) {
        ValidationOptions vo = o.validation;
        vo.captures = int(std::min<int64_t>(vo.captures, n));
        vo.first_sequence = row.run.result.patterns;
        const ErrorByClass* truth = row.run.result.error.valid() ? &row.run.result.error : nullptr;
        if (row.run.result.tensor)
          row.validation = SelfValidate(*meas, *row.run.result.tensor, vo, truth);
        else if (m == Method::kLanczos)
          row.validation = SelfValidate(*meas, [&](const Image& p) { return row.run.lanczos.Render(p); }, vo, truth);
      }
      if (m == Method::kSymmetric) symmetric_patterns = row.run.result.patterns;
      if (log) {
        log(Format("%-16s %-9s %8lld patterns  relit error %-9s engine %8.2f s  capture %8.1f min%s",
                   scene.name.c_str(), MethodName(m), static_cast<long long>(row.run.result.patterns),
                   Error(row.run.result.relit_error).c_str(), row.run.result.engine_s,
                   row.run.result.capture_s / 60, !row.run.measured            ? "  (counted, not measured)"
                   : row.run.result.budget_reached ? "  (pattern budget reached)"
                                                   : ""));
      }
      report.rows.push_back(std::move(row));
    }
    for (double tol : o.sweep_tolerances) {
      std::unique_ptr<Measurement> meas = scene.make();
      AcquisitionOptions ao = o.hierarchical;
      ao.test.tolerance = tol;
      const AcquisitionResult r = Acquire(*meas, ao);
      report.sweep.push_back({scene.name, tol, r.patterns, r.relit_error, r.error, r.storage_bytes});
      if (log)
        log(Format("%-16s sweep     tolerance %-6g %6lld patterns  relit error %s", scene.name.c_str(), tol,
                   static_cast<long long>(r.patterns), Error(r.relit_error).c_str()));
    }
  }
  return report;
}

std::string TableMarkdown(const BenchReport& r) {
  std::string s;
  // Table 1 of the paper, one row per scene: patterns per method against brute force.
  s += "| scene | rays | brute force | dual | symmetric | lanczos | symmetric vs brute | storage MB (symmetric) | relit error (symmetric) | engine s | capture min |\n";
  s += "|---|---|---|---|---|---|---|---|---|---|---|\n";
  for (const std::string& scene : Scenes(r)) {
    const BenchRow* any = nullptr;
    for (const BenchRow& row : r.rows)
      if (row.scene == scene) any = any ? any : &row;
    if (!any) continue;
    auto patterns = [&](Method m) {
      const BenchRow* row = Find(r, scene, m);
      return row ? Format("%lld", static_cast<long long>(row->run.result.patterns)) : std::string("-");
    };
    const BenchRow* sym = Find(r, scene, Method::kSymmetric);
    const int64_t rays = int64_t(any->width) * any->height;
    s += Format("| %s | %lld (%dx%d) | %s | %s | %s | %s | ", scene.c_str(), static_cast<long long>(rays),
                any->width, any->height, patterns(Method::kBrute).c_str(), patterns(Method::kDual).c_str(),
                patterns(Method::kSymmetric).c_str(), patterns(Method::kLanczos).c_str());
    if (sym) {
      const AcquisitionResult& a = sym->run.result;
      s += Format("%.1fx | %.2f | %s | %.2f | %.1f |\n", double(rays) / double(a.patterns),
                  double(a.storage_bytes) / 1e6, Error(a.relit_error).c_str(), a.engine_s, a.capture_s / 60);
    } else {
      s += "- | - | - | - | - |\n";
    }
  }
  s += "\n| scene | method | patterns | ratio vs brute | storage MB | relit error | point | line | edge | broad | floodlit | validation estimate [5%, 95%] (captures) | true | engine s | capture min | exposures skipped |\n";
  s += "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  for (const BenchRow& row : r.rows) {
    const AcquisitionResult& a = row.run.result;
    s += Format("| %s | %s%s | %lld | %.1fx | %.2f | %s | %s | %s | %.2f | %.1f | %s |\n", row.scene.c_str(),
                MethodName(row.run.method),
                !row.run.measured ? " (counted)" : a.budget_reached ? " (budget reached)" : "",
                static_cast<long long>(a.patterns), double(a.brute_force_patterns) / double(std::max<int64_t>(a.patterns, 1)),
                double(a.storage_bytes) / 1e6, Error(a.relit_error).c_str(), ClassesMarkdown(a.error).c_str(),
                ValidationMarkdown(row.validation).c_str(), a.engine_s, a.capture_s / 60,
                row.exposures_skipped < 0 ? "n/a"
                                          : Format("%lld of %lld", static_cast<long long>(row.exposures_skipped),
                                                   static_cast<long long>(row.exposures_skipped + row.exposures_taken)).c_str());
  }
  return s;
}

std::string TableCsv(const BenchReport& r) {
  std::string s = "scene,width,height,channels,method,measured,patterns,brute_force_patterns,ratio,storage_bytes,"
                  "relit_error,point_error,line_error,edge_error,broad_error,floodlit_error,validation_estimate,"
                  "validation_low,validation_high,validation_captures,engine_s,capture_s,exposures_taken,"
                  "exposures_skipped\n";
  for (const BenchRow& row : r.rows) {
    const AcquisitionResult& a = row.run.result;
    const ValidationReport& v = row.validation;
    s += Format("%s,%d,%d,%d,%s,%d,%lld,%lld,%.6g,%lld,%s,%s,%s,%s,%s,%lld,%.6g,%.6g,%lld,%lld\n", row.scene.c_str(), row.width,
                row.height, row.channels, MethodName(row.run.method), row.run.measured ? 1 : 0,
                static_cast<long long>(a.patterns), static_cast<long long>(a.brute_force_patterns),
                double(a.brute_force_patterns) / double(std::max<int64_t>(a.patterns, 1)),
                static_cast<long long>(a.storage_bytes), ErrorCsv(a.relit_error).c_str(), ClassesCsv(a.error).c_str(),
                ErrorCsv(v.estimate).c_str(), ErrorCsv(v.low).c_str(), ErrorCsv(v.high).c_str(),
                static_cast<long long>(v.captures), a.engine_s, a.capture_s,
                static_cast<long long>(row.exposures_taken), static_cast<long long>(row.exposures_skipped));
  }
  return s;
}

std::string CurvesCsv(const BenchReport& r) {
  std::string s = "scene,method,step,patterns,cumulative_patterns,cumulative_engine_s,cumulative_capture_s,"
                  "cumulative_s,relit_error,point_error,line_error,edge_error,broad_error,floodlit_error\n";
  for (const BenchRow& row : r.rows) {
    int64_t patterns = 0;
    double engine = 0, capture = 0;
    for (const LevelStats& l : row.run.result.levels) {
      patterns += l.patterns;
      engine += l.engine_s;
      capture += l.capture_s;
      s += Format("%s,%s,%d,%lld,%lld,%.6g,%.6g,%.6g,%s,%s\n", row.scene.c_str(), MethodName(row.run.method), l.level,
                  static_cast<long long>(l.patterns), static_cast<long long>(patterns), engine, capture,
                  engine + capture, ErrorCsv(l.relit_error).c_str(), ClassesCsv(l.error).c_str());
    }
  }
  return s;
}

std::string SweepCsv(const BenchReport& r) {
  std::string s = "scene,tolerance,patterns,relit_error,point_error,line_error,edge_error,broad_error,floodlit_error,storage_bytes\n";
  for (const SweepPoint& p : r.sweep)
    s += Format("%s,%.6g,%lld,%s,%s,%lld\n", p.scene.c_str(), p.tolerance, static_cast<long long>(p.patterns),
                ErrorCsv(p.relit_error).c_str(), ClassesCsv(p.error).c_str(), static_cast<long long>(p.storage_bytes));
  return s;
}

std::string SavingsMarkdown(const BenchReport& r) {
  std::string s;
  for (const std::string& scene : Scenes(r)) {
    const BenchRow* sym = Find(r, scene, Method::kSymmetric);
    if (!sym) continue;
    const AcquisitionResult& a = sym->run.result;
    const int64_t n = int64_t(sym->width) * sym->height;
    const int64_t dense_bytes = n * n * sym->channels * 4;
    s += Format("### %s\n\n", scene.c_str());
    s += Format("Symmetric photography took %lld of the %lld brute-force patterns (%lld avoided) and stores "
                "%.2f MB instead of the dense %.2f MB (%.2f MB avoided).",
                static_cast<long long>(a.patterns), static_cast<long long>(n),
                static_cast<long long>(n - a.patterns), double(a.storage_bytes) / 1e6, double(dense_bytes) / 1e6,
                double(dense_bytes - a.storage_bytes) / 1e6);
    if (sym->exposures_skipped >= 0)
      s += Format(" Exposure planning left out %lld of %lld bracket exposures.",
                  static_cast<long long>(sym->exposures_skipped),
                  static_cast<long long>(sym->exposures_skipped + sym->exposures_taken));
    s += "\n\n| level | patterns | lit blocks | tested | rank-1 | empty | pixel | subdivided | left | relit error | point | line | edge | broad | floodlit |\n";
    s += "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";
    int64_t rank1 = 0, empty = 0;
    for (const LevelStats& l : a.levels) {
      rank1 += l.rank1;
      empty += l.empty;
      s += Format("| %d | %lld | %lld | %lld | %lld | %lld | %lld | %lld | %lld | %s | %s |\n", l.level,
                  static_cast<long long>(l.patterns), static_cast<long long>(l.lit_blocks),
                  static_cast<long long>(l.tested), static_cast<long long>(l.rank1), static_cast<long long>(l.empty),
                  static_cast<long long>(l.pixel), static_cast<long long>(l.subdivided),
                  static_cast<long long>(l.unresolved), Error(l.relit_error).c_str(), ClassesMarkdown(l.error).c_str());
    }
    s += Format("\n%lld blocks were resolved as rank-1 and %lld found empty before the pixel level; each is a "
                "part of T that needed no further patterns.\n\n",
                static_cast<long long>(rank1), static_cast<long long>(empty));
  }
  return s;
}

}  // namespace sp::core
