// The Aravis backend on a real GigE Vision device: Aravis' fake GigE Vision camera
// (arv-fake-gv-camera-0.8) on the loopback interface, started and stopped by its PID. Software
// trigger gives exactly one frame per trigger; a frame that never comes and a camera that is
// killed mid-acquisition raise clear DeviceErrors through the rig; after a restart the camera
// is reopened, handed to the rig, and the acquisition continues.

#include <atomic>
#include <chrono>
#include <memory>
#include <string>
#include <thread>

#include "hw/camera/aravis_camera.h"
#include "hw/camera/camera.h"
#include "hw/projector/virtual_projector.h"
#include "hw/rig/rig.h"
#include "tests/hw/hw_test_util.h"
#include "tests/test_main.h"

using namespace sp;
using namespace sp::hw;

namespace {

// arv-fake-gv-camera-0.8 on 127.0.0.1 with a serial of its own, so that the test opens its
// own instance ("Aravis-Fake-<serial>").
class FakeGvCamera {
 public:
  ~FakeGvCamera() { Kill(); }
  std::string id() const { return "Aravis-Fake-" + serial_; }
  // Starts the camera and waits until Aravis discovers it. The GigE Vision port on 127.0.0.1
  // takes one camera at a time: if another one holds it, retry for a while.
  bool Start(std::string* why) {
    const std::string program = sp::test::FindProgram("arv-fake-gv-camera-0.8");
    if (program.empty()) {
      *why = "arv-fake-gv-camera-0.8 is not installed (apt-get install aravis-tools)";
      return false;
    }
    serial_ = "SP" + std::to_string(::getpid());
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(20);
    while (std::chrono::steady_clock::now() < deadline) {
      pid_ = sp::test::Spawn({program, "-i", "127.0.0.1", "-s", serial_});
      for (int i = 0; i < 50; ++i) {
        std::this_thread::sleep_for(std::chrono::milliseconds(100));
        int status = 0;
        if (::waitpid(pid_, &status, WNOHANG) == pid_) {  // exited: the port is taken
          pid_ = -1;
          break;
        }
        for (const CameraInfo& c : ListAravisCameras())
          if (c.id == id()) return true;
      }
      sp::test::Stop(pid_);
      std::this_thread::sleep_for(std::chrono::milliseconds(500));
    }
    *why = "the fake GigE Vision camera did not come up on 127.0.0.1 (is another one running?)";
    return false;
  }
  // Kills it abruptly, like pulling its cable.
  void Kill() { sp::test::Stop(pid_, SIGKILL); }

 private:
  pid_t pid_ = -1;
  std::string serial_;
};

// A rig on the fake camera: Mono8, a two-exposure bracket, one black frame.
RigOptions GigeRigOptions() {
  RigOptions o;
  o.camera.bits = 8;
  o.camera.dark_level_dn = 2;  // the model needs a few read-noise deviations of offset
  o.camera.gain_e_per_dn = 40;
  o.camera.full_well_e = 10500;
  o.camera.base_exposure_us = 10000;
  o.camera.bracket_stops = 1;
  o.camera.max_exposures = 2;
  o.camera.exposures_above_base = 0;
  o.camera.black_frame_captures = 1;
  o.camera.projector_black_level = 0;
  o.pixel_format = "Mono8";
  o.frame_timeout_ms = 1000;
  return o;
}

}  // namespace

class TestAravisGige : public QObject {
  Q_OBJECT

 private:
  FakeGvCamera fake_;
  std::string skip_;

  std::shared_ptr<AravisCamera> Open() {
    auto cam = std::make_shared<AravisCamera>(fake_.id());
    cam->SetRegion(0, 0, 64, 48);
    return cam;
  }

 private slots:
  void initTestCase() {
    if (!fake_.Start(&skip_)) QSKIP(skip_.c_str());
  }

  void listedAsGige() {
    bool found = false;
    for (const CameraInfo& c : ListCameras())
      if (c.id == fake_.id()) {
        found = true;
        QCOMPARE(c.backend, std::string("aravis-gige"));
        QCOMPARE(c.vendor, std::string("Aravis"));
      }
    QVERIFY(found);
  }

  // Exactly one frame per trigger: with 200 ms between triggers a free-running camera at
  // 25 fps would deliver five frames, so the device's frame counter must step by one.
  void softwareTriggerOneFramePerTrigger() {
    std::shared_ptr<AravisCamera> cam = Open();
    QVERIFY(cam->capabilities().software_trigger);
    QCOMPARE(cam->capabilities().width, 64);
    uint64_t last = 0;
    for (int i = 0; i < 5; ++i) {
      const Frame f = cam->Snap(1000);
      QCOMPARE(f.width, 64);
      QCOMPARE(f.height, 48);
      if (i > 0) QCOMPARE(f.sequence, last + 1);
      last = f.sequence;
      std::this_thread::sleep_for(std::chrono::milliseconds(200));
    }
    QCOMPARE(cam->GetFeature("TriggerMode"), std::string("On"));
    QCOMPARE(cam->GetFeature("TriggerSource"), std::string("Software"));
  }

