// The calibration file: a round trip keeps every figure, and a stale, mismatched or damaged
// calibration is refused with a sentence that says what and where.

#include <QFile>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "core/calib/calibrated_measurement.h"
#include "core/calib/calibration_file.h"
#include "core/io/image_file.h"
#include "tests/core/calib/calib_fixture.h"
#include "tests/test_main.h"

using namespace sp::core;

namespace {

constexpr int kRays = 36;

// One calibration of the default rig, made once.
const Calibration& Made() {
  static Calibration c = [] {
    MirrorRig rig(sp::test::TargetScene(kRays), MirrorRigOptions{});
    CalibrationSession s(rig, sp::test::OptionsFor(kRays));
    for (CalibrationStep k :
         {CalibrationStep::kExposure, CalibrationStep::kNoise, CalibrationStep::kCorrespondence,
          CalibrationStep::kSegmentation, CalibrationStep::kRaySpace, CalibrationStep::kResponse})
      if (!s.Run(k).passed)
        throw std::runtime_error("calibration step failed: " + s.report(k)->summary);
    return s.Build();
  }();
  return c;
}

std::string Refusal(const std::function<void()>& f) {
  try {
    f();
  } catch (const CalibrationError& e) {
    return e.what();
  }
  return "";
}

std::string Text(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

void Put(const std::string& path, const std::string& text) {
  std::ofstream out(path, std::ios::trunc);
  out << text;
}

}  // namespace

class TestCalibrationFile : public QObject {
  Q_OBJECT

 private slots:
  void roundTrip() {
    const std::string dir = sp::test::ScratchDir("calib_file");
    const std::string path = dir + "/calib.json";
    WriteCalibration(path, Made());
    QVERIFY(std::filesystem::exists(dir + "/calib.projector.exr"));
    QVERIFY(std::filesystem::exists(dir + "/calib.camera.exr"));
    const Calibration c = ReadCalibration(path);
    const Calibration& m = Made();
    QCOMPARE(c.version, Calibration::kVersion);
    QCOMPARE(c.rig.camera, m.rig.camera);
    QCOMPARE(c.ray_width, kRays);
    QCOMPARE(int(c.views.size()), 9);
    QCOMPARE(c.exposure_us, m.exposure_us);
    QCOMPARE(c.black_level, m.black_level);
    QCOMPARE(c.response.gamma, m.response.gamma);
    QCOMPARE(c.response.response.size(), m.response.response.size());
    // The camera's noise, with its photon transfer points.
    QVERIFY(m.noise.measured && c.noise.measured);
    QCOMPARE(c.noise.gain_dn_per_e, m.noise.gain_dn_per_e);
    QCOMPARE(c.noise.read_noise_dn, m.noise.read_noise_dn);
    QCOMPARE(c.noise.saturation_dn, m.noise.saturation_dn);
    QCOMPARE(c.noise.camera, m.rig.camera);
    QCOMPARE(c.noise.points.size(), m.noise.points.size());
    QCOMPARE(c.noise.points.back().variance_dn2, m.noise.points.back().variance_dn2);
    QCOMPARE(c.noise.points.front().fitted, m.noise.points.front().fitted);
    // The simulated rig does not know its camera's settings; a real one's are kept.
    QVERIFY(c.noise.pixel_format.empty() && c.noise.camera_gain < 0);
    Calibration set = Made();
    set.noise.pixel_format = "BayerRG12";
    set.noise.camera_gain = 6.5;
    WriteCalibration(path, set);
    const Calibration back = ReadCalibration(path);
    QCOMPARE(back.noise.pixel_format, std::string("BayerRG12"));
    QCOMPARE(back.noise.camera_gain, 6.5);
    WriteCalibration(path, Made());
    for (size_t v = 0; v < 9; ++v) {
      QVERIFY(c.views[v].tile == m.views[v].tile);
      QVERIFY((c.views[v].projector.m - m.views[v].projector.m).norm() <=
              1e-12 * m.views[v].projector.m.norm());
      QVERIFY((c.views[v].camera.m - m.views[v].camera.m).norm() <=
              1e-12 * m.views[v].camera.m.norm());
    }
    // The maps hold every ray's positions.
    const ImageFile map = ReadImageFile(dir + "/calib.camera.exr");
    QCOMPARE(map.width, kRays);
    const Eigen::Vector2d q = c.views[4].camera.Apply({0.5, 0.5});
    const int64_t ray = int64_t(c.views[4].tile.y) * kRays + c.views[4].tile.x;
    QVERIFY(std::abs(map.pixels(ray, 0) - q.x()) < 1e-3);
    QCOMPARE(map.pixels(ray, 2), 5.0);  // view 5 (index 4) + 1
  }

