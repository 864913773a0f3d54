// Error by class of light and self-validation (core/engine/light_classes.h, self_validation.h).

#include <cmath>
#include <set>
#include <stdexcept>

#include "core/engine/acquisition.h"
#include "core/engine/dense_measurement.h"
#include "core/engine/forwarding_measurement.h"
#include "core/engine/light_classes.h"
#include "core/eval/self_validation.h"
#include "tests/core/fixtures.h"
#include "tests/test_main.h"

using namespace sp::core;

namespace {

int Count(const std::vector<ClassPattern>& probes, LightClass c) {
  int n = 0;
  for (const ClassPattern& p : probes) n += p.cls == c;
  return n;
}

// A tensor of `m` at a given tolerance (noise told to the engine by the measurement).
AcquisitionResult AcquireAt(Measurement& m, double tolerance) {
  AcquisitionOptions o;
  o.test.tolerance = tolerance;
  return Acquire(m, o);
}

using sp::test::ClaimedNoise;

}  // namespace

class TestLightClasses : public QObject {
  Q_OBJECT

 private slots:
  void namesRoundTrip() {
    for (LightClass c : AllLightClasses()) QCOMPARE(ParseLightClass(LightClassName(c)), c);
    QVERIFY_THROWS_EXCEPTION(std::invalid_argument, ParseLightClass("spot"));
    QVERIFY(IsBroad(LightClass::kBlock8) && IsBroad(LightClass::kSmooth));
    QVERIFY(!IsBroad(LightClass::kPoint) && !IsBroad(LightClass::kFloodlit) && !IsBroad(LightClass::kEdge));
  }

  void probesCoverEveryRayOnSmallSpaces() {
    const auto probes = LightProbes(16, 12);
    QCOMPARE(Count(probes, LightClass::kPoint), 16 * 12);
    QCOMPARE(Count(probes, LightClass::kLine), 16 + 12);
    QCOMPARE(Count(probes, LightClass::kEdge), 16);
    QCOMPARE(Count(probes, LightClass::kBlock16), 4);
    QCOMPARE(Count(probes, LightClass::kSmooth), 8);
    QCOMPARE(Count(probes, LightClass::kFloodlit), 1);
    std::set<std::pair<int, int>> seen;
    for (const ClassPattern& p : probes) {
      const Image img = p.Rasterize(16, 12);
      QCOMPARE(img.rows(), Eigen::Index(16 * 12));
      QVERIFY(img.minCoeff() >= 0 && img.maxCoeff() <= 1);
      QVERIFY(img.sum() > 0);
      if (p.cls == LightClass::kPoint) {
        QCOMPARE(img.sum(), 1.0);
        seen.insert({p.lit.x, p.lit.y});
      }
      if (p.cls == LightClass::kLine) QVERIFY(img.sum() == 16 || img.sum() == 12);
    }
    QCOMPARE(int(seen.size()), 16 * 12);
  }

  void probesAreSampledOnLargeSpaces() {
    const auto probes = LightProbes(80, 100);  // 8,000 rays, 180 lines
    QCOMPARE(Count(probes, LightClass::kPoint), 64);
    QCOMPARE(Count(probes, LightClass::kLine), 180);
    const auto again = LightProbes(80, 100);
    for (size_t k = 0; k < probes.size(); ++k) QVERIFY(probes[k].Rasterize(80, 100) == again[k].Rasterize(80, 100));
    const auto drawn = DrawProbes(80, 100, {LightClass::kPoint, LightClass::kEdge}, 5, 3);
    QCOMPARE(int(drawn.size()), 5);
    QCOMPARE(Count(drawn, LightClass::kPoint), 3);
    QVERIFY_THROWS_EXCEPTION(std::invalid_argument, DrawProbes(8, 8, {}, 2, 1));
  }

  void exactTensorHasNoError() {
    DenseMeasurement m(sp::test::SmoothGlow(12, 10, 1.0, 2.0, 4), {});
    const AcquisitionResult r = AcquireAt(m, 0.0);
    QVERIFY(r.error.valid());
    QVERIFY2(r.error.headline < 1e-5, qPrintable(QString::number(r.error.headline)));
    QVERIFY(r.error.entrywise >= 0 && r.error.entrywise < 1e-5);
    QCOMPARE(r.relit_error, r.error.headline);
    QCOMPARE(r.error.of(LightClass::kPoint).patterns, int64_t(120));
  }

