// The rig on the virtual lab's devices (VirtualProjector + VirtualCamera): its HDR captures
// match the scene's exact T p within their variance estimate (mono, RGB and Bayer sensors),
// exposure planning leaves out what a pattern does not need, the floodlit renormalisation
// makes captures sum to the floodlit image, and device faults (camera unplugged, frame timeout,
// wrong pixel format, projector gone) become clear MeasurementErrors after which a reopened
// device continues; under FaultTolerantMeasurement each of them pauses a whole acquisition,
// which continues by itself once the device is back (or, for a wrong pixel format, once the
// user resumes), with no capture lost or taken twice.

#include <atomic>
#include <chrono>
#include <cmath>
#include <functional>
#include <memory>
#include <mutex>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "core/engine/forwarding_measurement.h"
#include "core/sensor/camera_model.h"
#include "core/lab/scenes.h"
#include "core/run/run_controller.h"
#include "hw/camera/demosaic.h"
#include "hw/camera/virtual_camera.h"
#include "hw/projector/virtual_projector.h"
#include "hw/rig/rig.h"
#include "hw/rig/rig_reconnector.h"
#include "tests/test_main.h"

using namespace sp;
using namespace sp::hw;

namespace {

struct Lab {
  std::shared_ptr<const core::SceneTransport> scene;
  std::shared_ptr<VirtualProjector> projector;
  std::shared_ptr<VirtualCamera> camera;
  std::unique_ptr<Rig> rig;
};

// A rig on scene `name` at w x h rays with the virtual lab's default camera model (its
// sensitivity times `sensitivity`).
Lab MakeLab(const std::string& name, int w, int h, int channels, bool bayer, uint64_t seed = 3,
            RigOptions ro = RigOptions(), double sensitivity = 1) {
  core::SceneOptions so;
  so.width = w;
  so.height = h;
  so.channels = channels;
  Lab lab;
  lab.scene = core::MakeScene(name, so);
  core::CameraModelOptions sensor;
  sensor.bayer = bayer;
  sensor.sensitivity_e_per_unit_us *= sensitivity;
  lab.projector = std::make_shared<VirtualProjector>(w, h, sensor.projector_black_level);
  VirtualCameraOptions vo;
  vo.sensor = sensor;
  vo.seed = seed;
  lab.camera = std::make_shared<VirtualCamera>(lab.scene, lab.projector, vo);
  ro.camera = sensor;
  lab.rig = std::make_unique<Rig>(lab.projector, lab.camera, ro);
  return lab;
}

// What an ideal, noise-free camera of this kind records: T p, and for a Bayer sensor its
// mosaic demosaiced (the demosaic's smearing is not noise).
core::Image Reference(const Lab& lab, const core::Image& p, bool bayer) {
  core::Image exact = lab.scene->Apply(p);
  if (!bayer || exact.cols() != 3) return exact;
  const int w = lab.scene->width(), h = lab.scene->height();
  core::Image rgb;
  DemosaicImage(core::BayerMosaic(exact, w, h), nullptr, w, h, Cfa::kRGGB, &rgb, nullptr);
  return rgb;
}

struct ZStats {
  double mean = 0;
  double mean_square = 0;
  int64_t n = 0;
};

ZStats Z(const core::Capture& c, const core::Image& exact) {
  ZStats s;
  for (Eigen::Index col = 0; col < c.value.cols(); ++col)
    for (Eigen::Index r = 0; r < c.value.rows(); ++r) {
      const double z = (c.value(r, col) - exact(r, col)) / std::sqrt(c.variance(r, col));
      s.mean += z;
      s.mean_square += z * z;
      ++s.n;
    }
  s.mean /= double(s.n);
  s.mean_square /= double(s.n);
  return s;
}

// Blocks of size x size every `step` pixels, from (start, start) to `margin` short of the edge.
core::Pattern Sparse(int w, int h, int step, int size, int start = 1, int margin = 0) {
  std::vector<core::Block> blocks;
  for (int y = start; y + size + margin <= h; y += step)
    for (int x = start; x + size + margin <= w; x += step) blocks.push_back({x, y, size, size});
  return core::Pattern::Blocks(blocks);
}

// Runs `fault` once on the engine's thread just before capture `at` (Pattern::sequence), and
// records the sequence of every capture that succeeded.
class FaultAt : public core::ForwardingMeasurement {
 public:
  FaultAt(core::Measurement& inner, int64_t at, std::function<void()> fault)
      : ForwardingMeasurement(inner), at_(at), fault_(std::move(fault)) {}
  core::Capture Acquire(const core::Pattern& pattern) override {
    if (pattern.sequence == at_ && fault_) {
      fault_();
      fault_ = nullptr;
    }
    core::Capture c = ForwardingMeasurement::Acquire(pattern);
    std::lock_guard<std::mutex> lock(mutex_);
    taken_.push_back(pattern.sequence);
    return c;
  }
  std::vector<int64_t> taken() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return taken_;
  }

