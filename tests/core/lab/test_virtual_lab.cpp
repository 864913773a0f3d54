// The virtual lab's camera: sensor noise against its model, the HDR merge (linear, unbiased,
// saturation-aware, calibrated variance), exposure planning, black-level subtraction,
// determinism, simulated time, the Bayer mosaic, refused options and finite output.

#include <cmath>
#include <functional>
#include <limits>
#include <map>
#include <memory>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "core/sensor/camera_model.h"
#include "core/sensor/hdr.h"
#include "core/sensor/repeat_noise.h"
#include "core/lab/virtual_lab.h"
#include "tests/test_main.h"

using namespace sp::core;

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kWhite = 1 / kPi;  // radiance of a white diffuse plane under the full projector
// Tolerance of a mean, in standard errors: a true effect of this size is missed rarely, a
// chance failure happens about once in 10^5 runs (and the seeds are fixed anyway).
constexpr double kSigmas = 4.5;

// A scene whose rays see only themselves: T = diag(albedo) per channel, with an optional
// uniform glow g 1 1^T / n (a symmetric inter-reflection): T p = albedo .* p + g mean(p).
class FlatScene : public SceneTransport {
 public:
  FlatScene(int w, int h, Eigen::RowVectorXd albedo, double glow = 0)
      : w_(w), h_(h), albedo_(std::move(albedo)), glow_(glow) {}
  int width() const override { return w_; }
  int height() const override { return h_; }
  int channels() const override { return int(albedo_.size()); }
  std::string name() const override { return "flat"; }
  std::string description() const override {
    return "a flat field, pixel by pixel, with a uniform glow";
  }
  Image Apply(const Image& p) const override {
    Image out(rays(), channels());
    for (int c = 0; c < channels(); ++c) {
      const auto pc = p.col(p.cols() == 1 ? 0 : c);
      out.col(c) = albedo_(c) * pc + Eigen::VectorXd::Constant(rays(), glow_ * pc.mean());
    }
    return out;
  }

 private:
  int w_, h_;
  Eigen::RowVectorXd albedo_;
  double glow_;
};

// A scene that returns NaN, to check that the lab refuses it.
class BrokenScene : public FlatScene {
 public:
  BrokenScene() : FlatScene(4, 4, Eigen::RowVectorXd::Constant(1, 0.3)) {}
  Image Apply(const Image& p) const override {
    Image out = FlatScene::Apply(p);
    out(5, 0) = std::numeric_limits<double>::quiet_NaN();
    return out;
  }
};

std::shared_ptr<const SceneTransport> Flat(int w, int h, double albedo, double glow = 0,
                                           int channels = 1) {
  return std::make_shared<FlatScene>(w, h, Eigen::RowVectorXd::Constant(channels, albedo), glow);
}

struct Stats {
  double mean = 0, var = 0, se = 0;
  int64_t n = 0;
};

Stats Of(const Eigen::ArrayXd& a) {
  Stats s;
  s.n = a.size();
  s.mean = a.mean();
  s.var = (a - s.mean).square().sum() / double(s.n - 1);
  s.se = std::sqrt(s.var / double(s.n));
  return s;
}

Eigen::ArrayXd Flatten(const Image& m) {
  return Eigen::Map<const Eigen::ArrayXd>(m.data(), m.size());
}

// Radiance that gives `electrons` mean photo-electrons at bracket exposure k.
double RadianceFor(double electrons, int k, const CameraModelOptions& o) {
  return electrons / (o.sensitivity_e_per_unit_us * o.exposure_us(k));
}

// Radiance at which bracket exposure k reaches saturation.
double SaturationRadiance(int k, const CameraModelOptions& o) {
  return RadianceFor(o.usable_e(), k, o);
}

HdrCapture Hdr(const Image& radiance, const ExposurePlan& plan, const CameraModelOptions& o,
               uint64_t capture) {
  return CaptureHdr(radiance, plan, o,
                    [&](int k) { return NoiseStream(sp::test::kSeed, 9, capture, uint64_t(k)); });
}

// Sets one option by name (for the refused-options table).
void Set(CameraModelOptions& o, const QString& field, double v) {
  const std::map<QString, std::function<void()>> setters = {
      {"bits", [&] { o.bits = int(v); }},
      {"full_well_e", [&] { o.full_well_e = v; }},
      {"gain_e_per_dn", [&] { o.gain_e_per_dn = v; }},
      {"read_noise_e", [&] { o.read_noise_e = v; }},
      {"dark_level_dn", [&] { o.dark_level_dn = v; }},
      {"sensitivity_e_per_unit_us", [&] { o.sensitivity_e_per_unit_us = v; }},
      {"base_exposure_us", [&] { o.base_exposure_us = v; }},
      {"bracket_stops", [&] { o.bracket_stops = v; }},
      {"max_exposures", [&] { o.max_exposures = int(v); }},
      {"exposures_above_base", [&] { o.exposures_above_base = int(v); }},
      {"overhead_per_exposure_s", [&] { o.overhead_per_exposure_s = v; }},
      {"overhead_per_hdr_s", [&] { o.overhead_per_hdr_s = v; }},
      {"projector_black_level", [&] { o.projector_black_level = v; }},
      {"black_frame_captures", [&] { o.black_frame_captures = int(v); }},
      {"plan_headroom", [&] { o.plan_headroom = v; }},
      {"plan_dim_fraction", [&] { o.plan_dim_fraction = v; }},
      {"extend_above_fraction", [&] { o.extend_above_fraction = v; }},
      {"certify_sigmas", [&] { o.certify_sigmas = v; }},
  };
  setters.at(field)();
}

// Errors of repeated captures of one pattern against the exact T p.
struct Errors {
  Eigen::ArrayXd z;     // (value - exact) / predicted sd, every pixel, channel and capture
  Eigen::ArrayXd mean;  // value - exact averaged over the captures, per pixel and channel
};

