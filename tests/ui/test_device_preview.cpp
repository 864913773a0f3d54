// The live preview on hardware devices, on an X server of two screens (an Xvfb the test starts
// itself) and Aravis' fake GigE Vision camera on 127.0.0.1 (started and stopped by its PID):
// the preview streams the camera (the view's pixels are the frame's, through an sRGB encoding
// computed here), the exposure and gain reach the device (read back by arv-tool, a separate
// GigE Vision client), the projector window shows the preview's pattern on the second screen
// pixel for pixel, a killed camera pauses the preview with a message and a restarted one
// brings it back by itself, an acquisition's lease makes the preview let go of both devices,
// and the hardware layer's virtual camera sees the pattern on its own simulated projector.

#include <QApplication>
#include <QPixmap>
#include <QProcess>
#include <QScreen>
#include <QSignalSpy>
#include <cmath>
#include <memory>
#include <mutex>
#include <string>

#include "hw/camera/frame.h"
#include "hw/projector/virtual_projector.h"
#include "tests/hw/hw_test_util.h"
#include "tests/ui/ui_test_main.h"
#include "ui/devices/device_lease.h"
#include "ui/image/image_view.h"
#include "ui/image/palette.h"
#include "ui/preview/device_preview.h"
#include "ui/preview/preview_panel.h"
#include "ui/preview/preview_projector.h"

using namespace sp::ui;

namespace {

// sRGB's encoding of a linear value in [0, 1], as an 8-bit level.
int SrgbLevel(double v) {
  v = std::clamp(v, 0.0, 1.0);
  const double e = v <= 0.0031308 ? 12.92 * v : 1.055 * std::pow(v, 1 / 2.4) - 0.055;
  return int(std::lround(255 * e));
}

// Waits (event loop running) until `done` holds, up to `seconds`.
template <typename Done>
bool WaitUntil(Done done, double seconds) {
  QElapsedTimer t;
  t.start();
  while (!done()) {
    if (t.elapsed() > seconds * 1000) return false;
    QTest::qWait(20);
  }
  return true;
}

// A GenICam feature of the device, read by arv-tool (its own GigE Vision connection).
QString ReadFeature(const std::string& id, const QString& feature) {
  QProcess p;
  p.start(QString::fromStdString(sp::test::FindProgram("arv-tool-0.8")),
          {QStringLiteral("-n"), QString::fromStdString(id), QStringLiteral("control"), feature});
  if (!p.waitForFinished(10000)) return QString();
  // "ExposureTimeAbs = 20000"
  const QString out = QString::fromUtf8(p.readAllStandardOutput());
  const int eq = out.indexOf(QLatin1Char('='));
  return eq < 0 ? QString() : out.mid(eq + 1).trimmed().section(QLatin1Char(' '), 0, 0);
}

// The second screen's pixels.
QImage GrabScreen(int index) {
  QScreen* s = QGuiApplication::screens().value(index);
  return s ? s->grabWindow(0).toImage().convertToFormat(QImage::Format_RGB32) : QImage();
}

}  // namespace

class DevicePreviewTest : public QObject {
  Q_OBJECT

 private slots:
  void initTestCase() {
    if (!sp::test::X11SkipReason().empty()) SP_SKIP_UNLESS_CI(sp::test::X11SkipReason());
    QVERIFY2(QGuiApplication::screens().size() >= 2, "the Xvfb has two screens");
    std::string why;
    if (!camera_.Start(&why)) SP_SKIP_UNLESS_CI(why);
  }

