// An acquisition of the lightfield-3x3 scene in ray space through the raw devices of the
// mirror-array rig and a calibration made on its target: the symmetry of what the calibrated
// measurement reads, the relit error against its noise-free reading, the ray space's distance
// from the rig's ideal rays, and the refusal of the calibration on another rig.

#include <cmath>

#include "core/calib/calibrated_measurement.h"
#include "core/calib/calibration_file.h"
#include "core/engine/acquisition.h"
#include "tests/core/calib/calib_fixture.h"
#include "tests/test_main.h"

using namespace sp::core;

namespace {
constexpr int kRays = 36;
}

class TestCalibratedAcquisition : public QObject {
  Q_OBJECT

 private slots:
  void acquiresThroughTheCalibration() {
    MirrorRig rig(sp::test::TargetScene(kRays), MirrorRigOptions{});
    CalibrationSession s(rig, sp::test::OptionsFor(kRays));
    const bool calibrated = s.RunAll();
    for (int k = 0; k < kCalibrationSteps; ++k)
      if (const StepReport* rep = s.report(CalibrationStep(k)))
        qInfo("%s: %s", CalibrationSession::StepName(CalibrationStep(k)).c_str(),
              rep->summary.c_str());
    QVERIFY(calibrated);
    const std::string path = sp::test::ScratchDir("calib_acq") + "/calib.json";
    WriteCalibration(path, s.Build());
    // The target makes way for the scene.
    rig.SetScene(sp::test::LightfieldScene(kRays));
    CalibratedMeasurement m(rig, ReadCalibration(path), path);
    QVERIFY(m.has_ground_truth());
    QCOMPARE(m.width(), kRays);
    // What the measurement reads without noise is nearly symmetric: each ray's readout is the
    // transpose of its emission, so what remains is the calibration's mapping error.
    {
      const int64_t n = int64_t(kRays) * kRays;
      Eigen::MatrixXd t(n, n);
      for (int64_t r = 0; r < n; ++r) {
        Image p = Image::Zero(n, 1);
        p(r, 0) = 1;
        t.col(r) = m.Exact(p).col(0);
      }
      const double asymmetry = (t - t.transpose()).norm() / t.norm();
      qInfo("device transport: asymmetry %.4f", asymmetry);
      QVERIFY(asymmetry <= 0.1);
    }
    const double ray_space = m.RaySpaceError();
    const AcquisitionResult r = Acquire(m, AcquisitionOptions{});
    qInfo("%lld patterns, relit error %.4f (point %.4f, line %.4f, broad %.4f), ray-space error %.4f",
          static_cast<long long>(r.patterns), r.relit_error, r.error.of(LightClass::kPoint).rms,
          r.error.of(LightClass::kLine).rms, r.error.broad, ray_space);
    QVERIFY(r.complete);
    // Under broad light the acquisition recovers what the rig measures nearly as well as on
    // ideal rays. Single rays and lines are far worse: the calibrated reading is 8% asymmetric
    // at single-ray scale, which the symmetric model cannot represent (docs/CALIBRATION.md).
    QVERIFY(r.error.broad >= 0);
    QVERIFY(r.error.broad <= 0.03);
    QVERIFY(r.relit_error >= r.error.broad);
    QVERIFY(r.patterns <= 1850);
    // The ray space itself is the rig's ideal one blurred by the pixels: a ray's projector
    // pixels cover parts of its neighbours' cells (5.6% measured on the relit test patterns).
    QVERIFY(ray_space > 0);
    QVERIFY(ray_space <= 0.1);
    // A camera far too sensitive (3000x): the values read from camera pixels saturated at every
    // exposure are flagged, and only those are off; the others read the scene. A flagged ray
    // may mix saturated pixels with unsaturated ones, so it is below the truth nearly always,
    // not always.
    {
      MirrorRigOptions hot_options;
      hot_options.camera.sensitivity_e_per_unit_us *= 3000;
      MirrorRig hot(sp::test::LightfieldScene(kRays), hot_options);
      CalibratedMeasurement hm(hot, ReadCalibration(path), path);
      const int64_t n = int64_t(kRays) * kRays;
      const Image ones = Image::Ones(n, 1);
      const Capture c = hm.Acquire(Pattern::Full(ones));
      const Image exact = hm.Exact(ones);
      QCOMPARE(c.saturated.rows(), Eigen::Index(n));
      QCOMPARE(c.saturated.cols(), c.value.cols());
      const int64_t flagged = (c.saturated != 0).count(), values = c.value.size();
      int64_t low = 0, unflagged_off = 0;
      for (int64_t i = 0; i < n; ++i)
        for (Eigen::Index ch = 0; ch < c.value.cols(); ++ch) {
          if (c.saturated(i, ch) != 0) {
            low += c.value(i, ch) < exact(i, ch) ? 1 : 0;
          } else if (std::abs(c.value(i, ch) - exact(i, ch)) >
                     5 * std::sqrt(c.variance(i, ch)) + 0.05 * exact(i, ch)) {
            ++unflagged_off;
          }
        }
      qInfo("hot camera: %lld of %lld values flagged, %lld of them below the truth; %lld unflagged values off",
            static_cast<long long>(flagged), static_cast<long long>(values), static_cast<long long>(low),
            static_cast<long long>(unflagged_off));
      QVERIFY(flagged > 0 && flagged < values);
      QVERIFY(low >= flagged * 9 / 10);
      QCOMPARE(unflagged_off, int64_t(0));
    }
    // The same calibration on a rig with another camera is refused.
    MirrorRigOptions other;
    other.camera_serial = "VLAB-MIRROR-0009";
    MirrorRig foreign(sp::test::LightfieldScene(kRays), other);
    QVERIFY_THROWS_EXCEPTION(CalibrationError,
                             CalibratedMeasurement(foreign, ReadCalibration(path), path));
  }
};

SP_TEST_MAIN(TestCalibratedAcquisition)
#include "test_calibrated_acquisition.moc"
