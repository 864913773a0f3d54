// The engine at its defaults on scenes it was not built with: members of the foreign family
// (tests/support/foreign_scenes.h, a renderer of its own), RGB, noise 1e-4 of the brightest
// floodlit pixel. The members here are drawn from family seed 7; the defaults were judged on
// family 101 (foreign_bench), so these are held out.

#include <algorithm>
#include <cmath>

#include "core/engine/acquisition.h"
#include "core/engine/dense_measurement.h"
#include "core/engine/light_classes.h"
#include "core/eval/self_validation.h"
#include "tests/support/foreign_scenes.h"
#include "tests/test_main.h"

using namespace sp::core;

namespace {

constexpr uint64_t kFamily = 7;

struct Outcome {
  AcquisitionResult result;
  ValidationReport validation;
};

Outcome Run(int index, int size) {
  sp::foreign::ForeignSceneParams p = sp::foreign::Draw(kFamily, index, size, size, 3);
  p.noise_relative = 1e-4;
  DenseMeasurement m = sp::foreign::MakeForeignMeasurement(p);
  Outcome o;
  o.result = Acquire(m, AcquisitionOptions{});
  ValidationOptions vo;
  vo.first_sequence = o.result.patterns;
  o.validation = SelfValidate(m, *o.result.tensor, vo, &o.result.error);
  const ErrorByClass& e = o.result.error;
  qInfo("%s: %lld patterns (%.2fx), point %.2f%% line %.2f%% broad %.2f%%, validation %.2f%% [%.2f, %.2f] "
        "floor %.2f%% true %.2f%%",
        sp::foreign::Describe(p).c_str(), static_cast<long long>(o.result.patterns),
        double(o.result.brute_force_patterns) / double(o.result.patterns), 100 * e.of(LightClass::kPoint).rms,
        100 * e.of(LightClass::kLine).rms, 100 * e.broad, 100 * o.validation.estimate, 100 * o.validation.low,
        100 * o.validation.high, 100 * o.validation.noise_floor, 100 * o.validation.truth);
  return o;
}

// The bars: point <= 2.5% (the goal is 2%: 1.7-2.3% measured on these members), line <= 1.5%,
// broad <= 1%; the validation estimate within a factor 1.5 of the truth, where the truth stands
// above the noise floor; the guard quiet, and nothing suspect.
void CheckBars(const Outcome& o) {
  const ErrorByClass& e = o.result.error;
  QVERIFY(o.result.complete);
  QCOMPARE(o.result.guarded, int64_t(0));
  QVERIFY2(!o.result.suspect && !o.validation.suspect, o.result.suspect_reason.c_str());
  QVERIFY(e.valid());
  QVERIFY2(e.of(LightClass::kPoint).rms <= 0.025, "point light");
  QVERIFY2(e.of(LightClass::kLine).rms <= 0.015, "line light");
  QVERIFY2(e.broad <= 0.01, "broad light");
  const ValidationReport& v = o.validation;
  QVERIFY(v.valid());
  if (v.truth > v.noise_floor) QVERIFY2(v.estimate <= 1.5 * v.truth && v.truth <= 1.5 * v.estimate, "validation");
}

}  // namespace

class TestForeignFamily : public QObject {
  Q_OBJECT

 private slots:
  void defaultsMeetTheBarsAt32() {
    for (int k = 0; k < 3; ++k) CheckBars(Run(k, 32));
  }

  void defaultsMeetTheBarsAt64WithFourTimesFewerPatterns() {
    // The goal is 5x fewer than brute force; 4.3x is measured on this member.
    const Outcome o = Run(3, 64);
    CheckBars(o);
    QVERIFY2(o.result.patterns * 4 <= o.result.brute_force_patterns, "4x fewer than brute force");
  }
};

SP_TEST_MAIN(TestForeignFamily)
#include "test_foreign_family.moc"
