// The calibration on the hardware layer's devices: hw::DeviceRawRig over the virtual camera
// and its simulated projector (the path a GenICam camera and a projector screen take), a
// plain coaxial rig (1 x 1 view). Every step passes on it, the mapping it finds is the rig's
// identity, and an acquisition through the written calibration recovers the scene's
// transport; a calibration made for another camera is refused, a lost camera is reopened on
// the next call, and the lamp switch is asked for when there is one and reported as missing
// when there is none.

#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include "core/calib/calibrated_measurement.h"
#include "core/calib/calibration_file.h"
#include "core/calib/calibration_session.h"
#include "core/engine/acquisition.h"
#include "core/engine/light_classes.h"
#include "core/lab/scenes.h"
#include "hw/camera/virtual_camera.h"
#include "hw/projector/virtual_projector.h"
#include "hw/rig/device_raw_rig.h"
#include "hw/rig/rig_reconnector.h"
#include "tests/test_main.h"

using namespace sp;

namespace {

constexpr int kRays = 32;  // over the virtual camera's 64 x 64 pixels: 2 x 2 pixels per ray

core::CalibrationOptions CoaxialOptions() {
  core::CalibrationOptions o;
  o.ray_width = kRays;
  o.ray_height = kRays;
  o.views_x = o.views_y = 1;
  return o;
}

std::unique_ptr<hw::DeviceRawRig> OpenVirtual(const std::string& scene,
                                              hw::DeviceRawRigOptions options = {}) {
  hw::RigSetup setup;
  setup.camera = "virtual:" + scene;
  return hw::OpenRawRig(setup, std::move(options));
}

void Log(const core::CalibrationSession& s) {
  for (int k = 0; k < core::kCalibrationSteps; ++k)
    if (const core::StepReport* r = s.report(core::CalibrationStep(k)))
      qInfo("%s: %s: %s", core::CalibrationSession::StepName(core::CalibrationStep(k)).c_str(),
            r->passed ? "pass" : "FAIL", r->summary.c_str());
}

}  // namespace

class TestDeviceRawRig : public QObject {
  Q_OBJECT

 private slots:
  void identityNamesTheDevices() {
    auto rig = OpenVirtual("plane");
    const core::RigIdentity id = rig->identity();
    qInfo("camera '%s', projector '%s'", id.camera.c_str(), id.projector.c_str());
    QVERIFY(id.camera.find("(virtual)") != std::string::npos);
    QCOMPARE(id.camera_width, 64);
    QCOMPARE(id.camera_height, 64);
    QCOMPARE(id.projector_width, 64);
    QCOMPARE(id.camera_channels, 1);
    QVERIFY(rig->truth() == nullptr);
    // Drives outside [0, 1] or of the wrong size are refused before they reach the device.
    QVERIFY_THROWS_EXCEPTION(std::invalid_argument, rig->Show(core::Image::Ones(10, 1)));
    QVERIFY_THROWS_EXCEPTION(std::invalid_argument,
                             rig->Show(core::Image::Constant(64 * 64, 1, 1.5)));
    // A frame in DN at the exposure asked for, the simulated time counted.
    rig->Show(core::Image::Ones(64 * 64, 1));
    const core::Frame f = rig->Expose(2000);
    QCOMPARE(f.dn.rows(), Eigen::Index(64 * 64));
    QCOMPARE(f.exposure_us, 2000.0);
    QVERIFY(f.dn.cast<double>().mean() > rig->camera_model().dark_level_dn + 10);
    QVERIFY(rig->elapsed_s() > 0);
    // Beyond the camera's exposure range: taken at its end, and the frame says so.
    const double longest = rig->rig().camera()->capabilities().exposure_max_us;
    QCOMPARE(rig->Expose(10 * longest).exposure_us, longest);
  }

