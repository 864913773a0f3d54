// The projector window on a real X server (a two-screen Xvfb the test starts itself): it goes
// fullscreen on the second screen and a screenshot (xwd + convert, as a user would take one)
// shows the pattern pixel for pixel; a missing screen is refused with the list of screens; the
// screen grab sees the same pixels; and when the screen disappears mid-acquisition the rig
// stops with a clear error, then continues on a reopened projector; under
// FaultTolerantMeasurement a whole acquisition pauses while the screen is gone and continues by
// itself on the screen, reopened by its index, once it is back, ending as an uninterrupted run.

#include <QGuiApplication>
#include <QImage>
#include <QMetaObject>
#include <QScreen>
#include <chrono>
#include <cstdlib>
#include <memory>
#include <random>
#include <stdexcept>
#include <string>
#include <thread>

#include "core/engine/acquisition.h"
#include "core/engine/forwarding_measurement.h"
#include "core/engine/measurement.h"
#include "hw/camera/screen_grab_camera.h"
#include "hw/projector/screen_projector.h"
#include "hw/rig/rig.h"
#include "hw/rig/rig_reconnector.h"
#include "tests/hw/hw_test_util.h"
#include "tests/test_main.h"

using namespace sp;
using namespace sp::hw;

namespace {

// Random colour tiles of 8 x 8 pixels with a one-pixel checker every 7th column.
core::Image RandomPattern(int w, int h, uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_int_distribution<int> level(0, 255);
  core::Image tiles(int64_t((w + 7) / 8) * ((h + 7) / 8), 3);
  for (Eigen::Index i = 0; i < tiles.size(); ++i) tiles.data()[i] = level(rng) / 255.0;
  core::Image p(int64_t(w) * h, 3);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      for (int c = 0; c < 3; ++c)
        p(int64_t(y) * w + x, c) =
            x % 7 == 0 ? ((x + y) & 1) : tiles(int64_t(y / 8) * ((w + 7) / 8) + x / 8, c);
  return p;
}

// Pixels of `image` that differ from the pattern's 8-bit levels.
int64_t Mismatch(const QImage& image, const core::Image& pattern) {
  const QImage rgb = image.convertToFormat(QImage::Format_RGB32);
  int64_t bad = 0;
  for (int y = 0; y < rgb.height(); ++y)
    for (int x = 0; x < rgb.width(); ++x) {
      const QRgb v = rgb.pixel(x, y);
      const int64_t i = int64_t(y) * rgb.width() + x;
      if (qRed(v) != std::lround(255 * pattern(i, 0)) ||
          qGreen(v) != std::lround(255 * pattern(i, 1)) ||
          qBlue(v) != std::lround(255 * pattern(i, 2)))
        ++bad;
    }
  return bad;
}

// A screenshot of X screen `screen` of the test's display, as a user would take it.
QImage Screenshot(int screen, std::string* why) {
  const std::string xwd = sp::test::FindProgram("xwd");
  const std::string convert = "/usr/bin/convert";
  if (xwd.empty() || ::access(convert.c_str(), X_OK) != 0) {
    *why = "xwd or /usr/bin/convert is not installed (x11-apps, imagemagick)";
    return QImage();
  }
  const std::string png = sp::test::ScratchDir("hw_screen_projector") + "/shot.png";
  const std::string cmd = xwd + " -root -silent -display " + std::getenv("DISPLAY") + "." +
                          std::to_string(screen) + " | " + convert + " xwd:- png:" + png;
  if (std::system(cmd.c_str()) != 0) {
    *why = "the screenshot command failed: " + cmd;
    return QImage();
  }
  return QImage(QString::fromStdString(png));
}

// A rig over a window projector and a screen grab of the same screen: T is the identity, and
// a noise model of 8 bits in which one DN is 1/255 makes captures equal the patterns.
RigOptions LoopbackRigOptions() {
  RigOptions o;
  o.camera.bits = 8;
  o.camera.gain_e_per_dn = 1;
  o.camera.read_noise_e = 0.1;
  o.camera.dark_level_dn = 1;
  o.camera.full_well_e = 1e5;
  o.camera.base_exposure_us = 10000;
  o.camera.sensitivity_e_per_unit_us = 255.0 / 10000;
  o.camera.max_exposures = 1;
  o.camera.exposures_above_base = 0;
  o.camera.black_frame_captures = 1;
  o.camera.projector_black_level = 0;
  o.pixel_format = "RGB8";
  return o;
}

std::shared_ptr<ScreenProjector> OpenProjector(const std::string& screen) {
  ScreenProjectorOptions o;
  o.screen = screen;
  o.settle_ms = 10;
  return std::make_shared<ScreenProjector>(o);
}

std::shared_ptr<ScreenGrabCamera> OpenGrab(const std::string& screen) {
  ScreenGrabOptions o;
  o.screen = screen;
  return std::make_shared<ScreenGrabCamera>(o);
}

}  // namespace

