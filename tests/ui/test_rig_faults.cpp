// A run on a rig through the acquisition panel lives through a device fault: the hardware
// layer's virtual camera is unplugged mid-run; the panel shows which device failed, what
// happened and that the run waits for it to come back, while the run is paused by the fault;
// once the camera is found again the run continues by itself and completes with as many
// captures as a run without the fault, each taken once and in order. Resume tries again at
// once; Cancel ends the wait.

#include <QComboBox>
#include <QDoubleSpinBox>
#include <QLabel>
#include <QSignalSpy>
#include <atomic>
#include <memory>
#include <mutex>
#include <stdexcept>
#include <vector>

#include "core/engine/forwarding_measurement.h"
#include "core/lab/scenes.h"
#include "hw/camera/virtual_camera.h"
#include "hw/device_error.h"
#include "hw/projector/virtual_projector.h"
#include "hw/rig/rig.h"
#include "hw/rig/rig_reconnector.h"
#include "tests/ui/ui_test_main.h"
#include "ui/acquisition/acquisition_panel.h"

using namespace sp;
using namespace sp::ui;

namespace {

constexpr int kRays = 8;  // 8 x 8 rays

// The virtual devices of a run, and what the test does to them.
struct Devices {
  std::shared_ptr<const core::SceneTransport> scene;
  std::shared_ptr<hw::VirtualProjector> projector;
  std::shared_ptr<hw::VirtualCamera> camera;
  int64_t unplug_before = -1;     // the camera is unplugged before this capture (-1: never)
  std::atomic<bool> back{false};  // false: an unplugged camera is not found again
  std::atomic<int> reopened{0};
  std::mutex mutex;
  std::vector<int64_t> taken;  // sequence of every capture that succeeded

  std::vector<int64_t> Taken() {
    std::lock_guard<std::mutex> lock(mutex);
    return taken;
  }
};

std::shared_ptr<Devices> MakeDevices(int64_t unplug_before) {
  auto d = std::make_shared<Devices>();
  core::SceneOptions so;
  so.width = kRays;
  so.height = kRays;
  so.channels = 1;
  d->scene = core::MakeScene("groove-textured", so);
  core::CameraModelOptions sensor;
  d->projector = std::make_shared<hw::VirtualProjector>(kRays, kRays, sensor.projector_black_level);
  hw::VirtualCameraOptions vo;
  vo.sensor = sensor;
  vo.seed = 3;
  d->camera = std::make_shared<hw::VirtualCamera>(d->scene, d->projector, vo);
  d->unplug_before = unplug_before;
  return d;
}

// The rig over the devices, owning it and its reconnector; unplugs the camera on cue.
class TestRig : public core::ForwardingMeasurement {
 public:
  TestRig(std::unique_ptr<hw::Rig> rig, std::shared_ptr<Devices> devices)
      : ForwardingMeasurement(*rig), rig_(std::move(rig)), devices_(std::move(devices)) {
    hw::RigReconnectOptions reopen;
    Devices* d = devices_.get();
    reopen.open_camera = [d]() -> std::shared_ptr<hw::Camera> {
      if (!d->back)
        throw hw::DeviceError(core::FaultKind::kDisconnected, "camera 'virtual'",
                              "camera 'virtual' not found; available: none");
      ++d->reopened;
      return std::make_shared<hw::VirtualCamera>(d->scene, d->projector, d->camera->options());
    };
    reconnect_ = std::make_unique<hw::RigReconnector>(*rig_, reopen);
  }
  ~TestRig() override { reconnect_.reset(); }

  core::Capture Acquire(const core::Pattern& pattern) override {
    if (pattern.sequence == devices_->unplug_before && !unplugged_) {
      unplugged_ = true;
      devices_->camera->InjectFault(hw::VirtualCamera::Fault::kDisconnected);
    }
    core::Capture c = ForwardingMeasurement::Acquire(pattern);
    std::lock_guard<std::mutex> lock(devices_->mutex);
    devices_->taken.push_back(pattern.sequence);
    return c;
  }
  hw::RigReconnector& reconnector() { return *reconnect_; }