 private:
  int64_t at_;
  std::function<void()> fault_;
  mutable std::mutex mutex_;
  std::vector<int64_t> taken_;
};

template <typename F>
bool WaitUntil(F done, double seconds = 20) {
  const auto until = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  while (!done()) {
    if (std::chrono::steady_clock::now() > until) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  return true;
}

}  // namespace

class TestVirtualRig : public QObject {
  Q_OBJECT

 private slots:
  // Captures against the exact transport, in units of their own noise: z = (value - T p) /
  // sqrt(variance) has mean ~0 and mean square ~1 when the estimate and its variance are right.
  void hdrMatchesExactTransport_data() {
    QTest::addColumn<QString>("scene");
    QTest::addColumn<int>("channels");
    QTest::addColumn<bool>("bayer");
    QTest::addColumn<QString>("pattern");
    for (const char* pattern : {"flood", "blocks", "pixels"}) {
      QTest::newRow(qPrintable(QString("mono ") + pattern))
          << "groove-textured" << 1 << false << pattern;
      QTest::newRow(qPrintable(QString("rgb ") + pattern))
          << "groove-textured" << 3 << false << pattern;
      QTest::newRow(qPrintable(QString("bayer ") + pattern))
          << "groove-textured" << 3 << true << pattern;
    }
  }
  void hdrMatchesExactTransport() {
    QFETCH(QString, scene);
    QFETCH(int, channels);
    QFETCH(bool, bayer);
    QFETCH(QString, pattern);
    const int w = 32, h = 32;
    Lab lab = MakeLab(scene.toStdString(), w, h, channels, bayer);
    core::Pattern p = pattern == "flood"    ? core::Pattern::Full(core::Image::Ones(w * h, 1))
                      : pattern == "blocks" ? Sparse(w, h, 8, 4)
                                            : Sparse(w, h, 5, 1);
    const core::Image raster = p.Rasterize(w, h);
    double z_mean = 0, z_square = 0;
    int64_t n = 0;
    for (int k = 0; k < 4; ++k) {  // four captures: 4 x 1024 x channels values
      const core::Capture c = lab.rig->Acquire(p);
      QCOMPARE(c.value.rows(), int64_t(w * h));
      QCOMPARE(int(c.value.cols()), channels);
      QVERIFY((c.variance.array() > 0).all());
      const ZStats z = Z(c, Reference(lab, raster, bayer));
      z_mean += z.mean * double(z.n);
      z_square += z.mean_square * double(z.n);
      n += z.n;
    }
    z_mean /= double(n);
    z_square /= double(n);
    qInfo("%s: z mean %.3f, mean square %.3f over %lld values", QTest::currentDataTag(), z_mean,
          z_square, static_cast<long long>(n));
    // Standard errors: 1/sqrt(n) for the mean, sqrt(2/n) for the mean square (~0.016, 0.022 at
    // n = 4096); the merge's variance is an estimate (pilot-based weights), hence the margin.
    QVERIFY2(std::abs(z_mean) < 0.1, qPrintable(QString("z mean %1").arg(z_mean)));
    QVERIFY2(z_square > 0.75 && z_square < 1.3,
             qPrintable(QString("z mean square %1").arg(z_square)));
    QCOMPARE(lab.rig->stats().captures, int64_t(4));
    QCOMPARE(lab.rig->stats().black_frames_taken, int64_t(1));
  }