  void refusesAnotherRig() {
    const Calibration& c = Made();
    // Another camera resolution (a rig built for another ray size has other frames).
    MirrorRigOptions o;
    o.camera_width = c.rig.camera_width + 8;
    MirrorRig other(sp::test::TargetScene(kRays), o);
    const std::string e1 = Refusal([&] { CalibratedMeasurement m(other, c, "calib.json"); });
    qInfo("%s", e1.c_str());
    QVERIFY(e1.find("calib.json was made for the camera") != std::string::npos);
    QVERIFY(e1.find(std::to_string(c.rig.camera_width) + "x") != std::string::npos);
    // Another camera (serial number).
    MirrorRigOptions o2;
    o2.camera_serial = "VLAB-MIRROR-0002";
    MirrorRig other2(sp::test::TargetScene(kRays), o2);
    const std::string e2 = Refusal([&] { c.CheckFits(other2.identity(), "calib.json"); });
    QVERIFY(e2.find("VLAB-MIRROR-0002") != std::string::npos);
    // Another projector.
    MirrorRigOptions o3;
    o3.projector_height = c.rig.projector_height + 2;
    MirrorRig other3(sp::test::TargetScene(kRays), o3);
    QVERIFY(Refusal([&] { c.CheckFits(other3.identity(), "calib.json"); }).find("projector") !=
            std::string::npos);
    // The same rig is accepted.
    MirrorRig same(sp::test::TargetScene(kRays), MirrorRigOptions{});
    c.CheckFits(same.identity(), "calib.json");
  }

  void refusesStaleAndDamagedFiles() {
    const std::string dir = sp::test::ScratchDir("calib_file_bad");
    const std::string path = dir + "/calib.json";
    WriteCalibration(path, Made());
    const std::string good = Text(path);

    // Another format version: stale.
    std::string text = good;
    const size_t at = text.find("\"version\": 2");
    QVERIFY(at != std::string::npos);
    text.replace(at, 12, "\"version\": 0");
    Put(path, text);
    std::string e = Refusal([&] { ReadCalibration(path); });
    qInfo("%s", e.c_str());
    QVERIFY(e.find("format version 0") != std::string::npos &&
            e.find("stale") != std::string::npos);

    // Version 1 (before the camera's noise) is read, with a nominal camera model.
    text = good;
    text.replace(text.find("\"version\": 2"), 12, "\"version\": 1");
    Put(path, text);
    QVERIFY(!ReadCalibration(path).noise.measured);
    // A damaged noise profile, named.
    text = good;
    const size_t gain = text.find("\"gain_dn_per_e\": ");
    QVERIFY(gain != std::string::npos);
    text.replace(gain, 17, "\"gain_dn_per_e\": -");
    Put(path, text);
    e = Refusal([&] { ReadCalibration(path); });
    qInfo("%s", e.c_str());
    QVERIFY(e.find("camera_noise") != std::string::npos);

    // A missing field, named.
    text = good;
    const size_t g = text.find("\"gamma\"");
    text.replace(g, 7, "\"gamme\"");
    Put(path, text);
    e = Refusal([&] { ReadCalibration(path); });
    QVERIFY(e.find("response.gamma") != std::string::npos);

    // Not JSON; a missing file.
    Put(path, good.substr(0, good.size() / 2));
    QVERIFY(Refusal([&] { ReadCalibration(path); }).find("not a calibration file") !=
            std::string::npos);
    QVERIFY(Refusal([&] { ReadCalibration(dir + "/none.json"); }).find("cannot open") !=
            std::string::npos);

    // A damaged map: one value changed.
    Put(path, good);
    ImageFile map = ReadImageFile(dir + "/calib.projector.exr");
    map.pixels(100, 0) += 0.5;
    WriteExr(dir + "/calib.projector.exr", map);
    e = Refusal([&] { ReadCalibration(path); });
    qInfo("%s", e.c_str());
    QVERIFY(e.find("calib.projector.exr does not match the hash") != std::string::npos);

    // A missing map.
    std::filesystem::remove(dir + "/calib.projector.exr");
    QVERIFY(Refusal([&] { ReadCalibration(path); }).find("cannot read its map") !=
            std::string::npos);

    // A homography that sends a tile outside the camera.
    Calibration c = Made();
    c.views[0].camera = Homography::Translation(-1000, 0).After(c.views[0].camera);
    QVERIFY_THROWS_EXCEPTION(CalibrationError, WriteCalibration(dir + "/bad.json", c));
  }
};

SP_TEST_MAIN(TestCalibrationFile)
#include "test_calibration_file.moc"
