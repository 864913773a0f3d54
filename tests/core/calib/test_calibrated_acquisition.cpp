// An acquisition of the lightfield-3x3 scene in ray space through the raw devices of the
// mirror-array rig and a calibration made on its target: the relit error against the rig's exact
// transport, and the refusal of the calibration on another rig.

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
    const AcquisitionResult r = Acquire(m, AcquisitionOptions{});
    qInfo("%lld patterns, relit error %.4f", static_cast<long long>(r.patterns), r.relit_error);
    QVERIFY(r.complete);
    QVERIFY(r.relit_error >= 0);
    // Each ray's projector pixels are normalised to the same emitted light and read back over
    // the same footprint (a symmetric ray-space transport); what remains is the overlap of
    // neighbouring rays' footprints and the camera's blur (8.7% measured).
    QVERIFY(r.relit_error <= 0.11);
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