  // A camera 30000x too sensitive, half the rays lit: values read from camera pixels saturated
  // at every exposure are flagged for the engine (through the demosaic and the map to rays),
  // and no value that is not flagged is off the scene.
  void saturatedRaysAreFlagged_data() {
    QTest::addColumn<int>("channels");
    QTest::addColumn<bool>("bayer");
    QTest::newRow("mono") << 1 << false;
    QTest::newRow("bayer") << 3 << true;
  }
  void saturatedRaysAreFlagged() {
    QFETCH(int, channels);
    QFETCH(bool, bayer);
    const int w = 16, h = 16;
    Lab lab = MakeLab("groove-textured", w, h, channels, bayer, 3, RigOptions(), 30000);
    const core::Pattern p = core::Pattern::Blocks({{0, 0, w / 2, h}});
    const core::Capture c = lab.rig->Acquire(p);
    QCOMPARE(c.saturated.rows(), c.value.rows());
    QCOMPARE(c.saturated.cols(), c.value.cols());
    const core::Image exact = Reference(lab, p.Rasterize(w, h), bayer);
    const int64_t flagged = (c.saturated != 0).count();
    int64_t off = 0;
    for (Eigen::Index col = 0; col < c.value.cols(); ++col)
      for (Eigen::Index r = 0; r < c.value.rows(); ++r)
        if (c.saturated(r, col) == 0 &&
            std::abs(c.value(r, col) - exact(r, col)) > 5 * std::sqrt(c.variance(r, col)) + 0.05 * exact(r, col))
          ++off;
    qInfo("%s: %lld of %lld values flagged, %lld unflagged values off", QTest::currentDataTag(),
          static_cast<long long>(flagged), static_cast<long long>(c.value.size()), static_cast<long long>(off));
    QVERIFY(flagged > 0 && flagged < c.value.size());
    QCOMPARE(off, int64_t(0));
    QVERIFY(lab.rig->stats().saturated_values > 0);
  }

  // A rig whose noise model is 100x off in gain (the sensitivity scaled with it, so radiance
  // keeps its units): its variances are wrong by about that much, until the noise is measured
  // from 4 repeats of each capture; then the captures are right within their variance again, and
  // the stats say how far off the model was.
  void noiseFromRepeats_data() {
    QTest::addColumn<QString>("pattern");
    QTest::addColumn<bool>("bayer");
    QTest::newRow("flood") << "flood" << false;
    QTest::newRow("pixels") << "pixels" << false;
    QTest::newRow("bayer pixels") << "pixels" << true;
  }
  void noiseFromRepeats() {
    QFETCH(QString, pattern);
    QFETCH(bool, bayer);
    const int w = 32, h = 32;
    Lab lab = MakeLab("groove-textured", w, h, bayer ? 3 : 1, bayer);
    const core::Pattern p = pattern == "flood" ? core::Pattern::Full(core::Image::Ones(w * h, 1))
                                               : Sparse(w, h, 5, 1);
    const core::Image exact = Reference(lab, p.Rasterize(w, h), bayer);
    RigOptions ro;
    ro.camera = lab.rig->options().camera;
    ro.camera.gain_e_per_dn *= 100;
    ro.camera.sensitivity_e_per_unit_us *= 100;
    auto z_square = [&](Rig& rig) {
      double sum = 0;
      int64_t n = 0;
      for (int k = 0; k < 3; ++k) {
        const ZStats z = Z(rig.Acquire(p), exact);
        sum += z.mean_square * double(z.n);
        n += z.n;
      }
      return sum / double(n);
    };
    Rig modelled(lab.projector, lab.camera, ro);
    const double wrong = z_square(modelled);
    ro.noise_repeats = 4;
    Rig measured(lab.projector, lab.camera, ro);
    const double right = z_square(measured);
    const RigStats& s = measured.stats();
    const double ratio = s.repeat_measured_variance / s.repeat_model_variance;
    qInfo("%s: z mean square %.3g with the wrong model, %.3f from repeats; measured / model "
          "variance %.3g", QTest::currentDataTag(), wrong, right, ratio);
    QVERIFY2(wrong > 10, qPrintable(QString("the wrong model passed: %1").arg(wrong)));
    QVERIFY2(right > 0.75 && right < 1.35, qPrintable(QString("z mean square %1").arg(right)));
    QVERIFY2(ratio > 20, qPrintable(QString("ratio %1").arg(ratio)));
    // Four HDR images per capture and per black frame image.
    QCOMPARE(s.captures, int64_t(3));
    QVERIFY(s.exposures_taken >= 4 * 3 * 2);
  }

