// The Aravis backend on Aravis' in-process fake camera ("Fake_1", no network): it is listed and
// opened, its live stream delivers frames with the newest winning over a slow consumer, and its
// image brightens with exposure and gain (the fake scales its test pattern by both).

#include <atomic>
#include <chrono>
#include <memory>
#include <mutex>
#include <numeric>
#include <string>
#include <thread>
#include <vector>

#include "hw/camera/aravis_camera.h"
#include "hw/camera/camera.h"
#include "hw/rig/rig_setup.h"
#include "tests/test_main.h"

using namespace sp::hw;

namespace {

double Mean(const Frame& f) {
  return std::accumulate(f.pixels.begin(), f.pixels.end(), 0.0) / double(f.pixels.size());
}

}  // namespace

class TestAravisFake : public QObject {
  Q_OBJECT

 private slots:
  void initTestCase() { EnableAravisFakeCamera(); }

  void listedAndOpened() {
    bool found = false;
    for (const CameraInfo& c : ListCameras())
      if (c.id == "Fake_1") {
        found = true;
        QCOMPARE(c.backend, std::string("aravis-fake"));
      }
    QVERIFY2(found, "the in-process fake camera is not listed");
    std::unique_ptr<Camera> cam = OpenCamera("Fake_1");
    const CameraCapabilities caps = cam->capabilities();
    QVERIFY(caps.width > 0 && caps.height > 0);
    QVERIFY(caps.has_exposure && caps.has_gain);
    QVERIFY(!caps.software_trigger);  // the fake ignores TriggerMode: Snap takes a free frame
    QVERIFY(!caps.pixel_formats.empty());
    QCOMPARE(cam->pixel_format(), PixelFormat::kMono8);
    const Frame f = cam->Snap(2000);
    QCOMPARE(f.width, caps.width);
    QCOMPARE(f.channels, 1);
    QCOMPARE(f.bits, 8);
  }

  // A camera whose noise is unknown is refused for acquisitions, with what to do; the nominal
  // model is taken only when asked for (or for calibration, which measures it, or to weigh the
  // merge when repeats measure the noise); a measured profile is used when it is this camera's,
  // at this format's bits.
  void unknownNoiseIsRefused() {
    std::unique_ptr<Camera> cam = OpenCamera("Fake_1");
    RigSetup setup;
    setup.camera = "Fake_1";
    sp::core::CameraModelOptions nominal;
    nominal.bits = 8;
    nominal.gain_e_per_dn = 40;
    nominal.dark_level_dn = 4;
    std::string refusal;
    try {
      ResolveCameraNoise(*cam, setup, nominal);
    } catch (const std::invalid_argument& e) {
      refusal = e.what();
    }
    qInfo("%s", refusal.c_str());
    QVERIFY(refusal.find("its noise is not measured") != std::string::npos);
    QVERIFY(refusal.find("calibrate") != std::string::npos);
    QVERIFY(refusal.find("--nominal-noise") != std::string::npos);
    QVERIFY(refusal.find("--noise-from-repeats") != std::string::npos);

    setup.nominal_noise = true;
    CameraNoise n = ResolveCameraNoise(*cam, setup, nominal);
    QVERIFY(n.nominal);
    QCOMPARE(n.source, std::string("nominal"));
    QCOMPARE(n.model.gain_e_per_dn, 40.0);
    setup.nominal_noise = false;
    // Measured on every capture from repeats: taken, and said; the nominal model only weighs
    // the merge.
    setup.noise_repeats = 4;
    n = ResolveCameraNoise(*cam, setup, nominal);
    QVERIFY(!n.nominal);
    QVERIFY2(n.source.find("measured on every capture (4 repeats") == 0, n.source.c_str());
    QCOMPARE(n.model.gain_e_per_dn, 40.0);
    setup.noise_repeats = 1;  // one capture measures no spread
    QVERIFY_THROWS_EXCEPTION(std::invalid_argument, setup.Check());
    setup.noise_repeats = 0;
    setup.require_known_noise = false;  // a raw rig for calibration
    QVERIFY(ResolveCameraNoise(*cam, setup, nominal).nominal);
    setup.require_known_noise = true;

    sp::core::CameraNoiseProfile p;
    p.measured = true;
    p.camera = CameraIdentity(cam->info());
    p.bits = 8;
    p.gain_dn_per_e = 0.05;  // 20 e/DN
    p.read_noise_dn = 0.5;
    p.dark_level_dn = 3;
    p.saturation_dn = 255;
    setup.noise = p;
    setup.noise_file = "rig.json";
    n = ResolveCameraNoise(*cam, setup, nominal);
    QVERIFY(!n.nominal);
    QCOMPARE(n.source, std::string("measured (rig.json)"));
    QCOMPARE(n.model.gain_e_per_dn, 20.0);
    QCOMPARE(n.model.read_noise_e, 10.0);
    // The same DN stands for the same radiance: the sensitivity followed the gain.
    QCOMPARE(n.model.gain_e_per_dn / n.model.sensitivity_e_per_unit_us,
             nominal.gain_e_per_dn / nominal.sensitivity_e_per_unit_us);
    // Measured at this format and gain: taken; at another gain: refused, and named.
    setup.noise.pixel_format = "Mono8";
    setup.noise.camera_gain = cam->gain();
    QVERIFY(!ResolveCameraNoise(*cam, setup, nominal).nominal);
    setup.noise.camera_gain = cam->gain() + 3;
    try {
      ResolveCameraNoise(*cam, setup, nominal);
      QFAIL("a profile measured at another gain was taken");
    } catch (const std::invalid_argument& e) {
      QVERIFY2(std::string(e.what()).find("was measured at gain") != std::string::npos, e.what());
    }
    setup.noise.camera_gain = -1;
    // Another camera's profile, or one measured at other bits, is refused and named.
    setup.noise.camera = "Basler acA1300 40012345";
    QVERIFY_THROWS_EXCEPTION(std::invalid_argument, ResolveCameraNoise(*cam, setup, nominal));
    setup.noise.camera = p.camera;
    setup.noise.bits = 12;
    try {
      ResolveCameraNoise(*cam, setup, nominal);
      QFAIL("a profile at other bits was taken");
    } catch (const std::invalid_argument& e) {
      QVERIFY(std::string(e.what()).find("measured at 12 bits") != std::string::npos);
    }
  }