class TestScreenProjector : public QObject {
  Q_OBJECT

 private slots:
  void initTestCase() {
    if (!sp::test::X11SkipReason().empty()) SP_SKIP_UNLESS_CI(sp::test::X11SkipReason());
    QCOMPARE(QGuiApplication::platformName(), QStringLiteral("xcb"));
    QCOMPARE(QGuiApplication::screens().size(), 2);
  }

  void fullscreenOnSecondScreenPixelExact() {
    std::shared_ptr<ScreenProjector> projector = OpenProjector("1");
    QCOMPARE(projector->width(), 1024);
    QCOMPARE(projector->height(), 768);
    QCOMPARE(projector->info().id, std::string("screen:1"));
    const core::Image pattern = RandomPattern(1024, 768, 11);
    sp::test::RunOffGuiThread([&] { projector->Show(pattern); });
    QCOMPARE(projector->patterns_shown(), uint64_t(1));
    std::string why;
    const QImage shot = Screenshot(1, &why);
    if (shot.isNull()) SP_SKIP_UNLESS_CI(why);
    QCOMPARE(shot.width(), 1024);
    QCOMPARE(shot.height(), 768);
    QCOMPARE(Mismatch(shot, pattern), int64_t(0));
    // The first screen is left alone: its screenshot is not the pattern.
    const QImage first = Screenshot(0, &why);
    QVERIFY(!first.isNull());
    QVERIFY(Mismatch(first.copy(0, 0, 1024, 768), pattern) > 1000);
  }

  void screenGrabSeesThePattern() {
    std::shared_ptr<ScreenProjector> projector = OpenProjector("1");
    std::shared_ptr<ScreenGrabCamera> grab = OpenGrab("1");
    QCOMPARE(grab->capabilities().width, 1024);
    const core::Image pattern = RandomPattern(1024, 768, 12);
    Frame f;
    sp::test::RunOffGuiThread([&] {
      projector->Show(pattern);
      f = grab->Snap(2000);
    });
    QCOMPARE(f.channels, 3);
    int64_t bad = 0;
    for (int64_t i = 0; i < int64_t(1024) * 768; ++i)
      for (int c = 0; c < 3; ++c)
        bad += std::lround(f.pixels[size_t(i) * 3 + size_t(c)] * 255.0f) !=
               std::lround(pattern(i, c) * 255);
    QCOMPARE(bad, int64_t(0));
    // On the GUI thread the grab runs directly; Show would wait for itself and is refused.
    QCOMPARE(grab->Snap(2000).width, 1024);
    QVERIFY_THROWS_EXCEPTION(std::logic_error, projector->Show(pattern));
  }

