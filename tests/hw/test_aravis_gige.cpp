// The Aravis backend on a real GigE Vision device: Aravis' fake GigE Vision camera
// (arv-fake-gv-camera-0.8) on the loopback interface, started and stopped by its PID. Software
// trigger gives exactly one frame per trigger; a frame that never comes and a camera that is
// killed mid-acquisition raise clear DeviceErrors through the rig; after a restart the camera
// is reopened, handed to the rig, and the acquisition continues; under FaultTolerantMeasurement
// a whole acquisition pauses when the camera is killed, resumes by itself when it is started
// again, and ends exactly as an uninterrupted run.

#include <atomic>
#include <chrono>
#include <cstdio>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "core/engine/dense_measurement.h"
#include "core/engine/forwarding_measurement.h"
#include "core/lab/scene_transport.h"
#include "core/lab/scenes.h"
#include "core/run/run_controller.h"
#include "hw/camera/aravis_camera.h"
#include "hw/camera/camera.h"
#include "hw/projector/virtual_projector.h"
#include "hw/rig/rig.h"
#include "hw/rig/rig_reconnector.h"
#include "hw/rig/rig_setup.h"
#include "tests/hw/hw_test_util.h"
#include "tests/test_main.h"

using namespace sp;
using namespace sp::hw;

namespace {

using sp::test::FakeGvCamera;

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

double Since(std::chrono::steady_clock::time_point t) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count();
}