  // With the engine's prediction, a dim pattern skips the short exposures it does not need,
  // and the capture is as accurate; simulated time follows the exposures taken.
  void predictionLeavesOutExposures() {
    const int w = 32, h = 32;
    Lab lab = MakeLab("groove-textured", w, h, 1, false);
    core::Pattern full = Sparse(w, h, 5, 1);
    const core::Capture a = lab.rig->Acquire(full);  // black frame + full bracket
    const int64_t skipped_before = lab.rig->exposures_skipped();
    QCOMPARE(skipped_before, int64_t(0));
    core::Pattern planned = full;
    planned.predicted = lab.scene->Apply(full.Rasterize(w, h));
    const core::Capture b = lab.rig->Acquire(planned);
    QVERIFY2(lab.rig->exposures_skipped() > 0, "the prediction saved no exposure");
    QVERIFY(b.simulated_s < a.simulated_s);
    const ZStats z = Z(b, lab.scene->Apply(full.Rasterize(w, h)));
    QVERIFY2(z.mean_square < 1.4, qPrintable(QString("z mean square %1").arg(z.mean_square)));
    // The first capture carries the black-level frames' simulated time.
    const core::CameraModelOptions o;
    QVERIFY(a.simulated_s > o.black_frame_captures * o.FullBracketSeconds());
  }

  // Paper 5.3: single lit pixels on a Bayer sensor come out with the wrong energy per channel
  // (the demosaic spreads one sample's colour); renormalised, each capture sums to the
  // floodlit image under the pattern, which by reciprocity is what T p sums to.
  void floodlitRenormalisation() {
    const int w = 32, h = 32;
    // Lit pixels at odd (x, y): all on blue sites of the RGGB mosaic. Away from the border,
    // where the floodlit image falls off and its own demosaic is off by several percent.
    const core::Pattern p = Sparse(w, h, 4, 1, 5, 4);
    double err[2] = {0, 0};
    for (int on = 0; on < 2; ++on) {
      RigOptions ro;
      ro.renormalise_to_floodlit = on == 1;
      Lab lab = MakeLab("white", w, h, 3, true, 5, ro);
      const core::Capture c = lab.rig->Acquire(p);
      const core::Image exact = lab.scene->Apply(p.Rasterize(w, h));
      for (int ch = 0; ch < 3; ++ch) {
        const double measured = c.value.col(ch).sum(), truth = exact.col(ch).sum();
        err[on] = std::max(err[on], std::abs(measured / truth - 1));
        if (on) {
          const double target = lab.rig->floodlit().col(ch).dot(p.Rasterize(w, h).col(0));
          QVERIFY(std::abs(measured / target - 1) < 1e-9);
        }
      }
      if (on) {
        QCOMPARE(lab.rig->stats().renormalised, int64_t(3));
        QVERIFY(lab.rig->floodlit().size() > 0);
      }
    }
    qInfo("channel sums off by up to %.1f%% as measured, %.2f%% renormalised", 100 * err[0],
          100 * err[1]);
    QVERIFY2(err[0] > 0.2, "the Bayer capture of single pixels should be visibly off");
    QVERIFY2(err[1] < 0.03, qPrintable(QString("renormalised sums off by %1").arg(err[1])));
  }

