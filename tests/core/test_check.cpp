// The one message of a refused option (core/base/check.h): "<field> must be <must>, not <value>",
// from the option structs' Check() across core.

#include <functional>
#include <limits>
#include <stdexcept>
#include <string>

#include "core/base/check.h"
#include "core/calib/calibration_session.h"
#include "core/engine/acquisition.h"
#include "core/engine/forwarding_measurement.h"
#include "core/eval/self_validation.h"
#include "core/lab/scene_options.h"
#include "core/sensor/camera_model.h"
#include "core/source/acquisition_source.h"
#include "tests/test_main.h"

using namespace sp::core;

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// The message `check` throws as std::invalid_argument ("" when it throws none).
std::string Refusal(const std::function<void()>& check) {
  try {
    check();
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return {};
}

}  // namespace

class TestCheck : public QObject {
  Q_OBJECT

 private slots:
  void messageShape() {
    QCOMPARE(OptionMessage("tolerance", "a finite value >= 0", -0.25),
             std::string("tolerance must be a finite value >= 0, not -0.25"));
    QCOMPARE(OptionMessage("x", "finite", kNaN), std::string("x must be finite, not nan"));
    QCOMPARE(OptionMessage("x", "finite", std::numeric_limits<double>::infinity()),
             std::string("x must be finite, not inf"));
    QCOMPARE(OptionMessage("budget", ">= 1", int64_t{-3000000000}),
             std::string("budget must be >= 1, not -3000000000"));
    QCOMPARE(OptionMessage("levels", ">= 3", 2), std::string("levels must be >= 3, not 2"));
    QCOMPARE(OptionMessage("scene", "a name", std::string()),
             std::string("scene must be a name, not ''"));
    QVERIFY(Refusal([] { CheckOption(true, "x", "finite", kNaN); }).empty());
    QCOMPARE(Refusal([] { CheckOption(false, "x", "> 0", 0.0); }),
             std::string("x must be > 0, not 0"));
  }

  void optionStructsNameTheFieldAndValue() {
    {
      AcquisitionOptions o;
      o.test.tolerance = kNaN;
      QCOMPARE(Refusal([&] { o.Check(); }),
               std::string("tolerance must be a finite value >= 0, not nan"));
    }
    {
      AcquisitionOptions o;
      o.max_levels = -2;
      QCOMPARE(Refusal([&] { o.Check(); }),
               std::string("max_levels must be -1 (no limit) or >= 0, not -2"));
      o.max_levels = -1;
      o.probes.edges = -1;
      QCOMPARE(Refusal([&] { o.Check(); }), std::string("edges must be >= 0, not -1"));
    }
    {
      FaultToleranceOptions o;
      o.retry_interval_ms = 0;
      QCOMPARE(Refusal([&] { o.Check(); }),
               std::string("retry_interval_ms must be in [1, 3600000], not 0"));
      o.retry_interval_ms = 1000;
      o.give_up_after_s = kNaN;
      QVERIFY(Refusal([&] { o.Check(); }).rfind("give_up_after_s must be ", 0) == 0);
    }
    {
      CameraModelOptions o;
      o.certify_sigmas = std::numeric_limits<double>::infinity();
      QCOMPARE(Refusal([&] { o.Check(); }),
               std::string("certify_sigmas must be between 1 and 10 standard deviations, not inf"));
    }
    {
      SceneOptions o;
      o.psf_sigma_px = kNaN;
      const std::string m = Refusal([&] { o.Check(); });
      QVERIFY2(m.rfind("psf_sigma_px must be ", 0) == 0 && m.find(", not nan") != std::string::npos,
               m.c_str());
    }
    {
      ValidationOptions o;
      o.captures = 65;
      const std::string m = Refusal([&] { o.Check(64); });
      QVERIFY2(m.rfind("captures must be at most the rays (64)", 0) == 0 &&
                   m.find(", not 65") != std::string::npos,
               m.c_str());
    }
    {
      CalibrationOptions o;
      o.ray_width = o.ray_height = 30;
      o.noise.exposure_factor = kNaN;
      QCOMPARE(Refusal([&] { o.Check(); }),
               std::string("noise.exposure_factor must be in (1.05, 4], not nan"));
    }
  }

  void sourceSpecKeepsItsErrorAndField() {
    SourceSpec s;
    s.channels = 2;
    try {
      s.Check();
      QFAIL("2 channels were accepted");
    } catch (const SourceError& e) {
      QCOMPARE(e.field(), std::string("channels"));
      QCOMPARE(std::string(e.what()), std::string("channels must be 1 or 3, not 2"));
    }
    s.channels = 3;
    s.npy_noise_relative = kNaN;
    try {
      s.Check();
      QFAIL("a NaN noise was accepted");
    } catch (const SourceError& e) {
      QCOMPARE(e.field(), std::string("noise"));
      QCOMPARE(std::string(e.what()),
               std::string("npy_noise_relative must be a finite fraction >= 0, not nan"));
    }
  }
};

SP_TEST_MAIN(TestCheck)
#include "test_check.moc"