 private:
  std::unique_ptr<hw::Rig> rig_;
  std::shared_ptr<Devices> devices_;
  std::unique_ptr<hw::RigReconnector> reconnect_;
  bool unplugged_ = false;
};

RigOpener OpenerOf(std::shared_ptr<Devices> d) {
  return [d](const DeviceChoice&, int width, int height) {
    if (width != kRays || height != kRays)
      throw std::runtime_error("the test rig has 8 x 8 rays");
    hw::RigOptions ro;
    ro.pixel_format = "Mono12";
    auto rig = std::make_unique<TestRig>(std::make_unique<hw::Rig>(d->projector, d->camera, ro), d);
    RigMeasurement out;
    hw::RigReconnector* reconnector = &rig->reconnector();
    out.reconnect = [reconnector](const core::DeviceFault& f) { (*reconnector)(f); };
    out.measurement = std::move(rig);
    out.label = "rig: virtual test devices";
    return out;
  };
}

// A panel set to acquire on the devices, symmetric, with a rank-1 test that never accepts
// (RMS threshold 0): every block is subdivided down to level 2, so the number of captures does
// not depend on the noise of the camera (which a reopened camera starts anew).
void SetUp(AcquisitionPanel& panel, std::shared_ptr<Devices> d) {
  SourceSpec s;
  s.scene = "groove-textured";
  s.width = kRays;
  s.height = kRays;
  s.channels = 1;
  panel.setSourceSpec(s);
  panel.setMethod(core::Method::kSymmetric);
  panel.setMaxLevels(2);
  panel.setPace(0);
  for (QComboBox* c : panel.findChildren<QComboBox*>()) {
    const int rms = c->findText(QStringLiteral("RMS threshold (paper)"));
    if (rms >= 0) c->setCurrentIndex(rms);
  }
  for (QDoubleSpinBox* b : panel.findChildren<QDoubleSpinBox*>())
    if (b->decimals() == 6) b->setValue(0);
  QCOMPARE(panel.runOptions().method.hierarchical.test.kind, core::Rank1TestKind::kRms);
  QCOMPARE(panel.runOptions().method.hierarchical.test.rms_threshold, 0.0);
  DeviceChoice devices;
  devices.camera = QStringLiteral("virtual");
  panel.setDevices(devices);
  panel.setRigOpener(OpenerOf(std::move(d)));
}

std::shared_ptr<const sp::core::RunOutcome> Outcome(QSignalSpy& finished) {
  return finished.last().at(0).value<std::shared_ptr<const sp::core::RunOutcome>>();
}

}  // namespace

class TestRigFaults : public QObject {
  Q_OBJECT