// The fake camera's frames are a diagonal ramp of its own (x + y + frame id), blind to what
// the projector shows, so no two runs see the same values. Each capture of the rig is checked
// (its size, one channel, finite: the rig refuses anything else), and the engine then gets the
// virtual lab's T p for the same pattern: which patterns are shown, in which order, and the
// resulting tensor can be compared exactly with an uninterrupted run, while every fault and
// delay comes from the real Aravis path.
class RigThenLab : public core::ForwardingMeasurement {
 public:
  RigThenLab(core::Measurement& rig, int w, int h)
      : ForwardingMeasurement(rig), lab_(LabTransport(w, h), LabNoise()) {}
  core::Capture Acquire(const core::Pattern& pattern) override {
    const core::Capture c = inner().Acquire(pattern);
    if (c.value.rows() != int64_t(width()) * height() || c.value.cols() != 1)
      throw core::MeasurementError("the rig delivered a capture of the wrong shape");
    core::Capture l = lab_.Acquire(pattern);
    l.simulated_s = c.simulated_s;
    std::lock_guard<std::mutex> lock(mutex_);
    sequences_.push_back(pattern.sequence);
    return l;
  }
  std::vector<int64_t> sequences() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return sequences_;
  }

 private:
  static core::DenseTransport LabTransport(int w, int h) {
    core::SceneOptions so;
    so.width = w;
    so.height = h;
    so.channels = 1;
    return core::ToDense(*core::MakeScene("groove-textured", so));
  }
  static core::DenseMeasurementOptions LabNoise() {
    core::DenseMeasurementOptions o;
    o.noise_sigma = 1e-4;
    o.seed = 11;
    return o;
  }
  core::DenseMeasurement lab_;
  mutable std::mutex mutex_;
  std::vector<int64_t> sequences_;
};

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
    if (!fake_.Start(&skip_)) SP_SKIP_UNLESS_CI(skip_);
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

  // A real GenICam device whose noise is not measured, with the noise from 4 repeats of each
  // capture: it runs, takes 4 HDR images per capture (and per black-level image), and measures
  // a variance from their spread (the fake's ramp moves with its frame counter, so it is not
  // the model's).
  void noiseFromRepeatsOnTheDevice() {
    auto projector = std::make_shared<VirtualProjector>(8, 8, 0);
    int64_t exposures_once = 0;
    {  // one control connection at a time: the first rig lets the camera go
      Rig once(projector, Open(), GigeRigOptions());
      once.Acquire(core::Pattern::Blocks({{0, 0, 4, 4}}));
      exposures_once = once.stats().exposures_taken;
    }
    RigOptions o = GigeRigOptions();
    o.noise_repeats = 4;
    Rig rig(projector, Open(), o);
    const core::Capture c = rig.Acquire(core::Pattern::Blocks({{0, 0, 4, 4}}));
    const RigStats& s = rig.stats();
    qInfo("%lld exposures (%lld without repeats), measured / model variance %.3g",
          static_cast<long long>(s.exposures_taken), static_cast<long long>(exposures_once),
          s.repeat_measured_variance / s.repeat_model_variance);
    QCOMPARE(s.exposures_taken, 4 * exposures_once);
    QCOMPARE(s.exposures_skipped, int64_t(0));  // the full bracket, four times
    QVERIFY(s.repeat_model_variance > 0 && s.repeat_measured_variance > 0);
    QVERIFY(core::AllFinite(c.variance) && (c.variance.array() > 0).all());
  }

  // The default bracket reaches down to 9.77 us, below the fake camera's shortest exposure: it
  // is trimmed to the camera's range, says so, and the rig takes it. A bracket set explicitly
  // stays as set, and the rig refuses it with the ranges in the message.
  void defaultBracketFitsTheCamera() {
    auto cam = Open();
    const CameraCapabilities caps = cam->capabilities();
    RigSetup setup;
    setup.camera = fake_.id();
    setup.pixel_format = "Mono8";
    setup.nominal_noise = true;
    const CameraNoise trimmed = RigCameraModel(*cam, setup);
    const std::vector<double> bracket = trimmed.model.Bracket();
    qInfo("camera %g .. %g us: %s", caps.exposure_min_us, caps.exposure_max_us, trimmed.bracket_note.c_str());
    QVERIFY(!trimmed.bracket_note.empty());
    QVERIFY(bracket.size() < size_t(core::CameraModelOptions{}.max_exposures));
    for (double e : bracket) QVERIFY(e >= caps.exposure_min_us && e <= caps.exposure_max_us);
    auto projector = std::make_shared<VirtualProjector>(8, 8, 0);
    RigOptions ro;
    ro.pixel_format = "Mono8";
    ro.camera = trimmed.model;
    { Rig rig(projector, cam, ro); }
    setup.exposures = core::CameraModelOptions{}.max_exposures;
    const CameraNoise asked = RigCameraModel(*cam, setup);
    QVERIFY(asked.bracket_note.empty());
    QCOMPARE(int(asked.model.Bracket().size()), setup.exposures);
    ro.camera = asked.model;
    QVERIFY_THROWS_EXCEPTION(std::invalid_argument, Rig(projector, cam, ro));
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

  // A whole acquisition (8 x 8 rays) under FaultTolerantMeasurement: the camera is killed
  // mid-acquisition, the acquisition pauses with a message naming the camera and the capture,
  // the camera is started again, and the acquisition resumes by itself, reopening the camera
  // by its id; it ends with exactly the tensor of an uninterrupted run, every pattern taken
  // once and in order.
  void killedMidAcquisitionPausesAndResumes() {
    // The uninterrupted run.
    const auto t_ref = std::chrono::steady_clock::now();
    core::AcquisitionResult reference;
    std::vector<int64_t> reference_sequences;
    {
      auto projector = std::make_shared<VirtualProjector>(8, 8, 0);
      Rig rig(projector, Open(), GigeRigOptions());
      RigThenLab m(rig, 8, 8);
      reference = core::Acquire(m, core::AcquisitionOptions{});
      reference_sequences = m.sequences();
    }
    const double ref_s = Since(t_ref);
    QVERIFY(reference.complete);
    QVERIFY(reference.patterns >= 12);
    qInfo("uninterrupted: %lld patterns in %.1f s", static_cast<long long>(reference.patterns),
          ref_s);

    auto projector = std::make_shared<VirtualProjector>(8, 8, 0);
    Rig rig(projector, Open(), GigeRigOptions());
    RigThenLab m(rig, 8, 8);
    RigReconnectOptions ro;
    ro.open_camera = [this] { return std::shared_ptr<Camera>(Open()); };
    RigReconnector reconnect(rig, ro);
    std::mutex mutex;
    std::vector<std::pair<core::FaultEvent, core::FaultStatus>> events;
    std::vector<double> event_s;
    std::chrono::steady_clock::time_point killed = std::chrono::steady_clock::now();
    core::FaultToleranceOptions fo;
    fo.retry_interval_ms = 500;
    fo.give_up_after_s = 40;
    core::RunCallbacks cb;
    core::DeviceFaultHandling handling;
    handling.options = fo;
    cb.on_fault = [&](core::FaultEvent e, const core::FaultStatus& s) {
      std::lock_guard<std::mutex> lock(mutex);
      events.emplace_back(e, s);
      event_s.push_back(Since(killed));
    };
    handling.reconnect = [&](const core::DeviceFault& f) {
      const double t0 = Since(killed);
      try {
        reconnect(f);
      } catch (...) {
        qInfo("reconnection attempt %.1f .. %.1f s after the kill: not back", t0, Since(killed));
        throw;
      }
      qInfo("reconnection attempt %.1f .. %.1f s after the kill: reopened", t0, Since(killed));
    };
    core::RunOptions run_options;
    run_options.validation.captures = 0;
    core::RunController c(m, run_options, cb, handling);
    c.Start();
    const int64_t kill_at = reference.patterns / 3;
    while (int64_t(m.sequences().size()) < kill_at && c.running())
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    QVERIFY(c.running());
    killed = std::chrono::steady_clock::now();
    fake_.Kill();
    while (!c.paused_by_fault() && c.running() && Since(killed) < 20)
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    const double paused_after_s = Since(killed);
    QVERIFY2(c.paused_by_fault(), "the acquisition did not pause when the camera was killed");
    const core::FaultStatus paused = c.fault();
    const std::string& msg = paused.message;
    qInfo("paused %.1f s after the kill at capture %lld: %s", paused_after_s,
          static_cast<long long>(paused.capture), msg.c_str());
    QCOMPARE(paused.device, "camera '" + fake_.id() + "'");
    QVERIFY2(msg.find("camera '" + fake_.id() + "'") == 0, msg.c_str());
    QVERIFY2(msg.find("stopped responding") != std::string::npos ||
                 msg.find("was disconnected") != std::string::npos,
             msg.c_str());
    QVERIFY2(msg.find("[rig: capture") != std::string::npos, msg.c_str());
    QCOMPARE(paused.kind, core::FaultKind::kDisconnected);
    QVERIFY(paused.capture >= kill_at);
    QVERIFY(paused_after_s < 15);

    // Still waiting while the camera is off; nothing is lost meanwhile.
    std::this_thread::sleep_for(std::chrono::milliseconds(1500));
    QVERIFY(c.paused_by_fault());
    QVERIFY(c.running());
    const size_t taken_before = m.sequences().size();
    QCOMPARE(int64_t(taken_before), paused.capture);

    const auto restarted = std::chrono::steady_clock::now();
    const double restarted_s = Since(killed);
    QVERIFY(fake_.Restart());
    const auto outcome = c.Wait();
    const core::AcquisitionResult& r = outcome->run.result;
    const double finished_s = Since(killed);
    double resumed_s = -1;
    std::string waiting_message;
    {
      std::lock_guard<std::mutex> lock(mutex);
      for (size_t i = 0; i < events.size(); ++i) {
        if (events[i].first == core::FaultEvent::kResumed) resumed_s = event_s[i];
        if (events[i].first == core::FaultEvent::kStillWaiting)
          waiting_message = events[i].second.message;
      }
    }
    qInfo(
        "restarted %.1f s after the kill; resumed %.1f s after the kill (%.1f s after the "
        "restart), "
        "%d reconnection attempts; finished %.1f s after the kill",
        restarted_s, resumed_s, resumed_s - restarted_s, c.fault().attempts, finished_s);
    qInfo("while it was off: %s", waiting_message.c_str());
    (void)restarted;
    QVERIFY(resumed_s > restarted_s);
    QVERIFY(r.complete);
    QCOMPARE(c.fault().recovered, int64_t(1));
    QVERIFY(reconnect.cameras_reopened() >= 1);
    QVERIFY(!waiting_message.empty());
    QVERIFY2(waiting_message.find("camera '" + fake_.id() + "'") != std::string::npos,
             waiting_message.c_str());
    // Nothing lost, nothing taken twice: the same patterns, in the same order, and the same
    // tensor bit for bit.
    QCOMPARE(r.patterns, reference.patterns);
    QCOMPARE(m.sequences(), reference_sequences);
    QCOMPARE(r.tensor->nodes().size(), reference.tensor->nodes().size());
    for (size_t i = 0; i < r.tensor->nodes().size(); ++i)
      QCOMPARE(int(r.tensor->nodes()[i].kind), int(reference.tensor->nodes()[i].kind));
    QVERIFY(r.tensor->factors() == reference.tensor->factors());
    QVERIFY(rig.stats().black_frames_taken >= 2);  // retaken for the reopened camera
  }
};

SP_TEST_MAIN(TestAravisGige)
#include "test_aravis_gige.moc"