  void missingScreenRefused_data() {
    QTest::addColumn<QString>("screen");
    QTest::addColumn<QString>("start");
    QTest::newRow("name") << "HDMI-1"
                          << "screen 'HDMI-1' not found; screens: ";
    QTest::newRow("index") << "2"
                           << "screen '2' not found; screens: ";
    QTest::newRow("ambiguous") << "screen"
                               << "screen name 'screen' matches 2 screens; give its "
                                  "index instead. Screens: ";
  }
  void missingScreenRefused() {
    QFETCH(QString, screen);
    QFETCH(QString, start);
    try {
      OpenProjector(screen.toStdString());
      QFAIL("a projector opened on a screen that is not there");
    } catch (const DeviceError& e) {
      const std::string msg = e.what();
      QVERIFY2(msg.rfind(start.toStdString(), 0) == 0, msg.c_str());
      QVERIFY2(msg.find("0: 'screen' 1280 x 800 at (0, 0); 1: 'screen' 1024 x 768 at (0, 0)") !=
                   std::string::npos,
               msg.c_str());
    }
  }

  // The screen disappears between two captures: the window hides, the projector reports once,
  // the rig's next capture fails with a sentence naming the projector; a reopened projector
  // (and grab) continue, and the loopback rig's capture is the pattern itself.
  void screenUnpluggedThenReopened() {
    std::shared_ptr<ScreenProjector> projector = OpenProjector("1");
    std::shared_ptr<ScreenGrabCamera> grab = OpenGrab("1");
    std::string reported;
    int reports = 0;
    projector->set_on_disconnected([&](const std::string& m) {
      reported = m;
      ++reports;
    });
    Rig rig(projector, grab, LoopbackRigOptions());
    QCOMPARE(rig.channels(), 3);
    const core::Pattern lit = core::Pattern::Blocks({{100, 100, 64, 32}});
    core::Capture c;
    sp::test::RunOffGuiThread([&] { c = rig.Acquire(lit); });
    const core::Image expected = lit.Rasterize(1024, 768);
    QVERIFY((c.value - expected.replicate(1, 3)).cwiseAbs().maxCoeff() < 1e-9);

    QScreen* second = QGuiApplication::screens().at(1);
    emit qGuiApp->screenRemoved(second);  // what Qt sends when the cable is pulled
    QCOMPARE(reports, 1);
    QVERIFY(!projector->connected());
    QVERIFY(!grab->connected());
    std::string message;
    sp::test::RunOffGuiThread([&] {
      try {
        rig.Acquire(lit);
      } catch (const core::MeasurementError& e) {
        message = e.what();
      }
    });
    QVERIFY2(message.rfind("projector 'screen:1' ('screen') was disconnected: its screen is "
                           "gone. Plug the projector back in, open it again and hand it to the "
                           "rig.",
                           0) == 0,
             message.c_str());
    QVERIFY2(message.find(reported) == 0, message.c_str());

    // Plugged back in: reopen both, hand them over, continue.
    rig.SetProjector(OpenProjector("1"));
    rig.SetCamera(OpenGrab("1"));
    sp::test::RunOffGuiThread([&] { c = rig.Acquire(lit); });
    QVERIFY((c.value - expected.replicate(1, 3)).cwiseAbs().maxCoeff() < 1e-9);
    QCOMPARE(rig.stats().captures, int64_t(2));
  }