 private slots:
  void unpluggedCameraPausesTheRunUntilItIsBack() {
    // Without a fault: the reference count of captures.
    int64_t reference = 0;
    {
      auto d = MakeDevices(-1);
      AcquisitionPanel panel;
      SetUp(panel, d);
      QSignalSpy finished(&panel, &AcquisitionPanel::runFinished);
      panel.startAnyway();  // the test's devices, without the set-up checklist
      QVERIFY2(panel.running(), "the run on the test rig did not start");
      QTRY_COMPARE_WITH_TIMEOUT(finished.count(), 1, 20000);
      const auto o = Outcome(finished);
      QVERIFY2(o->error.empty(), o->error.c_str());
      QVERIFY(!o->cancelled);
      QCOMPARE(int(o->run.result.levels.size()), 3);  // levels 0, 1 and 2
      reference = o->run.result.patterns;
      // The devices took the acquisition's captures, then the validation's.
      QCOMPARE(o->validation.captures, int64_t(panel.runOptions().validation.captures));
      QVERIFY(o->validation.captures > 0);
      QCOMPARE(int64_t(d->Taken().size()),
               reference + o->validation.captures + o->validation.noise_check_captures);
      QVERIFY2(reference > 12, "the run is too short to be unplugged at capture 10");
    }

    auto d = MakeDevices(9);
    AcquisitionPanel panel;
    SetUp(panel, d);
    QSignalSpy finished(&panel, &AcquisitionPanel::runFinished);
    QSignalSpy faults(panel.session(), &AcquisitionSession::deviceFault);
    panel.startAnyway();  // the test's devices, without the set-up checklist
    QTRY_VERIFY_WITH_TIMEOUT(panel.session()->pausedByFault(), 10000);
    QVERIFY(panel.running());
    auto* label = panel.findChild<QLabel*>(QStringLiteral("faultLabel"));
    QVERIFY(label != nullptr);
    QVERIFY(!label->isHidden());
    const QString message = panel.faultMessage();
    QVERIFY2(message.contains(QStringLiteral("Paused at capture 10: camera 'virtual' was disconnected")),
             qPrintable(message));
    QVERIFY2(message.contains(QStringLiteral("Waiting for the camera 'virtual' to come back")),
             qPrintable(message));
    QCOMPARE(panel.session()->fault().capture, int64_t(9));

    // While the camera is not found, the run waits and tries again; nothing is captured.
    QTRY_VERIFY_WITH_TIMEOUT(panel.session()->fault().attempts >= 1, 5000);
    QVERIFY(panel.session()->pausedByFault());
    QVERIFY2(panel.faultMessage().contains(QStringLiteral("camera 'virtual' not found")),
             qPrintable(panel.faultMessage()));
    QCOMPARE(d->Taken().size(), size_t(9));
    QCOMPARE(finished.count(), 0);

    // Back: the run continues by itself and completes with every capture taken once.
    d->back = true;
    QTRY_COMPARE_WITH_TIMEOUT(finished.count(), 1, 15000);
    const auto o = Outcome(finished);
    QVERIFY2(o->error.empty(), o->error.c_str());
    QVERIFY(!o->cancelled);
    QCOMPARE(int(o->run.result.levels.size()), 3);
    QCOMPARE(o->run.result.patterns, reference);
    // Every capture once, in order: the acquisition's, then the validation's numbered on.
    const std::vector<int64_t> taken = d->Taken();
    QVERIFY2(o->validation_error.empty(), o->validation_error.c_str());
    QCOMPARE(int64_t(taken.size()),
             reference + o->validation.captures + o->validation.noise_check_captures);
    for (size_t i = 0; i < taken.size(); ++i) QCOMPARE(taken[i], int64_t(i));
    QCOMPARE(d->reopened.load(), 1);
    QVERIFY(!panel.session()->pausedByFault());
    QVERIFY(panel.faultMessage().isEmpty());
    QVERIFY(label->isHidden());
    QVERIFY(faults.count() >= 3);  // paused, still waiting, resumed
    QCOMPARE(faults.first().at(0).value<core::FaultEvent>(), core::FaultEvent::kPaused);
    QCOMPARE(faults.last().at(0).value<core::FaultEvent>(), core::FaultEvent::kResumed);
  }

  void resumeTriesAgainAtOnce() {
    auto d = MakeDevices(9);
    AcquisitionPanel panel;
    SetUp(panel, d);
    QSignalSpy finished(&panel, &AcquisitionPanel::runFinished);
    panel.startAnyway();  // the test's devices, without the set-up checklist
    QTRY_VERIFY_WITH_TIMEOUT(panel.session()->pausedByFault(), 10000);
    d->back = true;
    panel.togglePause();  // the user's Resume: no wait for the next retry interval
    QTRY_VERIFY_WITH_TIMEOUT(!panel.session()->pausedByFault(), 5000);
    const core::FaultStatus s = panel.session()->fault();
    QVERIFY2(s.waited_s < 0.9, qPrintable(QString::number(s.waited_s)));  // interval: 1 s
    QTRY_COMPARE_WITH_TIMEOUT(finished.count(), 1, 15000);
    const auto o = Outcome(finished);
    QVERIFY2(o->error.empty(), o->error.c_str());
    QVERIFY(!o->cancelled);
    QCOMPARE(d->reopened.load(), 1);
  }

  void cancelEndsTheWait() {
    auto d = MakeDevices(9);
    AcquisitionPanel panel;
    SetUp(panel, d);
    QSignalSpy finished(&panel, &AcquisitionPanel::runFinished);
    panel.startAnyway();  // the test's devices, without the set-up checklist
    QTRY_VERIFY_WITH_TIMEOUT(panel.session()->pausedByFault(), 10000);
    panel.cancel();
    QTRY_COMPARE_WITH_TIMEOUT(finished.count(), 1, 5000);
    const auto o = Outcome(finished);
    QVERIFY(o->cancelled);
    QVERIFY2(o->error.empty(), o->error.c_str());
    QVERIFY2(o->cancelled_waiting.find("camera 'virtual'") != std::string::npos,
             o->cancelled_waiting.c_str());
    QVERIFY(!panel.running());
    QVERIFY(!panel.session()->pausedByFault());
    QVERIFY(panel.faultMessage().isEmpty());
    QCOMPARE(d->Taken().size(), size_t(9));
  }
};

SP_UI_TEST_MAIN(TestRigFaults)
#include "test_rig_faults.moc"