// Pixels within `border` of the image edge are left out.
Errors Measure(VirtualLab& lab, const Pattern& pattern, int captures, int border = 0) {
  const int w = lab.width(), h = lab.height();
  std::vector<int64_t> rows;
  for (int y = border; y < h - border; ++y)
    for (int x = border; x < w - border; ++x) rows.push_back(int64_t(y) * w + x);
  const Image full = lab.Exact(pattern.Rasterize(w, h));
  const Image exact = full(rows, Eigen::all);
  Errors e;
  e.z.resize(exact.size() * captures);
  e.mean = Eigen::ArrayXd::Zero(exact.size());
  for (int k = 0; k < captures; ++k) {
    const Capture c = lab.Acquire(pattern);
    const Eigen::ArrayXd err = Flatten(c.value(rows, Eigen::all) - exact);
    e.z.segment(k * exact.size(), exact.size()) =
        err / Flatten(c.variance(rows, Eigen::all)).sqrt();
    e.mean += err / captures;
  }
  return e;
}

// Checks that a pattern's captures are unbiased and their variance calibrated. The mean error
// is tested per pixel-average (the captures of one pixel share the black frame's error); the
// mean z-score is not, as an estimated sd correlates with its value (shot noise). A Bayer
// sensor's demosaiced neighbours share samples: `se_factor` 2 allows for that correlation.
QString CheckCalibrated(const Errors& e, double se_factor = 1) {
  if (!e.z.allFinite()) return "non-finite z-score";
  const Stats m = Of(e.mean), z = Of(e.z);
  if (!(std::abs(m.mean) < kSigmas * se_factor * m.se))
    return QString("mean error %1, %2 standard errors").arg(m.mean).arg(m.mean / m.se);
  if (!(std::abs(z.var - 1) < 0.1))
    return QString("var z %1: the predicted sd is mis-scaled").arg(z.var);
  return {};
}

}  // namespace

class TestVirtualLab : public QObject {
  Q_OBJECT

 private slots:
  // --- Options ---
  void badOptionsRefused_data() {
    QTest::addColumn<QString>("field");
    QTest::addColumn<double>("value");
    QTest::newRow("bits") << "bits" << 20.0;
    QTest::newRow("full well") << "full_well_e" << -1.0;
    QTest::newRow("gain") << "gain_e_per_dn" << 0.0;
    QTest::newRow("read noise") << "read_noise_e" << -2.0;
    QTest::newRow("dark level clips noise") << "dark_level_dn" << 3.0;
    QTest::newRow("sensitivity") << "sensitivity_e_per_unit_us" << std::nan("");
    QTest::newRow("base exposure") << "base_exposure_us" << 0.0;
    QTest::newRow("bracket stops") << "bracket_stops" << 0.0;
    QTest::newRow("max exposures") << "max_exposures" << 0.0;
    QTest::newRow("exposures above base") << "exposures_above_base" << 9.0;
    QTest::newRow("overhead per exposure") << "overhead_per_exposure_s" << -0.1;
    QTest::newRow("overhead per image")
        << "overhead_per_hdr_s" << std::numeric_limits<double>::infinity();
    QTest::newRow("projector black level") << "projector_black_level" << 1.0;
    QTest::newRow("black frames") << "black_frame_captures" << 0.0;
    QTest::newRow("headroom") << "plan_headroom" << 0.0;
    QTest::newRow("dim fraction") << "plan_dim_fraction" << 1.5;
    QTest::newRow("extension") << "extend_above_fraction" << -1.0;
    QTest::newRow("certification") << "certify_sigmas" << 0.0;
  }
  void badOptionsRefused() {
    QFETCH(QString, field);
    QFETCH(double, value);
    CameraModelOptions o;
    Set(o, field, value);
    try {
      o.Check();
      QFAIL("Check() accepted a bad value");
    } catch (const std::invalid_argument& e) {
      const QString what = e.what();
      QVERIFY2(what.contains(field), qPrintable(what));
      QVERIFY2(what.size() > field.size() + 20, qPrintable(what));  // a sentence, not a name
    }
    QVERIFY_THROWS_EXCEPTION(std::invalid_argument, VirtualLab(Flat(4, 4, 0.3), o, 1));
  }

  void labRefusesBadConstruction() {
    QVERIFY_THROWS_EXCEPTION(std::invalid_argument, VirtualLab(nullptr, CameraModelOptions{}, 1));
    CameraModelOptions o;
    o.bayer = true;
    QVERIFY_THROWS_EXCEPTION(std::invalid_argument, VirtualLab(Flat(1, 8, 0.3, 0, 3), o, 1));
    VirtualLab grey(Flat(1, 8, 0.3), o, 1);  // a monochrome scene ignores the mosaic
    QCOMPARE(grey.channels(), 1);
  }

  void defaultsAreThoseOfARealRig() {
    const CameraModelOptions o;
    o.Check();
    // White at the base exposure fills about half of the 12-bit range.
    const double dn = ExpectedDn(MeanElectrons(kWhite, o.base_exposure_us, o), o);
    QVERIFY2(dn > 0.45 * o.max_dn() && dn < 0.55 * o.max_dn(),
             qPrintable(QString("white at %1 DN").arg(dn)));
    // The bracket: longest first, a factor of 4 between neighbours, the base among them.
    const std::vector<double> b = o.Bracket();
    QCOMPARE(int(b.size()), o.max_exposures);
    for (size_t k = 1; k < b.size(); ++k) QVERIFY(std::abs(b[k - 1] / b[k] - 4) < 1e-9);
    QCOMPARE(b[size_t(o.exposures_above_base)], o.base_exposure_us);
    // The simulated time of one HDR image: per-image overhead + exposures + per-exposure overheads.
    double expected = o.overhead_per_hdr_s;
    for (double t : b) expected += t * 1e-6 + o.overhead_per_exposure_s;
    QCOMPARE(o.FullBracketSeconds(), expected);
    // The full bracket is the worst case; planned images take less (the paper's rig: 2 s).
    QVERIFY2(o.FullBracketSeconds() >= 2.0 && o.FullBracketSeconds() <= 3.5,
             qPrintable(QString("full bracket %1 s, expected 2 to 3.5 s").arg(o.FullBracketSeconds())));
    QCOMPARE(o.HdrSeconds({1000.0}), o.overhead_per_hdr_s + 0.001 + o.overhead_per_exposure_s);
  }