  void photonTransferMeasuresTheCamera() {
    // The virtual camera at gain 2: its conversion gain is 2.5 / 2 = 1.25 e/DN and its read
    // noise 6 e, while the rig's nominal model still says 2.5 e/DN. Photon transfer measures
    // the camera, not the model.
    auto rig = OpenVirtual("white");
    rig->rig().camera()->set_gain(2);
    core::CalibrationSession s(*rig, CoaxialOptions());
    QVERIFY(s.Run(core::CalibrationStep::kExposure).passed);
    const core::StepReport& r = s.Run(core::CalibrationStep::kNoise);
    qInfo("%s", r.summary.c_str());
    QVERIFY(r.passed);
    const core::CameraNoiseProfile& p = s.noise()->profile;
    QVERIFY(std::abs(p.gain_e_per_dn() / 1.25 - 1) <= 0.05);
    QVERIFY(std::abs(p.read_noise_e() / 6.0 - 1) <= 0.05);
    QCOMPARE(rig->camera_model().gain_e_per_dn, 2.5);  // the nominal model is not the camera
  }

  void calibratesAndAcquires() {
    auto rig = OpenVirtual("subsurface");
    core::CalibrationSession s(*rig, CoaxialOptions());
    const bool ok = s.RunAll();
    Log(s);
    QVERIFY(ok);
    // No lamp switch on this rig: the black level is said not to be measured.
    QVERIFY(!s.exposure()->black_level_measured);
    QVERIFY(s.exposure()->report.summary.find("not measured") != std::string::npos);
    QCOMPARE(s.exposure()->views_found, 1);
    // Coaxial by construction: no misalignment, and camera pixel (x, y) is projector pixel
    // (x, y), so the fitted homography maps points onto themselves.
    QVERIFY(s.alignment()->misalignment_px <= 0.5);
    const core::Homography& h = s.segmentation()->views[0].camera_to_projector;
    double worst = 0;
    for (double y : {4.0, 32.0, 60.0})
      for (double x : {4.0, 32.0, 60.0})
        worst = std::max(worst, (h.Apply(Eigen::Vector2d(x, y)) - Eigen::Vector2d(x, y)).norm());
    qInfo("homography: worst displacement %.3f px, fit RMS %.3f px", worst,
          s.segmentation()->views[0].fit_rms_px);
    QVERIFY(worst <= 0.25);
    // The virtual projector is linear.
    QVERIFY(std::abs(s.response()->response.gamma - 1.0) <= 0.05);

    const std::string path = test::ScratchDir("device_raw_rig") + "/calib.json";
    core::WriteCalibration(path, s.Build());
    core::CalibratedMeasurement m(*rig, core::ReadCalibration(path), path);
    QVERIFY(!m.has_ground_truth());
    const core::AcquisitionResult r = core::Acquire(m, core::AcquisitionOptions{});
    QVERIFY(r.complete);
    // Against the scene's own transport over the same rays: a ray is a 2 x 2 block of the
    // scene's pixels, lit together and read together (their sum).
    const auto* camera = dynamic_cast<const hw::VirtualCamera*>(rig->rig().camera().get());
    QVERIFY(camera);
    const core::SceneTransport* scene = &camera->scene();
    auto exact = [scene](const core::Image& p) {
      core::Image fine(64 * 64, 1);
      for (int y = 0; y < 64; ++y)
        for (int x = 0; x < 64; ++x) fine(y * 64 + x, 0) = p((y / 2) * kRays + x / 2, 0);
      const core::Image seen = scene->Apply(fine);
      core::Image coarse = core::Image::Zero(kRays * kRays, seen.cols());
      for (int y = 0; y < 64; ++y)
        for (int x = 0; x < 64; ++x) coarse.row((y / 2) * kRays + x / 2) += seen.row(y * 64 + x);
      return core::Image(coarse / 4);
    };
    // The calibrated measurement lights a ray's four pixels at its value and reads the mean of
    // its four camera pixels (footprint 4 = the smallest, k): T over the rays, divided by 4.
    const core::ErrorReference ref =
        core::ErrorReference::FromExact(kRays, kRays, m.channels(), exact);
    const core::ErrorByClass error = ref.Evaluate(*r.tensor);
    const double err = error.broad;
    qInfo("%lld patterns, error against the scene: broad light %.4f, point %.4f, line %.4f",
          static_cast<long long>(r.patterns), err, error.of(core::LightClass::kPoint).rms,
          error.of(core::LightClass::kLine).rms);
    // Broad light 1.0%, lines 1.5%, single rays 1.7% measured.
    QVERIFY(err <= 0.02);
    QVERIFY(error.of(core::LightClass::kPoint).rms <= 0.03);

    // The same calibration with another scene in front of the virtual camera: one device,
    // whatever it looks at, so the calibration fits.
    auto other = OpenVirtual("plane");
    core::CalibratedMeasurement same(*other, core::ReadCalibration(path), path);
    QCOMPARE(same.width(), core::ReadCalibration(path).ray_width);
    // The noise was measured at the camera's pixel format and gain, which the file keeps; at
    // another gain the calibration is refused, naming both.
    const core::Calibration read = core::ReadCalibration(path);
    QCOMPARE(read.noise.pixel_format, std::string("Mono12"));
    QCOMPARE(read.noise.camera_gain, 1.0);
    other->rig().camera()->set_gain(4);
    try {
      core::CalibratedMeasurement refused(*other, read, path);
      QFAIL("a calibration measured at gain 1 was taken at gain 4");
    } catch (const core::CalibrationError& e) {
      qInfo("%s", e.what());
      QVERIFY(std::string(e.what()).find("measured at gain 1, and its gain is now 4") != std::string::npos);
    }
  }