  // The projector's screen is unplugged in the middle of an acquisition of 16 x 16 rays (the
  // screen grab loses it too): the acquisition pauses with the projector's message and waits;
  // when the screen is back, projector and grab are reopened on it, by index, on the GUI
  // thread, and the acquisition continues: the same tensor as without the fault.
  void screenUnpluggedMidAcquisition() {
    if (!sp::test::X11SkipReason().empty()) SP_SKIP_UNLESS_CI(sp::test::X11SkipReason());
    const PixelMap map = PixelMap::Identity(16, 16);
    // White saturates the 8-bit grab (a lower bound with a wide variance), so the RMS test
    // decides: T is the identity, resolved down to its pixels.
    core::AcquisitionOptions ao;
    ao.test.kind = core::Rank1TestKind::kRms;
    ao.test.rms_threshold = 0.02;
    core::AcquisitionResult reference;
    const auto t0 = std::chrono::steady_clock::now();
    {
      Rig rig(OpenProjector("1"), OpenGrab("1"), LoopbackRigOptions(), map);
      sp::test::RunOffGuiThread([&] { reference = core::Acquire(rig, ao); });
    }
    QVERIFY(reference.complete);
    qInfo("uninterrupted: %lld patterns, %d levels, %.1f s",
          static_cast<long long>(reference.patterns), int(reference.levels.size()),
          std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
    QVERIFY(reference.patterns > 8);

    Rig rig(OpenProjector("1"), OpenGrab("1"), LoopbackRigOptions(), map);
    class UnplugAt : public core::ForwardingMeasurement {
     public:
      using ForwardingMeasurement::ForwardingMeasurement;
      core::Capture Acquire(const core::Pattern& p) override {
        if (p.sequence == 6 && !done) {
          done = true;
          QMetaObject::invokeMethod(
              qGuiApp, [] { emit qGuiApp->screenRemoved(QGuiApplication::screens().at(1)); },
              Qt::BlockingQueuedConnection);
        }
        return ForwardingMeasurement::Acquire(p);
      }
      bool done = false;
    } unplug(rig);
    std::atomic<bool> back{false};
    RigReconnectOptions ro;
    ro.camera_id = "screen:1";
    ro.projector.screen = "1";
    ro.projector.settle_ms = 10;
    ro.open_projector = [&]() -> std::shared_ptr<Projector> {
      if (!back)
        throw DeviceError(core::FaultKind::kDisconnected, "screen '1'",
                          "screen '1' not found; screens: 0: 'screen' 1280 x 800 at (0, 0)");
      return OpenScreenProjector(ro.projector);
    };
    auto reconnect = std::make_unique<RigReconnector>(rig, ro);
    std::string paused_message, waiting_message;
    std::atomic<int> resumed{0};
    core::FaultToleranceOptions fo;
    fo.retry_interval_ms = 50;
    fo.give_up_after_s = 15;
    core::FaultCallbacks fc;
    fc.on_status = [&](core::FaultEvent e, const core::FaultStatus& s) {
      if (e == core::FaultEvent::kPaused) paused_message = s.message;
      if (e == core::FaultEvent::kStillWaiting) waiting_message = s.message;
      if (e == core::FaultEvent::kResumed) ++resumed;
      // The screen comes back after a few attempts.
      if (e == core::FaultEvent::kStillWaiting && s.attempts >= 3) back = true;
    };
    fc.reconnect = [&](const core::DeviceFault& f) { (*reconnect)(f); };
    core::FaultTolerantMeasurement ft(unplug, fo, fc);
    core::AcquisitionResult r;
    sp::test::RunOffGuiThread([&] { r = core::Acquire(ft, ao); });
    qInfo("%lld patterns in %.1f s in all; paused: %s", static_cast<long long>(r.patterns),
          std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(),
          paused_message.c_str());
    QVERIFY2(paused_message.rfind(
                 "projector 'screen:1' ('screen') was disconnected: its screen is gone", 0) == 0,
             paused_message.c_str());
    QVERIFY2(paused_message.find("[rig: capture 6, showing the pattern") != std::string::npos,
             paused_message.c_str());
    QVERIFY2(waiting_message.rfind("screen '1' not found", 0) == 0, waiting_message.c_str());
    QCOMPARE(resumed.load(), 1);
    QCOMPARE(reconnect->projectors_reopened(), 1);
    QCOMPARE(reconnect->cameras_reopened(), 1);
    QVERIFY(rig.projector()->connected());
    QVERIFY(rig.camera()->connected());
    QVERIFY(r.complete);
    QCOMPARE(r.patterns, reference.patterns);
    QVERIFY(r.tensor->factors() == reference.tensor->factors());
    reconnect.reset();  // here, on the GUI thread: the replaced window goes with it
  }
};

SP_X11_TEST_MAIN(TestScreenProjector)
#include "test_screen_projector.moc"
