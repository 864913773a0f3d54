// The calibration steps on the mirror-array rig model, scored against its ground truth: the 9
// views are found, the mapping is within 0.5 px RMS, the misalignment, black level, gamma and
// asymmetry are measured, and the Gray code holds under global illumination (or refuses).

#include <cmath>

#include "core/calib/calibrated_measurement.h"
#include "core/calib/calibration_session.h"
#include "core/eval/self_validation.h"
#include "core/calib/gray_code.h"
#include "core/calib/phase_shift.h"
#include "core/calib/mirror_rig.h"
#include "tests/core/calib/calib_fixture.h"
#include "tests/test_main.h"

using namespace sp::core;

namespace {

constexpr int kRays = 48;  // 3 x 3 tiles of 16 x 16 rays

void Print(const CalibrationSession& s) {
  for (int k = 0; k < kCalibrationSteps; ++k)
    if (const StepReport* r = s.report(CalibrationStep(k)))
      qInfo("%s: %s: %s", CalibrationSession::StepName(CalibrationStep(k)).c_str(),
            r->passed ? "pass" : "FAIL", r->summary.c_str());
}

// A rig whose camera's gain doubles after `frames` frames (someone touched its setting during
// the series): each signal above the dark level doubles, its variance quadruples.
class GainJumpRig : public RawRig {
 public:
  GainJumpRig(RawRig& rig, int64_t frames) : rig_(rig), frames_(frames) {}
  RigIdentity identity() const override { return rig_.identity(); }
  const CameraModelOptions& camera_model() const override { return rig_.camera_model(); }
  void Show(const Image& drive) override { rig_.Show(drive); }
  void SetProjectorOn(bool on) override { rig_.SetProjectorOn(on); }
  Frame Expose(double exposure_us) override {
    Frame f = rig_.Expose(exposure_us);
    if (++taken_ > frames_) {
      const double dark = rig_.camera_model().dark_level_dn, top = rig_.camera_model().max_dn();
      for (Eigen::Index i = 0; i < f.dn.size(); ++i)
        f.dn.data()[i] = uint16_t(std::min(top, dark + 2 * (double(f.dn.data()[i]) - dark)));
    }
    return f;
  }
  double elapsed_s() const override { return rig_.elapsed_s(); }

 private:
  RawRig& rig_;
  int64_t frames_;
  int64_t taken_ = 0;
};

}  // namespace

class TestCalibration : public QObject {
  Q_OBJECT