  void cameraUnpluggedThenReplaced() {
    const int w = 16, h = 16;
    Lab lab = MakeLab("plane", w, h, 1, false);
    lab.rig->Acquire(Sparse(w, h, 4, 2));
    lab.camera->InjectFault(VirtualCamera::Fault::kDisconnected);
    try {
      lab.rig->Acquire(Sparse(w, h, 4, 2));
      QFAIL("a capture from an unplugged camera");
    } catch (const core::MeasurementError& e) {
      const std::string msg = e.what();
      QVERIFY2(msg.rfind("camera 'virtual' was disconnected. Check its cable and power, reopen "
                         "it and hand the new camera to the rig.",
                         0) == 0,
               msg.c_str());
      QVERIFY2(msg.find("[rig: capture 1, ") != std::string::npos, msg.c_str());
    }
    QCOMPARE(lab.rig->stats().captures, int64_t(1));
    VirtualCameraOptions vo = lab.camera->options();
    auto replacement = std::make_shared<VirtualCamera>(lab.scene, lab.projector, vo);
    lab.rig->SetCamera(replacement);
    const core::Capture c = lab.rig->Acquire(Sparse(w, h, 4, 2));
    QCOMPARE(c.value.rows(), int64_t(w * h));
    QCOMPARE(lab.rig->stats().captures, int64_t(2));
    QCOMPARE(lab.rig->stats().black_frames_taken, int64_t(2));
  }

  void frameTimeout() {
    Lab lab = MakeLab("plane", 16, 16, 1, false);
    lab.camera->InjectFault(VirtualCamera::Fault::kTimeout);
    try {
      lab.rig->Acquire(Sparse(16, 16, 4, 2));
      QFAIL("a capture without frames");
    } catch (const core::MeasurementError& e) {
      QVERIFY2(std::string(e.what()).find("delivered no frame within 3000 ms") != std::string::npos,
               e.what());
    }
    lab.camera->InjectFault(VirtualCamera::Fault::kNone);
    QCOMPARE(lab.rig->Acquire(Sparse(16, 16, 4, 2)).value.rows(), int64_t(256));
  }

  void wrongPixelFormat() {
    RigOptions ro;
    ro.pixel_format = "Mono12";
    Lab lab = MakeLab("plane", 16, 16, 1, false, 3, ro);
    QCOMPARE(lab.camera->pixel_format(), PixelFormat::kMono12);
    lab.rig->Acquire(Sparse(16, 16, 4, 2));
    lab.camera->set_pixel_format(PixelFormat::kMono16);  // someone changed it behind the rig
    try {
      lab.rig->Acquire(Sparse(16, 16, 4, 2));
      QFAIL("Mono16 frames accepted by a 12-bit noise model");
    } catch (const core::MeasurementError& e) {
      QVERIFY2(std::string(e.what()).rfind("camera 'virtual' delivered a Mono16 frame, but the rig "
                                           "is set up for Mono12",
                                           0) == 0,
               e.what());
    }
    // A rig whose noise model does not fit the format is refused up front.
    RigOptions bad;
    bad.camera.bits = 12;
    bad.pixel_format = "Mono16";
    QVERIFY_THROWS_EXCEPTION(std::invalid_argument, Rig(lab.projector, lab.camera, bad));
  }

  void projectorGoneThenBack() {
    Lab lab = MakeLab("plane", 16, 16, 1, false);
    lab.rig->Acquire(Sparse(16, 16, 4, 2));
    lab.projector->SetConnected(false);
    try {
      lab.rig->Acquire(Sparse(16, 16, 4, 2));
      QFAIL("a capture without a projector");
    } catch (const core::MeasurementError& e) {
      QVERIFY2(std::string(e.what()).rfind("projector 'virtual' is disconnected", 0) == 0,
               e.what());
    }
    lab.projector->SetConnected(true);
    lab.rig->SetProjector(lab.projector);
    QCOMPARE(lab.rig->Acquire(Sparse(16, 16, 4, 2)).value.rows(), int64_t(256));
  }