  // --- One exposure ---
  void sensorNoiseMatchesModel_data() {
    QTest::addColumn<double>("electrons");
    QTest::newRow("dark") << 0.0;
    QTest::newRow("3 e (exact Poisson)") << 3.0;
    QTest::newRow("29 e (exact Poisson)") << 29.0;
    QTest::newRow("31 e (Gaussian)") << 31.0;
    QTest::newRow("300 e") << 300.0;
    QTest::newRow("3000 e") << 3000.0;
    QTest::newRow("9000 e (near full scale)") << 9000.0;
  }
  void sensorNoiseMatchesModel() {
    QFETCH(double, electrons);
    const CameraModelOptions o;
    const int k = 2;
    const int n = 200000;
    NoiseStream noise(sp::test::kSeed, 1, 0, uint64_t(electrons));
    const Frame f = SimulateExposure(Image::Constant(n, 1, RadianceFor(electrons, k, o)),
                                     o.exposure_us(k), o, noise);
    const Stats s = Of(f.dn.cast<double>().reshaped());
    // Mean: dark level + electrons / gain. Variance: shot + read + quantisation, in DN^2.
    const double want_mean = ExpectedDn(electrons, o), want_var = DnVariance(electrons, o);
    QVERIFY2(
        std::abs(s.mean - want_mean) < kSigmas * s.se,
        qPrintable(QString("mean %1 DN, model %2 DN, se %3").arg(s.mean).arg(want_mean).arg(s.se)));
    const double var_se = want_var * std::sqrt(2.0 / n);
    QVERIFY2(std::abs(s.var - want_var) < kSigmas * var_se + 0.01 * want_var,
             qPrintable(QString("variance %1 DN^2, model %2 DN^2").arg(s.var).arg(want_var)));
    QCOMPARE(int64_t((f.dn.cast<int>() >= o.saturation_dn()).count()), int64_t(0));
  }

  void shotNoiseIsPoisson() {
    // Without read noise and at 1 e/DN, DN - dark counts the electrons: check the law itself.
    CameraModelOptions o;
    o.read_noise_e = 0;
    o.gain_e_per_dn = 1;
    o.full_well_e = 4000;
    o.Check();
    const double mean = 2.5;
    const int n = 200000;
    NoiseStream noise(sp::test::kSeed, 2, 0, 0);
    const Frame f = SimulateExposure(Image::Constant(n, 1, RadianceFor(mean, 0, o)),
                                     o.exposure_us(0), o, noise);
    double pmf = std::exp(-mean);
    for (int e = 0; e <= 8; ++e) {
      if (e > 0) pmf *= mean / e;
      const double freq = double((f.dn.cast<int>() == int(o.dark_level_dn) + e).count()) / n;
      const double se = std::sqrt(pmf * (1 - pmf) / n);
      QVERIFY2(std::abs(freq - pmf) < kSigmas * se,
               qPrintable(QString("P(%1 e) = %2, Poisson %3").arg(e).arg(freq).arg(pmf)));
    }
  }

  void saturationIsFlagged() {
    const CameraModelOptions o;
    NoiseStream noise(sp::test::kSeed, 3, 0, 0);
    const Frame f = SimulateExposure(Image::Constant(1000, 1, 2 * SaturationRadiance(0, o)),
                                     o.exposure_us(0), o, noise);
    QCOMPARE(int(f.dn.maxCoeff()), o.max_dn());
    QCOMPARE(int(f.dn.minCoeff()), o.max_dn());
    QVERIFY(IsSaturated(f.dn(0, 0), o));
    QVERIFY_THROWS_EXCEPTION(std::invalid_argument,
                             SimulateExposure(Image::Constant(2, 1, std::nan("")), 100, o, noise));
  }

  // --- HDR merge ---
  void mergeIsUnbiasedAcrossItsRange_data() {
    QTest::addColumn<double>("radiance");
    QTest::addColumn<bool>("planned");
    const CameraModelOptions o;
    for (bool planned : {false, true}) {
      const char* how = planned ? "planned" : "full bracket";
      for (double level : {1e-5, 1e-4, 1e-3, 1e-2, 0.1, 1.0, 10.0, 100.0})
        QTest::newRow(qPrintable(QString("%1 x white, %2").arg(level).arg(how)))
            << level * kWhite << planned;
      // Just below, at and just above the saturation of each exposure but the shortest: where a
      // merge that drops saturated values by their own DN is biased.
      for (int k = 0; k + 1 < o.max_exposures; ++k)
        for (double f : {0.97, 1.0, 1.03})
          QTest::newRow(
              qPrintable(QString("%1 x saturation of exposure %2, %3").arg(f).arg(k).arg(how)))
              << f * SaturationRadiance(k, o) << planned;
    }
  }
  void mergeIsUnbiasedAcrossItsRange() {
    QFETCH(double, radiance);
    QFETCH(bool, planned);
    const CameraModelOptions o;
    const int n = 100000;
    const ExposurePlan plan = planned ? PlanExposures(radiance, radiance, o) : FullBracket(o);
    const HdrCapture h = Hdr(Image::Constant(n, 1, radiance), plan, o, uint64_t(radiance * 1e6));
    const Stats s = Of(Flatten(h.image.value));
    QVERIFY2(std::abs(s.mean - radiance) < kSigmas * s.se,
             qPrintable(QString("mean %1, truth %2: %3 standard errors off")
                            .arg(s.mean)
                            .arg(radiance)
                            .arg((s.mean - radiance) / s.se)));
    QCOMPARE(h.image.saturated_count, int64_t(0));
    // The variance estimate matches the scatter.
    const double predicted = h.image.variance.mean();
    QVERIFY2(std::abs(s.var / predicted - 1) < 0.05,
             qPrintable(QString("empirical variance %1, estimated %2").arg(s.var).arg(predicted)));
  }