 private slots:
  void grayCodeRoundTrip() {
    // Noise-free images that are the patterns themselves (camera pixel = projector pixel).
    const int w = 37, h = 21;
    GrayCode code(w, h, 1);
    QCOMPARE(code.bits_x(), 6);
    QCOMPARE(code.bits_y(), 5);
    std::vector<Image> images;
    for (int k = 0; k < code.patterns(); ++k) images.push_back(code.Pattern(k) * 0.5);
    GrayCode::DecodeOptions o;
    o.black_level = 0;
    o.min_direct = 0.1;
    const GrayCode::Decoded d = code.Decode(images, o);
    QCOMPARE(d.decoded, int64_t(w) * h);
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x) {
        const size_t i = size_t(y * w + x);
        QCOMPARE(double(d.projector_x[i]), x + 0.5);
        QCOMPARE(double(d.projector_y[i]), y + 0.5);
      }
    QVERIFY_THROWS_EXCEPTION(std::invalid_argument, code.Decode({images[0]}, o));
  }

  void phaseShiftRefinesBelowACell() {
    // Images that are the patterns themselves with an offset and a contrast (camera pixel =
    // projector pixel): the phase recovers every pixel's centre from coarse positions up to a
    // pixel off, and leaves a pixel alone when the coarse position is farther than allowed or
    // the sinusoid is too faint.
    const int w = 40, h = 24;
    PhaseShift phase(w, h, 16, 8);
    QCOMPARE(phase.patterns(), 16);
    std::vector<Image> images;
    for (int k = 0; k < phase.patterns(); ++k)
      images.push_back(Image::Constant(int64_t(w) * h, 1, 0.2) + 0.5 * phase.Pattern(k));
    const size_t n = size_t(w) * h;
    std::vector<uint8_t> valid(n, 1);
    std::vector<float> x(n), y(n);
    for (size_t i = 0; i < n; ++i) {
      const int k = int(i);
      x[i] = float(k % w + 0.5 + (k % 3 - 1) * 0.9);  // up to 0.9 px off
      y[i] = float(k / w + 0.5 - (k % 5 - 2) * 0.4);
    }
    valid[7] = 0;
    x[11] += 3;  // beyond the allowed shift: kept
    std::vector<uint8_t> refined;
    QCOMPARE(phase.Refine(images, 0.1, 1.5, valid, &x, &y, &refined), int64_t(n) - 2);
    for (size_t i = 0; i < n; ++i) {
      if (i == 7 || i == 11) {
        QVERIFY(!refined[i]);
        continue;
      }
      QVERIFY(refined[i]);
      QVERIFY(std::abs(double(x[i]) - (int(i) % w + 0.5)) < 1e-4);
      QVERIFY(std::abs(double(y[i]) - (int(i) / w + 0.5)) < 1e-4);
    }
    // Too faint (amplitude 0.25 against a threshold of 0.3): nothing is refined.
    QCOMPARE(phase.Refine(images, 0.3, 1.5, valid, &x, &y), int64_t(0));
    QVERIFY_THROWS_EXCEPTION(std::invalid_argument, phase.Refine({images[0]}, 0.1, 1.5, valid, &x, &y));
    QVERIFY_THROWS_EXCEPTION(std::invalid_argument, PhaseShift(w, h, 1, 8));
    QVERIFY_THROWS_EXCEPTION(std::invalid_argument, PhaseShift(w, h, 16, 2));
  }

  void mirrorRigShowsNineViews() {
    MirrorRig rig(sp::test::TargetScene(kRays), MirrorRigOptions{});
    const RigIdentity id = rig.identity();
    QVERIFY(id.projector_width > kRays && id.camera_width > id.projector_width);
    // Every tile corner lands inside both frames, and the nine projector quads do not overlap.
    for (int v = 0; v < 9; ++v) {
      const Block t = rig.tile(v);
      for (const Eigen::Vector2d& c : {Eigen::Vector2d(0, 0), Eigen::Vector2d(t.w, t.h)}) {
        const Eigen::Vector2d p = rig.projector_map(v).Apply(c), q = rig.camera_map(v).Apply(c);
        QVERIFY(p.x() > 0 && p.y() > 0 && p.x() < id.projector_width &&
                p.y() < id.projector_height);
        QVERIFY(q.x() > 0 && q.y() > 0 && q.x() < id.camera_width && q.y() < id.camera_height);
      }
    }
    QVERIFY_THROWS_EXCEPTION(std::invalid_argument, rig.Show(Image::Ones(5, 1)));
    MirrorRigOptions bad;
    bad.gamma = 9;
    QVERIFY_THROWS_EXCEPTION(std::invalid_argument, MirrorRig(sp::test::TargetScene(kRays), bad));
  }

  void calibratesAgainstGroundTruth() {
    MirrorRig rig(sp::test::TargetScene(kRays), MirrorRigOptions{});
    CalibrationSession s(rig, sp::test::OptionsFor(kRays));
    const bool ok = s.RunAll();
    Print(s);
    QVERIFY(ok);
    QVERIFY(s.AllPassed());
    // 9 views found, mapping within 0.5 px RMS of the truth on both devices.
    QCOMPARE(int(s.segmentation()->views.size()), 9);
    qInfo("mapping error: projector %.3f px, camera %.3f px RMS, worst view %.3f px",
          s.ray_space()->projector_error_px, s.ray_space()->camera_error_px,
          s.ray_space()->worst_view_error_px);
    QVERIFY(s.ray_space()->projector_error_px >= 0);
    QVERIFY(s.ray_space()->projector_error_px <= 0.5);
    // With the phase shifts and the inner pixels' fits: 0.17 px measured.
    QVERIFY(s.ray_space()->projector_error_px <= 0.25);
    QVERIFY(s.ray_space()->camera_error_px <= 0.5);
    // Exposure: the black level (0.3% of white) within 20%, the dark level within 1 DN.
    QVERIFY(std::abs(s.exposure()->black_level - 0.003) <= 0.2 * 0.003);
    QVERIFY(std::abs(s.exposure()->dark_level_dn - rig.camera_model().dark_level_dn) <= 1);
    // Aligned rig: no misalignment found.
    QVERIFY(std::abs(s.alignment()->offset_px.x()) <= 0.3 &&
            std::abs(s.alignment()->offset_px.y()) <= 0.3);
    // The Gray code decodes nearly every lit pixel, each within one code cell of the truth.
    QVERIFY(s.correspondence()->decoded_share >= 0.95);
    QVERIFY(s.correspondence()->true_within_cell >= 0.99);
    // Gamma 2.2 recovered.
    qInfo("gamma %.4f (truth 2.2)", s.response()->response.gamma);
    QVERIFY(std::abs(s.response()->response.gamma - 2.2) <= 0.05);
    // Symmetric rig: a small residual, and close to the truth's.
    QVERIFY(s.symmetry()->asymmetry <= 0.05);
  }

  void photonTransferRecoversTheCamerasNoise() {
    // Two sensors unlike the nominal one: photon transfer must find each one's own gain and
    // read noise (the model the simulation draws its noise from), within 5%.
    for (const auto& [gain, read] : {std::pair{2.5, 6.0}, std::pair{0.8, 11.0}}) {
      MirrorRigOptions o;
      o.camera.gain_e_per_dn = gain;
      o.camera.read_noise_e = read;
      MirrorRig rig(sp::test::TargetScene(kRays), o);
      CalibrationSession s(rig, sp::test::OptionsFor(kRays));
      QVERIFY(s.Run(CalibrationStep::kExposure).passed);
      const StepReport& r = s.Run(CalibrationStep::kNoise);
      qInfo("%s", r.summary.c_str());
      QVERIFY(r.passed);
      const CameraNoiseProfile& p = s.noise()->profile;
      QVERIFY(p.measured);
      QVERIFY(std::abs(p.gain_e_per_dn() / gain - 1) <= 0.05);
      QVERIFY(std::abs(p.read_noise_e() / read - 1) <= 0.05);
      QVERIFY(std::abs(p.dark_level_dn - o.camera.dark_level_dn) <= 0.5);
      QCOMPARE(p.saturation_dn, double(o.camera.max_dn()));
      // The series reached saturation and fitted only the linear part below it.
      QVERIFY(p.points.back().saturated_share >= 0.5);
      int fitted = 0;
      for (const PhotonTransferPoint& q : p.points) {
        fitted += q.fitted;
        if (q.fitted) QCOMPARE(q.saturated_share, 0.0);
      }
      QVERIFY(fitted >= 6);
      // The calibration carries it, and its camera model is the measured one.
      for (CalibrationStep k : {CalibrationStep::kCorrespondence, CalibrationStep::kSegmentation,
                                CalibrationStep::kRaySpace})
        QVERIFY(s.Run(k).passed);
      const Calibration c = s.Build();
      QVERIFY(c.noise.measured);
      const CameraModelOptions applied = c.noise.Apply(CameraModelOptions{});
      QCOMPARE(applied.gain_e_per_dn, p.gain_e_per_dn());
      QCOMPARE(applied.read_noise_e, p.read_noise_e());
      // The validation's noise check, through the calibration: quiet on the measured profile,
      // and it fires on one whose gain is 100 times off.
      Calibration wrong = c;
      wrong.noise.gain_dn_per_e *= 100;
      for (const Calibration* cal : {&c, static_cast<const Calibration*>(&wrong)}) {
        CalibratedMeasurement m(rig, *cal, "calib.json");
        ValidationOptions vo;
        vo.captures = 4;
        const int64_t rays = int64_t(m.width()) * m.height();
        const int channels = m.channels();
        const ValidationReport v = SelfValidate(
            m, [rays, channels](const Image&) { return Image(Image::Zero(rays, channels)); }, vo);
        qInfo("noise check (gain %.4g DN/e): ratio %.4g over %lld values, suspect %d",
              cal->noise.gain_dn_per_e, v.noise_ratio, static_cast<long long>(v.noise_check_pixels),
              int(v.suspect));
        QVERIFY(v.noise_ratio > 0);
        QCOMPARE(v.suspect, cal == &wrong);
      }
    }
  }

  void photonTransferRefusesWhatItCannotMeasure() {
    MirrorRig rig(sp::test::TargetScene(kRays), MirrorRigOptions{});
    CalibrationSession s(rig, sp::test::OptionsFor(kRays));
    QVERIFY(s.Run(CalibrationStep::kExposure).passed);
    // No lit pixel: the step fails and names why.
    ExposureResult dark = *s.exposure();
    std::fill(dark.lit.begin(), dark.lit.end(), uint8_t(0));
    const NoiseResult none = RunNoiseStep(rig, dark, NoiseOptions{});
    qInfo("%s", none.report.summary.c_str());
    QVERIFY(!none.report.passed && !none.profile.measured);
    QVERIFY(none.report.summary.find("no camera pixel is lit") != std::string::npos);
    // Too few exposures in the linear range.
    NoiseOptions few;
    few.first_exposure_fraction = 0.5;
    const NoiseResult short_series = RunNoiseStep(rig, *s.exposure(), few);
    qInfo("%s", short_series.report.summary.c_str());
    QVERIFY(!short_series.report.passed);
    QVERIFY(short_series.report.summary.find("linear range") != std::string::npos);
    // The gain changes half way through the series (4 frames per exposure).
    GainJumpRig jump(rig, 4 * 8);
    const NoiseResult jumped = RunNoiseStep(jump, *s.exposure(), NoiseOptions{});
    qInfo("%s", jumped.report.summary.c_str());
    QVERIFY(!jumped.report.passed && !jumped.profile.measured);
    QVERIFY(jumped.report.summary.find("not linear") != std::string::npos);
  }

  void measuresMisalignment() {
    MirrorRigOptions o;
    o.misalignment_x_px = 2.5;
    o.misalignment_y_px = -1.5;
    MirrorRig rig(sp::test::TargetScene(kRays), o);
    CalibrationSession s(rig, sp::test::OptionsFor(kRays));
    s.Run(CalibrationStep::kExposure);
    const StepReport& r = s.Run(CalibrationStep::kAlignment);
    qInfo("%s", r.summary.c_str());
    QVERIFY(!r.passed);  // 2.9 px is beyond the 2 px tolerance
    QVERIFY(std::abs(s.alignment()->offset_px.x() - 2.5) <= 0.3);
    QVERIFY(std::abs(s.alignment()->offset_px.y() + 1.5) <= 0.3);
    // The user moves the camera back and redoes the steps from the first (the views moved).
    rig.SetMisalignment(0.4, 0.2, 0);
    QVERIFY(s.Run(CalibrationStep::kExposure).passed);
    QVERIFY(s.Run(CalibrationStep::kAlignment).passed);
    QVERIFY(std::abs(s.alignment()->offset_px.x() - 0.4) <= 0.3);
    // The correspondence absorbs a small residual misalignment: the mapping still holds.
    for (CalibrationStep k : {CalibrationStep::kCorrespondence, CalibrationStep::kSegmentation,
                              CalibrationStep::kRaySpace})
      QVERIFY(s.Run(k).passed);
    QVERIFY(s.ray_space()->camera_error_px <= 0.5);
  }

  void asymmetryWithinTenPercentOfTruth() {
    MirrorRig rig(sp::test::TargetScene(kRays), MirrorRigOptions{});
    CalibrationSession s(rig, sp::test::OptionsFor(kRays));
    for (int k = 0; k <= int(CalibrationStep::kRaySpace); ++k)
      QVERIFY(s.Run(CalibrationStep(k)).passed);
    // A lens flare appears: a ghost of 20% of the image, point-reflected.
    rig.SetGhost(0.2);
    s.Run(CalibrationStep::kSymmetry);
    Print(s);
    const SymmetryResult& r = *s.symmetry();
    qInfo("asymmetry %.4f, truth %.4f over %d pairs", r.asymmetry, r.true_asymmetry, r.pairs);
    QVERIFY(r.pairs >= 10);
    QVERIFY(r.true_asymmetry > 0.05);
    QVERIFY(std::abs(r.asymmetry - r.true_asymmetry) <= 0.1 * r.true_asymmetry);
    QVERIFY(!r.report.passed);  // the ghost breaks the symmetry beyond 5%
  }

  void grayCodeUnderGlobalIllumination() {
    // Global light of about the direct light's level: nearly every pixel decodes, correctly.
    {
      MirrorRigOptions o;
      o.global_illumination = 0.08;
      MirrorRig rig(sp::test::TargetScene(kRays), o);
      CalibrationSession s(rig, sp::test::OptionsFor(kRays));
      s.Run(CalibrationStep::kExposure);
      const StepReport& r = s.Run(CalibrationStep::kCorrespondence);
      const CorrespondenceResult& c = *s.correspondence();
      qInfo("%s; within one cell of the truth: %.4f", r.summary.c_str(), c.true_within_cell);
      QVERIFY(c.global_to_direct > 0.5);
      QVERIFY(r.passed);
      QVERIFY(c.true_within_cell >= 0.99);
      QVERIFY(s.Run(CalibrationStep::kSegmentation).passed);
      QVERIFY(s.Run(CalibrationStep::kRaySpace).passed);
      QVERIFY(s.ray_space()->projector_error_px <= 0.5);
    }
    // Twice the direct light: the bits that cannot be told apart are left undecided, not
    // guessed, and the step says so.
    {
      MirrorRigOptions o;
      o.global_illumination = 1.0;
      MirrorRig rig(sp::test::TargetScene(kRays), o);
      CalibrationSession s(rig, sp::test::OptionsFor(kRays));
      s.Run(CalibrationStep::kExposure);
      const StepReport& r = s.Run(CalibrationStep::kCorrespondence);
      const CorrespondenceResult& c = *s.correspondence();
      qInfo("%s; within one cell of the truth: %.4f", r.summary.c_str(), c.true_within_cell);
      QVERIFY(c.global_to_direct > 1.5);
      QVERIFY(!r.passed);
      QVERIFY(r.summary.find("global light") != std::string::npos);
      QVERIFY(c.decoded.decoded > 0);
      QVERIFY(c.true_within_cell >= 0.99);
    }
  }

  void stepsNeedTheirInputs() {
    MirrorRig rig(sp::test::TargetScene(kRays), MirrorRigOptions{});
    CalibrationSession s(rig, sp::test::OptionsFor(kRays));
    QVERIFY(!s.Ready(CalibrationStep::kSegmentation));
    QVERIFY_THROWS_EXCEPTION(std::logic_error, s.Run(CalibrationStep::kSegmentation));
    QVERIFY_THROWS_EXCEPTION(std::logic_error, s.Build());
    CalibrationOptions bad = sp::test::OptionsFor(kRays);
    bad.ray_width = 2;
    QVERIFY_THROWS_EXCEPTION(std::invalid_argument, CalibrationSession(rig, bad));
  }
};

SP_TEST_MAIN(TestCalibration)
#include "test_calibration.moc"