  void refusedSetUps() {
    Lab lab = MakeLab("plane", 16, 16, 1, false);
    RigOptions far;
    far.camera.base_exposure_us = 5e6;  // the bracket's longest exposure leaves 1e7 us
    QVERIFY_THROWS_EXCEPTION(std::invalid_argument, Rig(lab.projector, lab.camera, far));
    PixelMap big = PixelMap::Identity(32, 32);
    QVERIFY_THROWS_EXCEPTION(std::invalid_argument,
                             Rig(lab.projector, lab.camera, RigOptions(), big));
    QVERIFY_THROWS_EXCEPTION(std::invalid_argument,
                             lab.rig->Acquire(core::Pattern::Blocks({{10, 10, 8, 8}})));
    RigOptions bad;
    bad.frame_timeout_ms = 0;
    QVERIFY_THROWS_EXCEPTION(std::invalid_argument, bad.Check());
  }

  // The virtual camera on its own: brighter with exposure and gain, and its live stream.
  void virtualCameraBasics() {
    core::SceneOptions so;
    so.width = 16;
    so.height = 16;
    so.channels = 1;
    std::shared_ptr<const core::SceneTransport> scene = core::MakeScene("plane", so);
    auto projector = std::make_shared<VirtualProjector>(16, 16);
    VirtualCamera cam(scene, projector, {});
    projector->ShowWhite();
    auto mean = [](const Frame& f) {
      double s = 0;
      for (float v : f.pixels) s += double(v);
      return s / double(f.pixels.size());
    };
    cam.set_exposure_us(2000);
    const double m1 = mean(cam.Snap(100));
    cam.set_exposure_us(8000);
    const double m2 = mean(cam.Snap(100));
    cam.set_gain(2);
    const double m3 = mean(cam.Snap(100));
    QVERIFY(m2 > 3 * m1 - 0.05 && m3 > 1.8 * m2 - 0.05);
    std::atomic<int> frames{0};
    cam.StartStream([&](std::shared_ptr<const Frame>) { ++frames; });
    QThread::msleep(300);
    cam.StopStream();
    QVERIFY(frames > 3);
  }

  // Each fault pauses a whole acquisition with its message; while the device is away the
  // acquisition waits (and retries); once it is back the acquisition continues by itself (a
  // wrong pixel format: once the user resumes, after which the rig sets the format again), and
  // it completes with every capture taken exactly once, in order.
  void acquisitionPausesAndResumes_data() {
    QTest::addColumn<QString>("fault");
    QTest::addColumn<QString>("message");
    QTest::addColumn<int>("kind");
    QTest::newRow("camera unplugged")
        << "camera"
        << "camera 'virtual' was disconnected. Check its cable and power"
        << int(core::FaultKind::kDisconnected);
    QTest::newRow("frame timeout")
        << "timeout"
        << "camera 'virtual' delivered no frame within 3000 ms" << int(core::FaultKind::kTimeout);
    QTest::newRow("projector screen gone")
        << "projector"
        << "projector 'virtual' is disconnected" << int(core::FaultKind::kDisconnected);
    QTest::newRow("wrong pixel format")
        << "format"
        << "camera 'virtual' delivered a Mono16 frame, but the rig is set up for Mono12 (its noise "
           "model is for 12-bit data). Set the camera back to Mono12"
        << int(core::FaultKind::kConfiguration);
  }