  void getsALostCameraBack() {
    // A rig whose camera is reopened over the same scene and simulated projector.
    core::SceneOptions so;
    so.width = so.height = 32;
    std::shared_ptr<const core::SceneTransport> scene = core::MakeScene("plane", so);
    auto projector = std::make_shared<hw::VirtualProjector>(32, 32);
    auto camera = std::make_shared<hw::VirtualCamera>(scene, projector);
    hw::OpenedRig opened;
    opened.rig = std::make_unique<hw::Rig>(projector, camera, hw::RigOptions());
    hw::RigReconnectOptions reopen;
    bool back = false;
    reopen.open_camera = [&]() -> std::shared_ptr<hw::Camera> {
      if (!back) throw hw::DeviceError(core::FaultKind::kDisconnected, "camera 'virtual'",
                                       "camera 'virtual' is not back yet");
      return std::make_shared<hw::VirtualCamera>(scene, projector);
    };
    opened.reconnect = std::make_unique<hw::RigReconnector>(*opened.rig, reopen);
    hw::DeviceRawRig rig(std::move(opened));
    rig.Show(core::Image::Ones(32 * 32, 1));
    const double before = rig.Expose(5000).dn.cast<double>().mean();
    camera->InjectFault(hw::VirtualCamera::Fault::kDisconnected);
    QVERIFY_THROWS_EXCEPTION(core::DeviceFault, rig.Expose(5000));
    // While the camera is away every call says so; once it is back the rig continues with it,
    // the white image shown again on the projector.
    QVERIFY_THROWS_EXCEPTION(core::DeviceFault, rig.Expose(5000));
    back = true;
    const double after = rig.Expose(5000).dn.cast<double>().mean();
    QCOMPARE(rig.reconnector().cameras_reopened(), 1);
    QVERIFY(rig.rig().camera() != camera);
    QVERIFY(std::abs(after - before) <= 0.02 * before);
  }

  void asksForTheLampSwitch() {
    std::vector<bool> asked;
    hw::DeviceRawRigOptions o;
    o.switch_projector = [&asked](bool on) { asked.push_back(on); };
    auto rig = OpenVirtual("plane", o);
    QVERIFY(rig->projector_switchable());
    const core::ExposureResult e = core::RunExposureStep(*rig, [] {
      core::ExposureOptions eo;
      eo.views_x = eo.views_y = 1;
      return eo;
    }());
    QVERIFY(e.black_level_measured);
    // Off for the dark level, on, off for the dim image, on again.
    QCOMPARE(asked, (std::vector<bool>{false, true, false, true}));
  }
};

SP_TEST_MAIN(TestDeviceRawRig)
#include "test_device_raw_rig.moc"