  // A consumer slower than the camera gets the newest frame each time, never a backlog, and
  // nothing after StopStream returns.
  void streamLatestWins() {
    std::unique_ptr<Camera> cam = OpenCamera("Fake_1");
    std::mutex m;
    std::vector<uint64_t> seq;
    std::atomic<int> calls{0};
    cam->StartStream([&](std::shared_ptr<const Frame> f) {
      {
        std::lock_guard<std::mutex> lock(m);
        seq.push_back(f->sequence);
      }
      ++calls;
      std::this_thread::sleep_for(std::chrono::milliseconds(150));  // slower than 25 fps
    });
    QVERIFY(cam->streaming());
    QVERIFY_THROWS_EXCEPTION(std::logic_error, cam->Snap(100));
    std::this_thread::sleep_for(std::chrono::milliseconds(1500));
    cam->StopStream();
    QVERIFY(!cam->streaming());
    const int after_stop = calls;
    std::this_thread::sleep_for(std::chrono::milliseconds(300));
    QCOMPARE(int(calls), after_stop);
    const FrameStream::Stats s = cam->stream_stats();
    std::lock_guard<std::mutex> lock(m);
    QVERIFY2(seq.size() >= 5, qPrintable(QString("only %1 frames").arg(seq.size())));
    QVERIFY2(s.replaced > 0, "no frame was dropped for a newer one");
    double gaps = 0;
    for (size_t i = 1; i < seq.size(); ++i) {
      QVERIFY(seq[i] > seq[i - 1]);
      gaps += double(seq[i] - seq[i - 1]);
    }
    // At 25 fps and 150 ms per call about 4 frames pass per call; the stream skips to the newest.
    QVERIFY2(gaps / double(seq.size() - 1) >= 2,
             qPrintable(QString("mean sequence step %1").arg(gaps / double(seq.size() - 1))));
    // The camera snaps again after streaming.
    QCOMPARE(cam->Snap(2000).channels, 1);
  }

  void exposureBrightens() {
    std::unique_ptr<Camera> cam = OpenCamera("Fake_1");
    cam->set_gain(0);
    double last = -1;
    for (double e : {2000.0, 4000.0, 8000.0}) {
      QCOMPARE(cam->set_exposure_us(e), e);
      const Frame f = cam->Snap(2000);
      QCOMPARE(f.exposure_us, e);
      const double mean = Mean(f);
      QVERIFY2(mean > last + 0.02,
               qPrintable(QString("exposure %1 us: mean %2 after %3").arg(e).arg(mean).arg(last)));
      last = mean;
    }
    QVERIFY_THROWS_EXCEPTION(std::invalid_argument, cam->set_exposure_us(-5));
  }

  void gainBrightens() {
    std::unique_ptr<Camera> cam = OpenCamera("Fake_1");
    cam->set_exposure_us(2000);
    double last = -1;
    for (double g : {0.0, 1.0, 2.0}) {
      cam->set_gain(g);
      const Frame f = cam->Snap(2000);
      QCOMPARE(f.gain, g);
      const double mean = Mean(f);
      QVERIFY2(mean > last + 0.02,
               qPrintable(QString("gain %1: mean %2 after %3").arg(g).arg(mean).arg(last)));
      last = mean;
    }
  }
};

SP_TEST_MAIN(TestAravisFake)
#include "test_aravis_fake.moc"