  void previewStreamsTheCameraAndProjectsThePattern() {
    PreviewPanel panel;
    panel.resize(420, 720);
    panel.show();
    panel.setPattern(PreviewPatternKind::kFocusTarget);
    panel.setExposure(10000);
    panel.setDevices(FakeCamera());
    QVERIFY(panel.deviceMode());
    QVERIFY2(WaitUntil([&] { return panel.framesShown() >= 5; }, 20),
             qPrintable(panel.deviceStatus()));
    QVERIFY2(panel.deviceStatus().contains(QStringLiteral("Live")), qPrintable(panel.deviceStatus()));

    // The view shows the frame: every pixel is the frame's value, sRGB-encoded.
    std::shared_ptr<const DevicePreviewFrame> f = panel.lastDeviceFrame();
    QVERIFY(f && f->frame);
    const QImage shown = panel.cameraView()->image();
    QCOMPARE(shown.width(), f->frame->width);
    QCOMPARE(shown.height(), f->frame->height);
    int64_t off = 0, varied = 0;
    const int first = qRed(shown.pixel(0, 0));
    for (int y = 0; y < shown.height(); y += 7)
      for (int x = 0; x < shown.width(); x += 5) {
        const QRgb p = shown.pixel(x, y);
        if (p == SaturationColour().rgb()) continue;  // saturated, marked red
        if (std::abs(qRed(p) - SrgbLevel(f->frame->at(x, y))) > 1) ++off;
        if (qRed(p) != first) ++varied;
      }
    QCOMPARE(off, int64_t(0));
    QVERIFY2(varied > 100, "the fake camera's ramp is in the view, not a flat image");

    // Exposure and gain reach the device.
    panel.setExposure(20000);
    QVERIFY(WaitUntil([&] {
      auto g = panel.lastDeviceFrame();
      return g && g->frame && std::abs(g->frame->exposure_us - panel.exposure()) < 1;
    }, 10));
    // The device keeps whole microseconds.
    const double applied = ReadFeature(camera_.id(), QStringLiteral("ExposureTimeAbs")).toDouble();
    QVERIFY2(std::abs(applied - panel.exposure()) <= 1, qPrintable(QString::number(applied)));
    panel.setGain(5);
    QTest::qWait(500);
    QCOMPARE(ReadFeature(camera_.id(), QStringLiteral("GainRaw")).toInt(), 5);

    // Frame rate and pixel format from the camera's own list, raw or demosaiced.
    panel.setFrameRate(10);
    QTest::qWait(300);
    QCOMPARE(ReadFeature(camera_.id(), QStringLiteral("AcquisitionFrameRate")).toDouble(), 10.0);
    panel.setRaw(true);
    panel.setPixelFormat(QStringLiteral("BayerRG8"));
    QVERIFY2(WaitUntil([&] {
      auto g = panel.lastDeviceFrame();
      return g && g->frame && g->frame->format == sp::hw::PixelFormat::kBayerRG8;
    }, 10), qPrintable(panel.deviceStatus()));
    QCOMPARE(ReadFeature(camera_.id(), QStringLiteral("PixelFormat")), QStringLiteral("BayerRG8"));
    QCOMPARE(panel.lastDeviceFrame()->frame->channels, 1);  // the mosaic as it comes
    panel.setRaw(false);
    QVERIFY(WaitUntil([&] { return panel.lastDeviceFrame()->frame->channels == 3; }, 10));
    panel.setPixelFormat(QStringLiteral("Mono8"));
    QVERIFY(WaitUntil([&] {
      return panel.lastDeviceFrame()->frame->format == sp::hw::PixelFormat::kMono8;
    }, 10));
    // A frame is shown within a display refresh of its arrival (the GUI thread is never held
    // up by the camera); 60 Hz here.
    qInfo("median display delay %.2f ms", panel.displayLatencyMs());
    QVERIFY2(panel.displayLatencyMs() >= 0 && panel.displayLatencyMs() < 1000 / 60.0,
             qPrintable(QString::number(panel.displayLatencyMs())));

    // The projector's screen shows the pattern pixel for pixel.
    PreviewProjector* projector = panel.projector();
    QVERIFY2(projector->open(), qPrintable(projector->status()));
    const int w = projector->width(), h = projector->height();
    QCOMPARE(w, QGuiApplication::screens()[1]->geometry().width());
    const sp::core::Image expected = projector->shown();
    QCOMPARE(expected.rows(), int64_t(w) * h);
    int64_t wrong = -1;
    WaitUntil([&] {
      const QImage grab = GrabScreen(1);
      if (grab.width() < w || grab.height() < h) return false;
      wrong = 0;
      for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x)
          if (qGray(grab.pixel(x, y)) != int(std::lround(255 * expected(int64_t(y) * w + x, 0))))
            ++wrong;
      return wrong == 0;
    }, 5);
    QCOMPARE(wrong, int64_t(0));
    // Not live: the projector goes dark.
    panel.setLive(false);
    QVERIFY(WaitUntil([&] { return projector->shown().maxCoeff() == 0; }, 2));
    QVERIFY(WaitUntil([&] { return qGray(GrabScreen(1).pixel(w / 2, h / 2)) == 0; }, 5));
  }

  void killedCameraPausesAndResumes() {
    PreviewPanel panel;
    panel.show();
    panel.setDevices(FakeCamera());
    QVERIFY2(WaitUntil([&] { return panel.framesShown() >= 3; }, 20),
             qPrintable(panel.deviceStatus()));
    camera_.Kill();
    QVERIFY2(WaitUntil([&] { return panel.deviceStatus().contains(QStringLiteral("paused")); }, 15),
             qPrintable(panel.deviceStatus()));
    QVERIFY2(panel.deviceStatus().contains(QString::fromStdString(camera_.id())),
             qPrintable(panel.deviceStatus()));
    const int before = panel.framesShown();
    QTest::qWait(1500);
    QCOMPARE(panel.framesShown(), before);  // paused: nothing shown from a dead camera
    QVERIFY(camera_.Restart());
    QVERIFY2(WaitUntil([&] { return panel.framesShown() >= before + 3; }, 40),
             qPrintable(panel.deviceStatus()));
    QVERIFY2(panel.deviceStatus().contains(QStringLiteral("Live")), qPrintable(panel.deviceStatus()));
  }

  void aLeaseReleasesTheDevices() {
    PreviewPanel panel;
    panel.show();
    panel.setDevices(FakeCamera());
    QVERIFY2(WaitUntil([&] { return panel.framesShown() >= 3; }, 40),
             qPrintable(panel.deviceStatus()));
    QVERIFY2(panel.projector()->open(), qPrintable(panel.projector()->status()));
    {
      DeviceLease lease;  // what an acquisition takes before it opens the devices
      QVERIFY(!panel.projector()->open());
      // The camera is let go of: another client can take control of it.
      auto cam = sp::hw::OpenCamera(camera_.id());
      QVERIFY(cam != nullptr);
      const int before = panel.framesShown();
      QTest::qWait(500);
      QCOMPARE(panel.framesShown(), before);
    }
    const int before = panel.framesShown();
    QVERIFY2(WaitUntil([&] { return panel.framesShown() >= before + 3; }, 20),
             qPrintable(panel.deviceStatus()));
    QVERIFY2(panel.projector()->open(), qPrintable(panel.projector()->status()));
  }

  void screenRemovedClosesTheProjectorUntilItIsBack() {
    PreviewPanel panel;
    panel.show();
    panel.setDevices(FakeCamera());
    PreviewProjector* projector = panel.projector();
    QVERIFY2(WaitUntil([&] { return projector->open(); }, 10), qPrintable(projector->status()));
    QScreen* second = QGuiApplication::screens().at(1);
    emit qGuiApp->screenRemoved(second);  // what Qt sends when the cable is pulled
    QVERIFY(WaitUntil([&] { return !projector->open(); }, 5));
    QVERIFY2(projector->status().contains(QStringLiteral("gone")), qPrintable(projector->status()));
    emit qGuiApp->screenAdded(second);  // plugged back in
    QVERIFY2(WaitUntil([&] { return projector->open(); }, 5), qPrintable(projector->status()));
    QCOMPARE(projector->shown().rows(), int64_t(second->geometry().width()) * second->geometry().height());
  }

  // Settings outside the camera's ranges are clamped to them, and the status says so.
  void settingsOutsideTheRangesAreClampedAndSaid() {
    std::mutex m;
    DevicePreviewStatus last;
    DeviceCameraPreview live(nullptr, [&](const DevicePreviewStatus& st) {
      std::lock_guard<std::mutex> lock(m);
      last = st;
    });
    DevicePreviewSettings s;
    s.exposure_us = 5e7;  // the virtual camera: 1 us .. 10 s
    s.gain = 40;          // 1 .. 16
    s.frame_rate = 500;   // 1 .. 100
    s.pixel_format = "RGB12";
    live.SetSettings(s);
    live.Open("virtual");
    QVERIFY(WaitUntil([&] {
      std::lock_guard<std::mutex> lock(m);
      return last.state == DevicePreviewStatus::State::kLive;
    }, 10));
    std::lock_guard<std::mutex> lock(m);
    QCOMPARE(last.exposure_us, 1e7);
    QCOMPARE(last.gain, 16.0);
    QCOMPARE(last.frame_rate, 100.0);
    std::string notes;
    for (const std::string& n : last.notes) notes += n + "\n";
    QVERIFY2(notes.find("exposure 5e+07 us is outside the camera's range 1 .. 1e+07: set to 1e+07") !=
                 std::string::npos, notes.c_str());
    QVERIFY2(notes.find("gain 40") != std::string::npos, notes.c_str());
    QVERIFY2(notes.find("frame rate 500") != std::string::npos, notes.c_str());
    QVERIFY2(notes.find("pixel format RGB12 is not one this camera offers") != std::string::npos,
             notes.c_str());
  }

  void virtualCameraSeesThePatternOnItsProjector() {
    PreviewPanel panel;
    panel.show();
    DeviceChoice choice;
    choice.camera = QStringLiteral("virtual");
    panel.setExposure(20000);
    panel.setPattern(PreviewPatternKind::kCheckerboard);
    panel.setDevices(choice);
    QVERIFY2(WaitUntil([&] { return panel.projector()->open() && panel.framesShown() >= 3; }, 20),
             qPrintable(panel.deviceStatus()));
    const sp::core::Image pattern = panel.projector()->shown();
    QCOMPARE(pattern.rows(), int64_t(64 * 64));
    QVERIFY(pattern.minCoeff() == 0 && pattern.maxCoeff() == 1);
    // The frames follow the checkerboard: lit cells brighter than dark ones.
    const int shown = panel.framesShown();
    QVERIFY(WaitUntil([&] { return panel.framesShown() > shown + 1; }, 10));
    std::shared_ptr<const DevicePreviewFrame> f = panel.lastDeviceFrame();
    QVERIFY(f && f->frame);
    double lit = 0, dark = 0;
    for (int i = 0; i < 64 * 64; ++i)
      (pattern(i, 0) > 0 ? lit : dark) += double(f->frame->at(i % 64, i / 64));
    QVERIFY2(lit > 3 * dark, qPrintable(QStringLiteral("lit %1, dark %2").arg(lit).arg(dark)));

    // Too long an exposure: the saturated pixels are red in the view, and only they.
    panel.setExposure(1e6);
    QVERIFY(WaitUntil([&] {
      auto g = panel.lastDeviceFrame();
      return g && g->frame && g->frame->exposure_us == 1e6 && g->saturated > 0;
    }, 10));
    f = panel.lastDeviceFrame();
    const QImage view = panel.cameraView()->image();
    int64_t red = 0, mismatched = 0;
    for (int i = 0; i < 64 * 64; ++i) {
      const bool clipped = f->frame->raw(i % 64, i / 64) >= f->frame->full_scale();
      const bool is_red = view.pixel(i % 64, i / 64) == SaturationColour().rgb();
      red += is_red ? 1 : 0;
      mismatched += clipped != is_red ? 1 : 0;
    }
    QCOMPARE(red, f->saturated);
    QCOMPARE(mismatched, int64_t(0));
    panel.setExposure(20000);

    // HDR through the rig's bracket and merge: radiance, with its white level.
    panel.setHdr(true);
    QVERIFY2(WaitUntil([&] {
      auto g = panel.lastDeviceFrame();
      return g && g->hdr.rows() == 64 * 64;
    }, 20), qPrintable(panel.deviceStatus()));
    f = panel.lastDeviceFrame();
    QVERIFY(f->white > 0 && std::isfinite(f->hdr.sum()) && f->hdr.maxCoeff() > 0);
  }

 private:
  // The fake camera, its projector on the second screen (by index: Xvfb names every screen
  // 'screen').
  DeviceChoice FakeCamera() const {
    DeviceChoice choice;
    choice.camera = QString::fromStdString(camera_.id());
    choice.screen = QStringLiteral("1");
    return choice;
  }

  sp::test::FakeGvCamera camera_;
};

int main(int argc, char** argv) {
  return sp::test::RunX11Test<QApplication, DevicePreviewTest>(argc, argv);
}

#include "test_device_preview.moc"