  void mergeIsLinear_data() {
    QTest::addColumn<double>("radiance");
    for (double level : {1e-3, 0.03, 0.3, 3.0, 30.0})
      QTest::newRow(qPrintable(QString("%1 x white").arg(level))) << level * kWhite;
  }
  void mergeIsLinear() {
    QFETCH(double, radiance);
    const CameraModelOptions o;
    const int n = 100000;
    const Stats once =
        Of(Flatten(Hdr(Image::Constant(n, 1, radiance), FullBracket(o), o, 1).image.value));
    const Stats twice =
        Of(Flatten(Hdr(Image::Constant(n, 1, 2 * radiance), FullBracket(o), o, 2).image.value));
    const double se = std::sqrt(twice.se * twice.se + 4 * once.se * once.se);
    QVERIFY2(
        std::abs(twice.mean - 2 * once.mean) < kSigmas * se,
        qPrintable(QString("merge(2L) = %1, 2 merge(L) = %2").arg(twice.mean).arg(2 * once.mean)));
  }

  void saturatedPixelRecoveredFromShortExposures() {
    const CameraModelOptions o;
    const int n = 20000;
    const double bright = 50 * kWhite, dim = 1e-3 * kWhite;
    Image radiance(2 * n, 1);
    radiance.topRows(n).setConstant(bright);
    radiance.bottomRows(n).setConstant(dim);
    const HdrCapture h = Hdr(radiance, FullBracket(o), o, 3);
    // The bright pixels saturate the three longest exposures...
    QVERIFY(SaturationRadiance(2, o) < bright);
    // ... and are measured from the short ones, unbiased and unflagged.
    const Stats b = Of(Flatten(h.image.value.topRows(n))),
                d = Of(Flatten(h.image.value.bottomRows(n)));
    QCOMPARE(h.image.saturated_count, int64_t(0));
    QVERIFY2(std::abs(b.mean - bright) < kSigmas * b.se,
             qPrintable(QString("bright %1 of %2").arg(b.mean).arg(bright)));
    QVERIFY2(std::abs(d.mean - dim) < kSigmas * d.se,
             qPrintable(QString("dim %1 of %2").arg(d.mean).arg(dim)));
    // The dim pixels next to them still get the long exposure's low noise.
    QVERIFY(d.var < 2 * RadianceVariance(dim, o.exposure_us(0), o));
  }

  void saturatedEverywhereIsFlaggedAndFinite() {
    const CameraModelOptions o;
    const double radiance = 1e3 * SaturationRadiance(o.max_exposures - 1, o);
    const HdrCapture h = Hdr(Image::Constant(100, 2, radiance), FullBracket(o), o, 4);
    QCOMPARE(h.image.saturated_count, int64_t(200));
    QVERIFY((h.image.saturated.array() == 1).all());
    // The shortest exposure's clip value, a lower bound with a variance to match.
    const double clip = DnToRadiance(o.max_dn(), o.exposure_us(o.max_exposures - 1), o);
    QVERIFY(std::abs(h.image.value(0, 0) - clip) <= 1e-9 * clip);
    QVERIFY(h.image.value.allFinite() && h.image.variance.allFinite());
    QVERIFY((h.image.variance.array() >= clip * clip).all());
  }

  void captureFlagsSaturatedValues_data() {
    QTest::addColumn<bool>("bayer");
    QTest::newRow("monochrome") << false;
    QTest::newRow("bayer") << true;
  }
  void captureFlagsSaturatedValues() {
    // The capture tells the engine which values are only lower bounds: exactly those the merge
    // found saturated at every exposure (through a mosaic, every colour value a saturated sample
    // enters). Half the plane is far brighter than the shortest exposure can take.
    QFETCH(bool, bayer);
    CameraModelOptions o;
    o.bayer = bayer;
    o.projector_black_level = 0;
    const int channels = bayer ? 3 : 1;
    const double albedo = 1e3 * SaturationRadiance(o.max_exposures - 1, o) / kWhite;
    VirtualLab hot(Flat(8, 8, albedo, 0, channels), o, sp::test::kSeed);
    // Dark, nothing is flagged.
    QCOMPARE(hot.Acquire(Pattern::Full(Image::Zero(64, 1))).saturated.size(), Eigen::Index(0));
    Image p = Image::Zero(64, 1);
    for (int i = 0; i < 32; ++i) p(i, 0) = 1;
    const Capture c = hot.Acquire(Pattern::Full(p));
    QCOMPARE(c.saturated.rows(), Eigen::Index(64));
    QCOMPARE(c.saturated.cols(), Eigen::Index(channels));
    const int64_t flagged = (c.saturated != 0).count();
    QVERIFY(flagged > 0);
    for (int i = 0; i < 64; ++i)
      for (int ch = 0; ch < channels; ++ch) {
        if (i < 32) QVERIFY2(c.saturated(i, ch) == 1, qPrintable(QString("ray %1 channel %2").arg(i).arg(ch)));
        // Unlit rows two or more away from the lit half (the demosaic reads one row around).
        if (i >= 48) QVERIFY2(c.saturated(i, ch) == 0, qPrintable(QString("ray %1 channel %2").arg(i).arg(ch)));
      }
    if (!bayer) QCOMPARE(flagged, hot.saturated_values());
  }