  void pixelFormats() {
    std::shared_ptr<AravisCamera> cam = Open();
    cam->set_pixel_format(PixelFormat::kMono16);
    Frame f = cam->Snap(1000);
    QCOMPARE(f.format, PixelFormat::kMono16);
    QCOMPARE(f.bits, 16);
    cam->set_pixel_format(PixelFormat::kRGB8);
    f = cam->Snap(1000);
    QCOMPARE(f.channels, 3);
    cam->set_pixel_format(PixelFormat::kBayerRG8);
    f = cam->Snap(1000);
    QCOMPARE(f.channels, 3);  // demosaiced
    cam->set_demosaic(false);
    f = cam->Snap(1000);
    QCOMPARE(f.channels, 1);
    QCOMPARE(f.cfa, Cfa::kRGGB);
    QVERIFY_THROWS_EXCEPTION(std::invalid_argument, cam->set_pixel_format(PixelFormat::kMono12p));
    cam->set_pixel_format(PixelFormat::kMono8);
  }

  // The camera answers but the frame never comes (its trigger source is a line nobody drives).
  void frameTimeout() {
    std::shared_ptr<AravisCamera> cam = Open();
    cam->Snap(1000);  // enters software-trigger mode
    cam->SetFeature("TriggerSource", "Line0");
    try {
      cam->Snap(300);
      QFAIL("a frame came without a trigger");
    } catch (const DeviceError& e) {
      const std::string msg = e.what();
      QVERIFY2(msg.find("camera '" + fake_.id() +
                        "' delivered no frame within 300 ms of a "
                        "software trigger, although it answers") != std::string::npos,
               msg.c_str());
    }
    cam->SetFeature("TriggerSource", "Software");
    QCOMPARE(cam->Snap(1000).width, 64);
  }

  // The rig notices when the camera changes its pixel format behind its back.
  void wrongPixelFormat() {
    std::shared_ptr<AravisCamera> cam = Open();
    auto projector = std::make_shared<VirtualProjector>(64, 48, 0);
    Rig rig(projector, cam, GigeRigOptions());
    rig.Acquire(core::Pattern::Blocks({{0, 0, 8, 8}}));
    cam->set_pixel_format(PixelFormat::kMono16);
    try {
      rig.Acquire(core::Pattern::Blocks({{0, 0, 8, 8}}));
      QFAIL("the rig accepted Mono16 frames for a Mono8 noise model");
    } catch (const core::MeasurementError& e) {
      const std::string msg = e.what();
      QVERIFY2(msg.find("delivered a Mono16 frame, but the rig is set up for Mono8") !=
                   std::string::npos,
               msg.c_str());
    }
    cam->set_pixel_format(PixelFormat::kMono8);
    QCOMPARE(rig.Acquire(core::Pattern::Blocks({{0, 0, 8, 8}})).value.rows(), int64_t(64 * 48));
  }

  // Killed mid-acquisition: a clear error within seconds; restarted: reopened, handed to the
  // rig, and the acquisition continues.
  void disconnectAndReconnect() {
    std::shared_ptr<AravisCamera> cam = Open();
    auto projector = std::make_shared<VirtualProjector>(64, 48, 0);
    Rig rig(projector, cam, GigeRigOptions());
    QCOMPARE(rig.Acquire(core::Pattern::Blocks({{0, 0, 8, 8}})).value.rows(), int64_t(64 * 48));

    std::atomic<bool> started{false};
    std::string message;
    double error_after_s = -1;
    std::chrono::steady_clock::time_point killed;
    std::thread engine([&] {
      for (int i = 0; i < 1000; ++i) {
        try {
          rig.Acquire(core::Pattern::Blocks({{8, 8, 8, 8}}));
          started = true;
        } catch (const core::MeasurementError& e) {
          message = e.what();
          error_after_s =
              std::chrono::duration<double>(std::chrono::steady_clock::now() - killed).count();
          return;
        }
      }
    });
    while (!started) std::this_thread::sleep_for(std::chrono::milliseconds(10));
    std::this_thread::sleep_for(std::chrono::milliseconds(150));  // inside a capture
    killed = std::chrono::steady_clock::now();
    fake_.Kill();
    engine.join();
    qInfo("error %.1f s after the kill: %s", error_after_s, message.c_str());
    QVERIFY2(!message.empty(), "the rig kept capturing from a dead camera");
    QVERIFY2(message.find("camera '" + fake_.id() + "'") != std::string::npos, message.c_str());
    QVERIFY2(message.find("stopped responding") != std::string::npos ||
                 message.find("was disconnected") != std::string::npos,
             message.c_str());
    QVERIFY2(message.find("reopen it") != std::string::npos, message.c_str());
    QVERIFY2(message.find("[rig: capture") != std::string::npos, message.c_str());
    QVERIFY(error_after_s < 15);

    // Power it up again: reopen, hand over, continue.
    std::string why;
    QVERIFY2(fake_.Start(&why), why.c_str());
    std::shared_ptr<AravisCamera> again = Open();
    rig.SetCamera(again);
    const core::Capture c = rig.Acquire(core::Pattern::Blocks({{8, 8, 8, 8}}));
    QCOMPARE(c.value.rows(), int64_t(64 * 48));
    QCOMPARE(rig.stats().black_frames_taken, int64_t(2));  // retaken for the new camera
    cam.reset();  // the dead camera's object goes away quietly
  }
};

SP_TEST_MAIN(TestAravisGige)
#include "test_aravis_gige.moc"
