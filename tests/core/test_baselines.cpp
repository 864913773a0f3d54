// The baselines: brute force (one pattern per ray) and Lanczos with optical products.

#include <array>
#include <cmath>
#include <random>
#include <vector>

#include "core/baselines/brute_force.h"
#include "core/baselines/lanczos.h"
#include "core/engine/dense_measurement.h"
#include "core/engine/light_classes.h"
#include "tests/core/fixtures.h"
#include "tests/test_main.h"

using namespace sp::core;

namespace {

// T = U U^T with U (n x rank) positive: symmetric, rank `rank`.
DenseTransport LowRank(int w, int h, int rank, int channels) {
  std::mt19937 rng(sp::test::kSeed);
  std::uniform_real_distribution<double> uni(0.1, 1.0);
  DenseTransport t;
  t.width = w;
  t.height = h;
  for (int c = 0; c < channels; ++c) {
    Eigen::MatrixXd u(t.rays(), rank);
    for (int64_t i = 0; i < u.size(); ++i) u.data()[i] = uni(rng) / double(t.rays());
    t.channel.push_back((u * u.transpose()).cast<float>());
  }
  return t;
}

}  // namespace

class TestBaselines : public QObject {
  Q_OBJECT
 private slots:
  void lanczosRecoversALowRankTransport() {
    DenseMeasurement m(LowRank(12, 10, 3, 3), {});
    LanczosOptions o;
    o.pattern_budget = 40;
    const LanczosResult r = AcquireLanczos(m, o);
    // The Krylov space of the floodlit start is span{1} + range(U): 4 vectors, the floodlit one
    // and three signed ones (2 patterns each); float rounding may cost one more pair before
    // every channel breaks down. Far below the budget either way.
    QVERIFY2(r.patterns == 7 || r.patterns == 9, qPrintable(QString::number(r.patterns)));
    QCOMPARE(r.patterns, m.captures());
    QVERIFY2(r.relit_error < 1e-5, qPrintable(QString::number(r.relit_error)));
  }

  void lanczosCountsTwoPatternsPerSignedVector() {
    DenseMeasurement m(sp::test::SmoothGlow(12, 12, 1.0, 3.0, 1), {});
    LanczosOptions o;
    o.pattern_budget = 30;
    std::vector<LanczosStep> steps;
    const LanczosResult r = AcquireLanczos(m, o, [&](const LanczosStep& s) { steps.push_back(s); });
    QCOMPARE(r.patterns, int64_t(29));  // 1 + 2 * 14: a 30th capture would need a pair
    QCOMPARE(int(steps.size()), 15);
    for (size_t k = 0; k < steps.size(); ++k) QCOMPARE(steps[k].patterns, int64_t(1 + 2 * k));
    // More products, better model (the Krylov space grows).
    QVERIFY(steps.back().relit_error < steps.front().relit_error);
    QVERIFY(r.model.storage_bytes() > 0);
  }

  void lanczosNeverTakesMoreThanBruteForce() {
    // The default budget (200) on 5x3 rays: no more captures than the 15 of brute force.
    DenseMeasurement m(sp::test::SmoothGlow(5, 3, 1.0, 1.5, 1), {});
    const LanczosResult r = AcquireLanczos(m, LanczosOptions{});
    QVERIFY2(r.patterns <= 15, qPrintable(QString::number(r.patterns)));
    QCOMPARE(r.patterns, m.captures());
  }

  void lanczosRefusesAZeroBudget() {
    DenseMeasurement m(sp::test::Diagonal(4, 4, 1), {});
    LanczosOptions o;
    o.pattern_budget = 0;
    QVERIFY_THROWS_EXCEPTION(std::invalid_argument, AcquireLanczos(m, o));
  }

  void bruteForceIsExactWithoutNoise() {
    const DenseTransport t = sp::test::SmoothGlow(9, 7, 1.0, 2.0, 2);
    DenseMeasurement m(t, {});
    const BruteForceResult r = AcquireBruteForce(m, {});
    QCOMPARE(r.patterns, int64_t(63));
    QCOMPARE(r.captured, int64_t(63));
    QVERIFY(r.measured);
    QVERIFY(r.relit_error < 1e-6);
    QCOMPARE(r.storage_bytes, int64_t(63 * 63 * 4));
  }

  void bruteForceErrorIsTheNoise() {
    // With noise sigma per capture, a relit image sums n noisy columns weighted by p_j, so the
    // expected squared error of one probe is sigma^2 * n_pixels * channels * sum_j p_j^2; a
    // class's RMS relative error follows from its probes.
    const DenseTransport t = sp::test::SmoothGlow(16, 16, 1.0, 2.0, 3);
    const double sigma = 1e-3;
    DenseMeasurementOptions mo;
    mo.noise_sigma = sigma;
    DenseMeasurement m(t, mo);
    const BruteForceResult r = AcquireBruteForce(m, {});
    QVERIFY(r.error.valid());
    const std::vector<ClassPattern> probes = LightProbes(16, 16);
    std::array<double, kLightClassCount> sum{};
    std::array<int, kLightClassCount> count{};
    for (const ClassPattern& p : probes) {
      const Image pattern = p.Rasterize(16, 16);
      const double exact = m.Exact(pattern).squaredNorm();
      sum[size_t(p.cls)] += sigma * sigma * double(t.rays()) * t.channels() * pattern.squaredNorm() / exact;
      ++count[size_t(p.cls)];
    }
    for (LightClass c : {LightClass::kPoint, LightClass::kLine, LightClass::kEdge, LightClass::kBlock4,
                         LightClass::kSmooth}) {
      const double want = std::sqrt(sum[size_t(c)] / count[size_t(c)]);
      const double got = r.error.of(c).rms;
      QVERIFY2(std::abs(got / want - 1) < 0.25,
               qPrintable(QString("%1: error %2, expected %3").arg(LightClassName(c)).arg(got).arg(want)));
    }
  }

  void bruteForceCountOnly() {
    DenseMeasurementOptions mo;
    mo.seconds_per_capture = 2;
    DenseMeasurement m(sp::test::Diagonal(10, 10, 1), mo);
    BruteForceOptions o;
    o.measure = false;
    const BruteForceResult r = AcquireBruteForce(m, o);
    QCOMPARE(r.patterns, int64_t(100));
    QCOMPARE(r.captured, int64_t(1));
    QVERIFY(!r.measured);
    QCOMPARE(r.capture_s, 200.0);
    QCOMPARE(r.relit_error, -1.0);
  }
};

SP_TEST_MAIN(TestBaselines)
#include "test_baselines.moc"