  void mergeRefusesBadFrames() {
    const CameraModelOptions o;
    QVERIFY_THROWS_EXCEPTION(std::invalid_argument, MergeExposures({}, o));
    Frame a{1000, DnImage::Constant(4, 1, 100)}, b{1000, DnImage::Constant(4, 1, 200)};
    QVERIFY_THROWS_EXCEPTION(std::invalid_argument, MergeExposures({a, b}, o));  // same exposure
    b = Frame{250, DnImage::Constant(5, 1, 200)};
    QVERIFY_THROWS_EXCEPTION(std::invalid_argument, MergeExposures({a, b}, o));  // sizes differ
  }

  // --- Noise from repeats ---
  // Repeats of values whose noise the model has wrong by 100x, in a shape it does not know (a
  // floor and a slope, the model a slope only): the pooled variance of the mean is right
  // within ~10% in units of the error, where the model's is 100x off. Repeats that agree (a
  // screen grab's) get the floor, saturated values keep their flag and the model's variance.
  void repeatsMeasureTheNoise() {
    const int n = 4, rows = 20000;
    std::mt19937_64 rng(5);
    std::normal_distribution<double> normal;
    Image truth(rows, 1), sigma2(rows, 1);
    for (int i = 0; i < rows; ++i) {
      truth(i, 0) = 0.001 * double(i % 1000);
      sigma2(i, 0) = 1e-6 + 1e-4 * truth(i, 0);
    }
    std::vector<HdrImage> repeats(n);
    for (HdrImage& h : repeats) {
      h.value = truth;
      for (int i = 0; i < rows; ++i) h.value(i, 0) += std::sqrt(sigma2(i, 0)) * normal(rng);
      h.variance = 1e-6 * (h.value.array().abs() + 1e-3).matrix();  // 100x off, shape wrong
      h.saturated.setZero(rows, 1);
    }
    repeats[2].saturated(7, 0) = 1;
    RepeatNoise r = MeanOfRepeats(repeats, 0);
    QCOMPARE(r.pooled, int64_t(rows - 1));
    QCOMPARE(r.image.saturated_count, int64_t(1));
    QCOMPARE(int(r.image.saturated(7, 0)), 1);
    double z2 = 0, model_z2 = 0;
    for (int i = 0; i < rows; ++i) {
      if (i == 7) continue;
      const double e2 = std::pow(r.image.value(i, 0) - truth(i, 0), 2);
      z2 += e2 / r.image.variance(i, 0);
      double model = 0;
      for (const HdrImage& h : repeats) model += h.variance(i, 0) / (n * n);
      model_z2 += e2 / model;
    }
    z2 /= rows - 1;
    model_z2 /= rows - 1;
    qInfo("z mean square %.3f pooled, %.3g with the model's variance; measured / model %.3g", z2,
          model_z2, r.measured_sum / r.model_sum);
    QVERIFY2(z2 > 0.9 && z2 < 1.15, qPrintable(QString("z mean square %1").arg(z2)));
    QVERIFY(model_z2 > 20);
    QVERIFY(AllFinite(r.image.variance) && (r.image.variance.array() > 0).all());

    for (HdrImage& h : repeats) h.value = truth;  // repeats that agree
    r = MeanOfRepeats(repeats, 2.5e-7);
    QCOMPARE(r.measured_sum, 0.0);
    QCOMPARE(r.image.variance(3, 0), 2.5e-7);
    r = MeanOfRepeats(repeats, 0);
    QVERIFY((r.image.variance.array() > 0).all());  // never 0, even with no floor

    QVERIFY_THROWS_EXCEPTION(std::invalid_argument, MeanOfRepeats({repeats[0]}, 0));
    repeats[1].value.conservativeResize(rows - 1, 1);
    QVERIFY_THROWS_EXCEPTION(std::invalid_argument, MeanOfRepeats(repeats, 0));
    QVERIFY_THROWS_EXCEPTION(std::invalid_argument,
                             MeanOfRepeats({repeats[0], repeats[0]}, std::nan("")));
  }

  // --- Planning ---
  void planLeavesOutUnneededExposures_data() {
    QTest::addColumn<double>("max");
    QTest::addColumn<double>("min");
    QTest::addColumn<int>("skippedAtLeast");
    QTest::newRow("nothing predicted") << 0.0 << 0.0 << 0;
    QTest::newRow("dim only") << 2e-3 * kWhite << 1e-3 * kWhite << 4;
    QTest::newRow("bright only") << 30 * kWhite << 10 * kWhite << 4;
    QTest::newRow("white, narrow") << kWhite << 0.5 * kWhite << 4;
    QTest::newRow("wide range") << 30 * kWhite << 1e-3 * kWhite << 0;
    QTest::newRow("beyond the bracket") << 1e5 * kWhite << 1e5 * kWhite << 6;
  }
  void planLeavesOutUnneededExposures() {
    QFETCH(double, max);
    QFETCH(double, min);
    QFETCH(int, skippedAtLeast);
    const CameraModelOptions o;
    const ExposurePlan p = PlanExposures(max, min, o);
    QVERIFY(!p.bracket_index.empty());
    for (size_t i = 1; i < p.bracket_index.size(); ++i)
      QCOMPARE(p.bracket_index[i], p.bracket_index[i - 1] + 1);
    QVERIFY2(p.skipped(o) >= skippedAtLeast, qPrintable(QString("skipped %1").arg(p.skipped(o))));
    if (!(max > 0)) {
      QVERIFY(p.full_bracket);
      QCOMPARE(p.skipped(o), 0);
      return;
    }
    const int last = o.max_exposures - 1, shortest = p.bracket_index.back();
    // The exposure kept for the brightest pixel (one above the pilot) holds it below the
    // headroom...
    const int need = shortest == last && p.bracket_index.size() == 1 ? shortest : shortest - 1;
    if (need < last || MeanElectrons(max, o.exposure_us(last), o) <= o.plan_headroom * o.usable_e())
      QVERIFY(MeanElectrons(max, o.exposure_us(need), o) <= o.plan_headroom * o.usable_e());
    // ... and is the longest that does.
    if (need > 0)
      QVERIFY(MeanElectrons(max, o.exposure_us(need - 1), o) > o.plan_headroom * o.usable_e());
    // The longest exposure taken gives the dimmest pixel enough light, or is the longest there is;
    // one step shorter would not.
    const int longest = p.bracket_index.front();
    if (longest > 0 && longest < need)
      QVERIFY(MeanElectrons(min, o.exposure_us(longest), o) >= o.plan_dim_fraction * o.usable_e());
    if (longest < need)
      QVERIFY(MeanElectrons(min, o.exposure_us(longest + 1), o) <
              o.plan_dim_fraction * o.usable_e());
    if (QTest::currentDataTag() == QString("dim only"))
      QCOMPARE(longest, 0);  // skips the short ones
    if (QTest::currentDataTag() == QString("bright only"))
      QVERIFY(longest >= 3);  // skips the long ones
  }