  void acquisitionPausesAndResumes() {
    QFETCH(QString, fault);
    QFETCH(QString, message);
    QFETCH(int, kind);
    RigOptions ro;
    ro.pixel_format = "Mono12";
    Lab lab = MakeLab("groove-textured", 8, 8, 1, false, 3, ro);
    std::atomic<bool> back{false};
    FaultAt faulty(*lab.rig, 9, [&] {
      if (fault == "camera") lab.camera->InjectFault(VirtualCamera::Fault::kDisconnected);
      if (fault == "timeout") lab.camera->InjectFault(VirtualCamera::Fault::kTimeout);
      if (fault == "projector") lab.projector->SetConnected(false);
      if (fault == "format") lab.camera->set_pixel_format(PixelFormat::kMono16);
    });
    RigReconnectOptions reopen;
    int opened = 0;
    reopen.open_camera = [&]() -> std::shared_ptr<Camera> {
      if (!back)
        throw DeviceError(core::FaultKind::kDisconnected, "camera 'virtual'",
                          "camera 'virtual' not found; available: none");
      ++opened;
      auto replacement =
          std::make_shared<VirtualCamera>(lab.scene, lab.projector, lab.camera->options());
      return replacement;
    };
    reopen.open_projector = [&]() -> std::shared_ptr<Projector> {
      if (!back)
        throw DeviceError(core::FaultKind::kDisconnected, "screen '1'",
                          "screen '1' not found; screens: 0: 'eDP-1'");
      ++opened;
      lab.projector->SetConnected(true);
      return lab.projector;
    };
    RigReconnector reconnect(*lab.rig, reopen);
    core::FaultToleranceOptions fo;
    fo.retry_interval_ms = 20;
    fo.give_up_after_s = 15;  // a failing test ends instead of waiting forever
    std::atomic<int> paused_events{0}, resumed_events{0};
    core::RunCallbacks cb;
    core::DeviceFaultHandling handling;
    handling.options = fo;
    cb.on_fault = [&](core::FaultEvent e, const core::FaultStatus&) {
      if (e == core::FaultEvent::kPaused) ++paused_events;
      if (e == core::FaultEvent::kResumed) ++resumed_events;
    };
    handling.reconnect = [&](const core::DeviceFault& f) { reconnect(f); };
    core::RunOptions run_options;
    run_options.validation.captures = 0;
    core::RunController c(faulty, run_options, cb, handling);
    c.Start();
    QVERIFY(WaitUntil([&] { return c.paused_by_fault() || !c.running(); }));
    QVERIFY(c.paused_by_fault());
    const core::FaultStatus s = c.fault();
    QVERIFY2(s.message.rfind(message.toStdString(), 0) == 0, s.message.c_str());
    QVERIFY2(s.message.find("[rig: capture 9, ") != std::string::npos, s.message.c_str());
    QCOMPARE(int(s.kind), kind);
    QCOMPARE(s.capture, int64_t(9));
    std::this_thread::sleep_for(std::chrono::milliseconds(200));  // ten retry intervals
    QVERIFY(c.paused_by_fault());
    QVERIFY(c.running());
    QCOMPARE(faulty.taken().size(), size_t(9));
    if (fault == "format") {
      QCOMPARE(c.fault().attempts, 0);  // waits for the user
      c.Resume();                       // the rig sets Mono12 again
    } else if (fault == "timeout") {
      QVERIFY(c.fault().attempts >= 3);  // retried meanwhile
      lab.camera->InjectFault(VirtualCamera::Fault::kNone);
    } else {
      QVERIFY(c.fault().attempts >= 3);
      QVERIFY2(c.fault().message.find("not found") != std::string::npos, c.fault().message.c_str());
      back = true;
    }
    const auto outcome = c.Wait();
    const core::AcquisitionResult& r = outcome->run.result;
    QVERIFY(r.complete);
    QVERIFY(!c.paused_by_fault());
    QCOMPARE(paused_events.load(), 1);
    QCOMPARE(resumed_events.load(), 1);
    const std::vector<int64_t> taken = faulty.taken();
    QCOMPARE(int64_t(taken.size()), r.patterns);
    for (size_t i = 0; i < taken.size(); ++i) QCOMPARE(taken[i], int64_t(i));
    QCOMPARE(opened, (fault == "camera" || fault == "projector") ? 1 : 0);
    if (fault == "format") QCOMPARE(lab.camera->pixel_format(), PixelFormat::kMono12);
  }
};

SP_TEST_MAIN(TestVirtualRig)
#include "test_virtual_rig.moc"