  void pointLightSeesWhatBroadLightAverages() {
    // A loose tolerance accepts blocks that are rank-1 only on average: broad light hides it,
    // single rays do not, and the headline is the worst class.
    DenseMeasurement m(sp::test::BlurredGlow(16, 16, 1.0, 1.0, 5), {});
    const AcquisitionResult r = AcquireAt(m, 0.6);
    const ErrorByClass& e = r.error;
    QVERIFY(e.valid());
    const double point = e.of(LightClass::kPoint).rms;
    qInfo("point %.4f line %.4f broad %.4f floodlit %.4f entrywise %.4f indirect %.4f", point,
          e.of(LightClass::kLine).rms, e.broad, e.of(LightClass::kFloodlit).rms, e.entrywise, e.indirect);
    QVERIFY(point > 2 * e.broad);
    QVERIFY(e.of(LightClass::kPoint).worst >= point);
    double worst_class = 0;
    for (const ClassError& c : e.classes)
      if (c.cls != LightClass::kFloodlit) worst_class = std::max(worst_class, c.rms);
    QCOMPARE(e.headline, worst_class);
    // Every column compared: the entry-wise error is the point class pooled by energy.
    QVERIFY(e.entrywise > 0 && e.indirect > 0);
    // Per level too: the progressive approximation improves from level 0 on.
    QVERIFY(r.levels.front().error.of(LightClass::kPoint).rms > point);
  }

  void blackRaysAreSkipped() {
    sp::core::DenseTransport t = sp::test::Diagonal(6, 5, 2);
    t.channel[0](7, 7) = 0;        // ray 7 sees nothing
    t.channel[0](8, 8) = 1e-7f;    // ray 8 next to nothing: 1e-7 of the others' light
    t.channel[0](9, 9) = 1e-3f;    // ray 9 is dim, and counts
    DenseMeasurement m(t, {});
    const ErrorReference ref = ErrorReference::From(m);
    HierarchicalTensor empty(6, 5, 1);
    const ErrorByClass e = ref.Evaluate(empty, true);
    QCOMPARE(e.of(LightClass::kPoint).patterns, int64_t(28));
    QCOMPARE(e.of(LightClass::kPoint).skipped, int64_t(2));
    QVERIFY(std::isfinite(e.headline));
    QCOMPARE(e.of(LightClass::kPoint).rms, 1.0);  // a black tensor misses all the light
  }