  void plannedExposuresMergeUnbiased() {
    // A bright-only and a dim-only image measured with their plans: right values, fewer frames.
    const CameraModelOptions o;
    for (double radiance : {20 * kWhite, 1e-3 * kWhite}) {
      const ExposurePlan plan = PlanExposures(radiance, radiance, o);
      const HdrCapture h = Hdr(Image::Constant(50000, 1, radiance), plan, o, 5);
      QVERIFY(h.bracket_index.size() <= 2);
      QCOMPARE(h.extended, 0);
      const Stats s = Of(Flatten(h.image.value));
      QVERIFY2(std::abs(s.mean - radiance) < kSigmas * s.se,
               qPrintable(QString("%1 of %2").arg(s.mean).arg(radiance)));
      QVERIFY(h.simulated_s < o.FullBracketSeconds() - 4 * o.overhead_per_exposure_s);
    }
  }

  void brighterThanPlannedIsExtended() {
    // Planned for 1/100 of the true radiance: the capture adds shorter exposures until the
    // shortest has room, and nothing is saturated or biased.
    const CameraModelOptions o;
    const double radiance = 10 * kWhite;
    const ExposurePlan plan = PlanExposures(radiance / 100, radiance / 100, o);
    const HdrCapture h = Hdr(Image::Constant(50000, 1, radiance), plan, o, 6);
    QVERIFY(h.extended >= 2);
    QCOMPARE(h.image.saturated_count, int64_t(0));
    const Stats s = Of(Flatten(h.image.value));
    QVERIFY2(std::abs(s.mean - radiance) < kSigmas * s.se,
             qPrintable(QString("%1 of %2").arg(s.mean).arg(radiance)));
  }

  // --- The lab ---
  void blackLevelIsSubtracted() {
    // A black scene reads 0; a lit scene under the all-black pattern reads 0 too, although the
    // camera sees the projector's black level there (b T 1).
    for (double albedo : {0.0, 0.8}) {
      VirtualLab lab(Flat(32, 32, albedo, 0.2 * albedo), CameraModelOptions{}, sp::test::kSeed);
      Eigen::ArrayXd all(0);
      for (int k = 0; k < 4; ++k) {
        const Capture c = lab.Acquire(Pattern::Full(Image::Zero(32 * 32, 1)));
        const Eigen::ArrayXd v = Flatten(c.value);
        all.conservativeResize(all.size() + v.size());
        all.tail(v.size()) = v;
      }
      const Stats s = Of(all);
      QVERIFY2(std::abs(s.mean) < kSigmas * s.se,
               qPrintable(QString("black reads %1 +- %2").arg(s.mean).arg(s.se)));
      if (albedo > 0) {
        const Stats black = Of(Flatten(lab.black_frame()));
        QVERIFY(black.mean > 100 * s.se);  // the black level is really there
        const double want = lab.options().projector_black_level * (0.8 + 0.2);
        QVERIFY2(std::abs(black.mean - want) < 0.05 * want,
                 qPrintable(QString("black frame %1").arg(black.mean)));
      }
    }
  }

  void varianceIsCalibrated_data() {
    QTest::addColumn<int>("channels");
    QTest::addColumn<bool>("bayer");
    QTest::addColumn<bool>("predict");
    QTest::addColumn<bool>("blocks");
    QTest::addColumn<double>("albedo");
    QTest::newRow("grey, no prediction") << 1 << false << false << true << 0.8;
    QTest::newRow("grey, predicted") << 1 << false << true << true << 0.8;
    QTest::newRow("grey, dark scene") << 1 << false << true << true << 1e-3;
    QTest::newRow("grey, bright scene") << 1 << false << true << true << 40.0;
    QTest::newRow("rgb") << 3 << false << true << true << 0.5;
    // Demosaicing blurs the edges of lit blocks and extrapolates at the image border (the
    // paper's Bayer artefact, a bias the noise variance does not describe): calibration is
    // checked on a smooth pattern, away from the border.
    QTest::newRow("rgb, Bayer, smooth pattern") << 3 << true << true << false << 0.5;
    QTest::newRow("rgb, Bayer, no prediction") << 3 << true << false << false << 0.5;
  }
  void varianceIsCalibrated() {
    QFETCH(int, channels);
    QFETCH(bool, bayer);
    QFETCH(bool, predict);
    QFETCH(bool, blocks);
    QFETCH(double, albedo);
    CameraModelOptions o;
    o.bayer = bayer;
    VirtualLab lab(Flat(32, 24, albedo, 0.3 * albedo, channels), o, sp::test::kSeed);
    Pattern p = Pattern::Blocks({Block{4, 4, 12, 10}, Block{20, 14, 6, 6}});
    if (!blocks) {
      Image ramp(32 * 24, 1);
      for (int i = 0; i < 32 * 24; ++i) ramp(i, 0) = 0.2 + 0.8 * (i % 32) / 31.0;
      p = Pattern::Full(ramp);
    }
    if (predict) p.predicted = lab.Exact(p.Rasterize(32, 24));
    const QString fault = CheckCalibrated(Measure(lab, p, 12, bayer ? 1 : 0), bayer ? 2 : 1);
    QVERIFY2(fault.isEmpty(), qPrintable(fault));
  }

