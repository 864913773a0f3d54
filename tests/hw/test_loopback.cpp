// The display loopback on a two-screen Xvfb: RunLoopback shows patterns in the projector window
// on the second screen, grabs that screen, finds every pattern pixel for pixel, and reports the
// display-to-capture latency; a missing screen and a call off the GUI thread are refused.

#include <stdexcept>
#include <string>
#include <thread>

#include "hw/device_error.h"
#include "hw/rig/loopback.h"
#include "tests/hw/hw_test_util.h"
#include "tests/test_main.h"

using namespace sp::hw;

class TestLoopback : public QObject {
  Q_OBJECT

 private slots:
  void initTestCase() {
    if (!sp::test::X11SkipReason().empty()) SP_SKIP_UNLESS_CI(sp::test::X11SkipReason());
  }

  void patternsArrivePixelExact() {
    LoopbackOptions o;
    o.screen = "1";
    o.patterns = 8;
    const LoopbackReport r = RunLoopback(o);
    qInfo("%s", r.Summary().c_str());
    QCOMPARE(r.width, 1024);
    QCOMPARE(r.height, 768);
    QCOMPARE(r.patterns, 8);
    QCOMPARE(r.exact, 8);
    QVERIFY(r.passed());
    QCOMPARE(r.worst_pattern, -1);
    QCOMPARE(int(r.latency_ms.size()), 8);
    QVERIFY(r.latency_mean_ms > 0 && r.latency_mean_ms <= r.latency_max_ms);
    QVERIFY(r.latency_max_ms < o.timeout_ms);
    QVERIFY(r.present_mean_ms > 0);
    QVERIFY(r.grab_ms > 0);
    QVERIFY(r.recommended_settle_ms >= 0);
    // The summary names the option and says why its figure can be below the latency.
    const std::string summary = r.Summary();
    QVERIFY2(summary.find("recommended --settle-ms for the display path: ") != std::string::npos, summary.c_str());
    if (r.recommended_settle_ms == 0)
      QVERIFY2(summary.find("a capture waits for that report") != std::string::npos, summary.c_str());
  }

  void missingScreenRefused() {
    LoopbackOptions o;
    o.screen = "HDMI-1";
    try {
      RunLoopback(o);
      QFAIL("the loopback ran on a screen that is not there");
    } catch (const DeviceError& e) {
      QVERIFY2(std::string(e.what()).rfind("screen 'HDMI-1' not found; screens: 0: ", 0) == 0,
               e.what());
    }
  }

  void offGuiThreadRefused() {
    bool refused = false;
    std::thread t([&] {
      try {
        RunLoopback(LoopbackOptions());
      } catch (const std::logic_error&) {
        refused = true;
      }
    });
    t.join();
    QVERIFY(refused);
  }
};

SP_X11_TEST_MAIN(TestLoopback)
#include "test_loopback.moc"