  void dimLightIsJudgedOnItsOwnLight() {
    // A diagonal whose left half is 10^4 times dimmer than its right half. A model exact on the
    // bright pixels and 10% high on the dim ones: pooled, the dim miss is 1e-5 of the error
    // budget; on its own terms it is 10%.
    const int w = 8, h = 8;
    sp::core::DenseTransport t = sp::test::Diagonal(w, h, 2);
    Eigen::VectorXf gain(w * h);
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x) gain[y * w + x] = x < w / 2 ? 1e-4f : 1.0f;
    t.channel[0] = gain.asDiagonal() * t.channel[0];
    DenseMeasurement m(t, {});
    const ErrorReference ref = ErrorReference::From(m);
    const ErrorByClass e = ref.Evaluate([&](const Image& p) {
      Image out = m.Exact(p);
      for (Eigen::Index r = 0; r < out.rows(); ++r)
        if (gain[r] < 1) out.row(r) *= 1.1;
      return out;
    });
    QCOMPARE(e.dim_pixels, int64_t(w * h / 2));
    QVERIFY2(std::abs(e.dim - 0.1) < 1e-4, qPrintable(QString::number(e.dim)));
    QVERIFY(e.bright < 1e-6);
    QVERIFY(e.broad < 1e-3);  // broad light pools them: the dim miss does not show
    // Without dim pixels, no figure.
    const ErrorByClass flat = ErrorReference::From(DenseMeasurement(sp::test::Diagonal(w, h, 2), {}))
                                  .Evaluate([&](const Image& p) { return Image(p * 0.0); });
    QCOMPARE(flat.dim_pixels, int64_t(0));
    QCOMPARE(flat.dim, -1.0);
  }

  void allDarkSceneScoresZero() {
    sp::core::DenseTransport t = sp::test::Diagonal(4, 4, 2);
    t.channel[0].setZero();
    DenseMeasurement m(t, {});
    const AcquisitionResult r = Acquire(m, AcquisitionOptions{});
    QCOMPARE(r.relit_error, 0.0);
  }

  void validationEstimatesTheTrueError() {
    // 32x32 glow with noise; a loose tolerance gives an error well above the noise floor.
    DenseMeasurementOptions mo;
    mo.noise_sigma = 1e-4;
    mo.seed = 9;
    DenseMeasurement m(sp::test::BlurredGlow(32, 32, 1.0, 1.0, 6), mo);
    const AcquisitionResult r = AcquireAt(m, 0.5);
    const int64_t before = m.captures();
    ValidationOptions vo;
    vo.captures = 48;
    vo.first_sequence = r.patterns;
    const ValidationReport v = SelfValidate(m, *r.tensor, vo, &r.error);
    QCOMPARE(v.captures, int64_t(48));
    QCOMPARE(m.captures() - before, int64_t(48) + v.noise_check_captures);  // one repeat
    QCOMPARE(v.noise_check_captures, int64_t(1));
    QVERIFY(v.valid());
    for (const ClassEstimate& c : v.classes) {
      qInfo("%s: estimate %.4f [%.4f, %.4f] floor %.4f truth %.4f (%lld)", LightClassName(c.cls), c.estimate,
            c.low, c.high, c.noise_floor, c.truth, static_cast<long long>(c.captures));
      QVERIFY(c.low <= c.estimate && c.estimate <= c.high);
      if (c.cls == LightClass::kPoint || c.cls == LightClass::kLine) {
        QVERIFY(c.truth > c.noise_floor);
        QVERIFY2(c.estimate < 1.5 * c.truth && c.truth < 1.5 * c.estimate, LightClassName(c.cls));
      }
    }
    QVERIFY(v.truth > 0 && v.estimate < 1.5 * v.truth && v.truth < 1.5 * v.estimate);
  }

  void validationOfAnExactTensorIsAtTheFloor() {
    DenseMeasurementOptions mo;
    mo.noise_sigma = 1e-3;
    DenseMeasurement exact_source(sp::test::SmoothGlow(12, 12, 1.0, 2.0, 7), {});
    const AcquisitionResult r = AcquireAt(exact_source, 0.0);
    DenseMeasurement noisy(sp::test::SmoothGlow(12, 12, 1.0, 2.0, 7), mo);
    const ValidationReport v = SelfValidate(noisy, *r.tensor, ValidationOptions{});
    QVERIFY(v.valid());
    // The noise is subtracted: what remains is well below the floor a raw difference shows.
    QVERIFY2(v.estimate < 0.5 * v.noise_floor, qPrintable(QString("%1 vs floor %2").arg(v.estimate).arg(v.noise_floor)));
  }

  void noiseCheckCatchesAWrongNoiseModel() {
    // The same dense scene and noise; the measurement claims its variance right, 100 times too
    // large (a gain 100 times off) or 100 times too small. The repeated capture's difference
    // finds it, and the report calls the tensor suspect, saying why.
    DenseMeasurementOptions mo;
    mo.noise_sigma = 1e-3;
    DenseMeasurement exact_source(sp::test::SmoothGlow(12, 12, 1.0, 2.0, 7), {});
    const AcquisitionResult r = AcquireAt(exact_source, 0.0);
    for (const double claimed : {1.0, 100.0, 0.01}) {
      DenseMeasurement noisy(sp::test::SmoothGlow(12, 12, 1.0, 2.0, 7), mo);
      ClaimedNoise m(noisy, claimed);
      const ValidationReport v = SelfValidate(m, *r.tensor, ValidationOptions{});
      qInfo("claimed variance x%g: ratio %.4g over %lld values, suspect %d", claimed, v.noise_ratio,
            static_cast<long long>(v.noise_check_pixels), int(v.suspect));
      QCOMPARE(v.noise_check_captures, int64_t(1));
      QVERIFY(v.noise_check_pixels >= 16);
      QVERIFY(std::abs(std::log(v.noise_ratio * claimed)) < std::log(1.5));
      QCOMPARE(v.suspect, claimed != 1.0);
      QCOMPARE(v.suspect_reason.empty(), claimed == 1.0);
    }
    // Off, it captures nothing more.
    DenseMeasurement noisy(sp::test::SmoothGlow(12, 12, 1.0, 2.0, 7), mo);
    ValidationOptions off;
    off.noise_check = false;
    const ValidationReport v = SelfValidate(noisy, *r.tensor, off);
    QCOMPARE(v.noise_check_captures, int64_t(0));
    QCOMPARE(v.noise_ratio, -1.0);
  }

  void validationCountsLightBelowTheNoise() {
    // A scene whose rays are at the noise: the point captures cannot be scored, and say so.
    DenseMeasurementOptions mo;
    mo.noise_sigma = 1.0;
    DenseMeasurement m(sp::test::Diagonal(8, 8, 3), mo);
    HierarchicalTensor t(8, 8, 1);
    ValidationOptions vo;
    vo.captures = 8;
    vo.classes = {LightClass::kPoint};
    const ValidationReport v = SelfValidate(m, t, vo);
    QCOMPARE(int(v.classes.size()), 1);
    QCOMPARE(v.classes[0].captures + v.classes[0].below_noise, int64_t(8));
    QVERIFY(v.classes[0].below_noise >= 7);
  }

  void validationSeesAFewDimRays() {
    // A 32x32 diagonal scene whose column 20 (32 of 1,024 rays, 3%) is 100x dimmer than the rest,
    // and a model that is exact except 50% too bright there. The true point error is
    // sqrt(0.03 * 0.25) = 8.8%, all of it in the dim column; 12 uniformly drawn rays miss that
    // column seven times in ten. The brightness strata draw one of the dimmest 3% of rays.
    DenseTransport t;
    t.width = t.height = 32;
    Eigen::VectorXf diagonal = Eigen::VectorXf::Ones(t.rays());
    for (int y = 0; y < 32; ++y) diagonal(y * 32 + 20) = 0.01f;
    t.channel.push_back(Eigen::MatrixXf(diagonal.asDiagonal()));
    DenseMeasurementOptions mo;
    mo.noise_sigma = 1e-5;
    Eigen::VectorXd model = diagonal.cast<double>();
    for (int y = 0; y < 32; ++y) model(y * 32 + 20) *= 1.5;
    auto render = [&](const Image& p) { return Image(model.asDiagonal() * p); };
    const double truth = std::sqrt(32.0 / 1024.0 * 0.25);
    for (uint64_t seed : {1, 2, 3, 4, 5}) {
      DenseMeasurement m(t, mo);
      ValidationOptions vo;
      vo.captures = 12;
      vo.classes = {LightClass::kPoint};
      vo.seed = seed;
      const ValidationReport v = SelfValidate(m, render, vo);
      QCOMPARE(int(v.classes.size()), 1);
      const ClassEstimate& c = v.classes[0];
      qInfo("seed %llu: estimate %.4f [%.4f, %.4f], truth %.4f", static_cast<unsigned long long>(seed), c.estimate,
            c.low, c.high, truth);
      QCOMPARE(c.below_noise, int64_t(0));
      QVERIFY2(c.estimate < 1.5 * truth && truth < 1.5 * c.estimate, qPrintable(QString::number(c.estimate)));
      QVERIFY(c.low <= c.estimate && c.estimate <= c.high);
    }
    // With noise over the dim rays' light, their captures are not scored, and the estimate says
    // which share of the point light it leaves out: the dimmest stratum, a few percent.
    mo.noise_sigma = 0.01;
    DenseMeasurement noisy(t, mo);
    ValidationOptions vo;
    vo.captures = 12;
    vo.classes = {LightClass::kPoint};
    const ValidationReport v = SelfValidate(noisy, render, vo);
    const ClassEstimate& c = v.classes[0];
    QVERIFY(c.below_noise >= 1);
    QVERIFY2(c.unscored_share > 0 && c.unscored_share < 0.1, qPrintable(QString::number(c.unscored_share)));
  }

  void oneScoredPatternHasNoInterval() {
    DenseMeasurement m(sp::test::Diagonal(8, 8, 3), {});
    auto render = [&m](const Image& p) { return Image(0.5 * m.Exact(p)); };  // 50% too dark
    ValidationOptions vo;
    vo.captures = 1;
    vo.classes = {LightClass::kPoint};
    const ValidationReport v = SelfValidate(m, render, vo);
    QCOMPARE(v.classes[0].captures, int64_t(1));
    QVERIFY(v.classes[0].estimate > 0.4);
    QCOMPARE(v.classes[0].low, -1.0);
    QCOMPARE(v.classes[0].high, -1.0);
    QCOMPARE(v.low, -1.0);
  }

  void badValidationOptionsAreRefused() {
    DenseMeasurement m(sp::test::Diagonal(4, 4, 1), {});
    HierarchicalTensor t(4, 4, 1);
    ValidationOptions o;
    o.captures = 17;  // more than the 16 rays
    QVERIFY_THROWS_EXCEPTION(std::invalid_argument, SelfValidate(m, t, o));
    o.captures = 4;
    o.classes = {LightClass::kFloodlit};
    QVERIFY_THROWS_EXCEPTION(std::invalid_argument, SelfValidate(m, t, o));
    o.classes = {};
    QVERIFY_THROWS_EXCEPTION(std::invalid_argument, SelfValidate(m, t, o));
    QCOMPARE(m.captures(), int64_t(0));
    o.captures = 0;
    QCOMPARE(SelfValidate(m, t, o).captures, int64_t(0));
  }
};

SP_TEST_MAIN(TestLightClasses)
#include "test_light_classes.moc"