  void planningUsesThePrediction() {
    // With the exact prediction a bright-only and a dim-only pattern skip exposures; without one
    // the full bracket is taken.
    for (double albedo : {40.0, 1e-3}) {
      VirtualLab lab(Flat(16, 16, albedo), CameraModelOptions{}, sp::test::kSeed);
      const int full = lab.options().max_exposures;
      Pattern p = Pattern::Full(Image::Ones(256, 1));
      lab.Acquire(p);
      QCOMPARE(lab.exposures_taken(), int64_t(full));
      QCOMPARE(lab.exposures_skipped(), int64_t(0));
      p.predicted = lab.Exact(p.image);
      const Capture c = lab.Acquire(p);
      QVERIFY2(lab.exposures_skipped() >= 4,
               qPrintable(QString("skipped %1").arg(lab.exposures_skipped())));
      QCOMPARE(lab.exposures_taken() + lab.exposures_skipped(), int64_t(2 * full));
      QCOMPARE(lab.exposures_extended(), int64_t(0));
      QVERIFY(c.simulated_s <
              lab.options().FullBracketSeconds() - 4 * lab.options().overhead_per_exposure_s);
      QVERIFY(std::abs(c.value.mean() - albedo) < 5 * std::sqrt(c.variance.mean() / 256));
    }
  }

  void dimPartOfAStiffPatternIsExposed() {
    // A pattern predicted to span 10^6 : 1 (one pixel a million times brighter than a dim
    // plane): the plan reaches the long exposures the dim part needs instead of ignoring it as
    // negligible, as a plan for the bright pixel alone does not.
    CameraModelOptions o;
    o.projector_black_level = 0;
    VirtualLab lab(Flat(8, 8, 1e-3), o, sp::test::kSeed);
    Pattern stiff = Pattern::Full(Image::Ones(64, 1));
    stiff.predicted = lab.Exact(stiff.image);
    stiff.predicted(0, 0) *= 1e6;
    Pattern bright_only = stiff;
    bright_only.predicted.setZero();
    bright_only.predicted(0, 0) = stiff.predicted(0, 0);
    lab.Acquire(bright_only);
    const int64_t bright_exposures = lab.exposures_taken();
    lab.Acquire(stiff);
    const int64_t stiff_exposures = lab.exposures_taken() - bright_exposures;
    const ExposurePlan plan = PlanExposures(stiff.predicted.maxCoeff(), stiff.predicted.minCoeff(), o);
    QCOMPARE(stiff_exposures, int64_t(plan.bracket_index.size()));
    QVERIFY2(stiff_exposures > bright_exposures,
             qPrintable(QString("%1 exposures against %2 for the bright pixel alone").arg(stiff_exposures).arg(bright_exposures)));
  }

  void underestimatedPredictionIsExtended() {
    // A prediction 100x too low (a coarse estimate), here without a projector black level: the
    // capture extends to shorter exposures and stays calibrated.
    CameraModelOptions o;
    o.projector_black_level = 0;
    VirtualLab lab(Flat(32, 32, 20 * kWhite), o, sp::test::kSeed);
    Pattern p = Pattern::Full(Image::Ones(1024, 1));
    p.predicted = lab.Exact(p.image) / 100;
    const QString fault = CheckCalibrated(Measure(lab, p, 8));
    QVERIFY2(fault.isEmpty(), qPrintable(fault));
    QVERIFY(lab.exposures_extended() >= 2 * 8);
    QCOMPARE(lab.saturated_values(), int64_t(0));
  }

  void blackFrameBoundsACoarsePrediction() {
    // With a black level the lab knows T 1 (the black frame over b); with plan_flood_bound it
    // does not trust a prediction far below what a lit pixel sees: no extension needed.
    for (bool bound : {false, true}) {
      CameraModelOptions o;
      o.plan_flood_bound = bound;
      VirtualLab lab(Flat(32, 32, 20 * kWhite), o, sp::test::kSeed);
      Pattern p = Pattern::Full(Image::Ones(1024, 1));
      p.predicted = lab.Exact(p.image) / 100;
      lab.Acquire(p);
      QCOMPARE(lab.exposures_extended() == 0, bound);
      QCOMPARE(lab.saturated_values(), int64_t(0));
    }
  }

  void runsAreDeterministicPerSeed() {
    const auto scene = Flat(16, 12, 0.6, 0.2, 3);
    auto run = [&](uint64_t seed, const std::vector<Pattern>& patterns) {
      VirtualLab lab(scene, CameraModelOptions{}, seed);
      std::vector<Capture> out;
      for (const Pattern& p : patterns) out.push_back(lab.Acquire(p));
      return out;
    };
    const Pattern a = Pattern::Blocks({Block{0, 0, 8, 6}}),
                  b = Pattern::Blocks({Block{8, 6, 8, 6}});
    Pattern c = Pattern::Full(Image::Constant(16 * 12, 1, 0.5));
    const auto r1 = run(7, {a, b}), r2 = run(7, {a, b}), r3 = run(8, {a, b}), r4 = run(7, {c, b});
    for (size_t k = 0; k < r1.size(); ++k) {
      QVERIFY(r1[k].value == r2[k].value);
      QVERIFY(r1[k].variance == r2[k].variance);
      QCOMPARE(r1[k].simulated_s, r2[k].simulated_s);
      QVERIFY(r1[k].value != r3[k].value);
    }
    // The noise of capture k depends on (seed, k) only, not on what was captured before.
    QVERIFY(r1[1].value == r4[1].value);
    // The engine's sequence number, when given, is k: a resumed run sees the same noise.
    Pattern b1 = b;
    b1.sequence = 1;
    const auto r5 = run(7, {b1});
    QVERIFY(r5[0].value == r1[1].value);
  }

  void simulatedTimeIsThatOfTheExposuresTaken() {
    VirtualLab lab(Flat(16, 16, 0.8, 0.1), CameraModelOptions{}, sp::test::kSeed);
    const CameraModelOptions& o = lab.options();
    const Pattern p = Pattern::Blocks({Block{0, 0, 8, 8}});
    const Capture first = lab.Acquire(p), second = lab.Acquire(p);
    // No prediction: the full bracket, 2 to 3.5 s per HDR image at the defaults.
    QCOMPARE(second.simulated_s, o.FullBracketSeconds());
    QVERIFY(second.simulated_s >= 2.0 && second.simulated_s <= 3.5);
    // The first capture also pays for the black-level frames.
    QCOMPARE(lab.black_frame_s(), o.black_frame_captures * o.FullBracketSeconds());
    QVERIFY(std::abs(first.simulated_s - (second.simulated_s + lab.black_frame_s())) < 1e-9);
    QCOMPARE(lab.simulated_s(), 2 * o.FullBracketSeconds());
    QCOMPARE(lab.captures(), int64_t(2));
  }

  void bayerReturnsTheColour() {
    CameraModelOptions o;
    o.bayer = true;
    Eigen::RowVectorXd colour(3);
    colour << 0.30, 0.15, 0.05;
    VirtualLab lab(std::make_shared<FlatScene>(24, 20, colour), o, sp::test::kSeed);
    Pattern p = Pattern::Full(Image::Ones(24 * 20, 1));
    p.predicted = lab.Exact(p.image);
    Image sum = Image::Zero(24 * 20, 3);
    const int captures = 6;
    for (int k = 0; k < captures; ++k) sum += lab.Acquire(p).value;
    const Image mean = sum / captures;
    for (int c = 0; c < 3; ++c) {
      // The pixels that sample this colour are independent; the interpolated ones are not
      // (neighbours share samples), so their standard error is taken as twice the naive one.
      Eigen::ArrayXd native(0), all = mean.col(c).array();
      for (int y = 0; y < 20; ++y)
        for (int x = 0; x < 24; ++x)
          if (BayerChannel(x, y) == c) {
            native.conservativeResize(native.size() + 1);
            native(native.size() - 1) = mean(y * 24 + x, c);
          }
      const Stats sn = Of(native), sa = Of(all);
      QVERIFY2(std::abs(sn.mean - colour(c)) < kSigmas * sn.se,
               qPrintable(QString("channel %1 at its own sites: %2, want %3")
                              .arg(c)
                              .arg(sn.mean)
                              .arg(colour(c))));
      QVERIFY2(
          std::abs(sa.mean - colour(c)) < 2 * kSigmas * sa.se,
          qPrintable(
              QString("channel %1 everywhere: %2, want %3").arg(c).arg(sa.mean).arg(colour(c))));
    }
    // A demosaiced channel interpolates neighbours: its variance is below that of one sample.
    const Capture one = lab.Acquire(p);
    QVERIFY(one.variance(1, 0) < one.variance(0, 0));  // R at a G site (2 neighbours) vs R itself
  }

  void neverNanOrInf_data() {
    QTest::addColumn<double>("albedo");
    QTest::addColumn<bool>("bayer");
    QTest::newRow("zero scene") << 0.0 << false;
    QTest::newRow("zero scene, Bayer") << 0.0 << true;
    QTest::newRow("saturated at every exposure") << 1e6 << false;
    QTest::newRow("saturated, Bayer") << 1e6 << true;
  }
  void neverNanOrInf() {
    QFETCH(double, albedo);
    QFETCH(bool, bayer);
    CameraModelOptions o;
    o.bayer = bayer;
    VirtualLab lab(Flat(8, 8, albedo, 0, 3), o, sp::test::kSeed);
    for (bool predict : {false, true}) {
      Pattern p = Pattern::Blocks({Block{2, 2, 4, 4}});
      if (predict) p.predicted = lab.Exact(p.Rasterize(8, 8));
      const Capture c = lab.Acquire(p);
      QVERIFY(c.value.allFinite());
      QVERIFY(c.variance.allFinite());
      QVERIFY((c.variance.array() >= 0).all());
      QVERIFY(std::isfinite(c.simulated_s) && c.simulated_s > 0);
    }
    if (albedo > 1) QVERIFY(lab.saturated_values() > 0);
  }

  void exactIsTheScene() {
    const auto scene = Flat(8, 6, 0.4, 0.3, 3);
    VirtualLab lab(scene, CameraModelOptions{}, 1);
    QVERIFY(lab.has_ground_truth());
    QVERIFY(lab.wants_prediction());
    const Image p = Pattern::Blocks({Block{1, 1, 3, 2}}).Rasterize(8, 6);
    QVERIFY(lab.Exact(p) == scene->Apply(p));
  }

  void badPatternsRefused() {
    VirtualLab lab(Flat(4, 4, 0.3), CameraModelOptions{}, 1);
    QVERIFY_THROWS_EXCEPTION(std::invalid_argument, lab.Acquire(Pattern::Full(Image::Ones(15, 1))));
    try {
      lab.Acquire(Pattern::Full(Image::Constant(16, 1, 1.5)));
      QFAIL("a pattern brighter than white was accepted");
    } catch (const std::invalid_argument& e) {
      QVERIFY2(QString(e.what()).contains("[0, 1]"), e.what());
    }
    Image nan = Image::Ones(16, 1);
    nan(3, 0) = std::nan("");
    QVERIFY_THROWS_EXCEPTION(std::invalid_argument, lab.Acquire(Pattern::Full(nan)));
    VirtualLab broken(std::make_shared<BrokenScene>(), CameraModelOptions{}, 1);
    QVERIFY_THROWS_EXCEPTION(MeasurementError, broken.Acquire(Pattern::Full(Image::Ones(16, 1))));
  }
};

SP_TEST_MAIN(TestVirtualLab)
#include "test_virtual_lab.moc"
