// Device faults during an acquisition: FaultTolerantMeasurement pauses on a DeviceFault,
// reports it, reconnects and retries the same capture, and the acquisition continues with its
// state intact, ending with exactly the tensor of an unfaulted run; cancel and give-up end a
// wait; configuration faults wait for the user's retry; other errors pass through.

#include <atomic>
#include <chrono>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "core/engine/dense_measurement.h"
#include "core/engine/forwarding_measurement.h"
#include "core/io/capture_journal.h"
#include "core/run/run_controller.h"
#include "tests/core/fixtures.h"
#include "tests/test_main.h"

using namespace sp::core;
using namespace std::chrono_literals;

namespace {

DenseTransport Groove16() { return sp::test::LabScene("groove-textured", 16, 16); }
DenseTransport Groove8() { return sp::test::LabScene("groove-textured", 8, 8); }

// The run controller's options for a plain acquisition, without the validation after it.
RunOptions NoValidation() {
  RunOptions o;
  o.validation.captures = 0;
  return o;
}

DenseMeasurementOptions Noisy() {
  DenseMeasurementOptions o;
  o.noise_sigma = 1e-4;
  o.seed = 7;
  return o;
}

// A device that fails capture number `at` (Pattern::sequence) `times` times with `kind`, then
// works; every failure is counted, and the patterns that reached the device are recorded.
class ScriptedFaults : public ForwardingMeasurement {
 public:
  ScriptedFaults(Measurement& inner, int64_t at, int times, FaultKind kind)
      : ForwardingMeasurement(inner), at_(at), times_(times), kind_(kind) {}
  Capture Acquire(const Pattern& pattern) override {
    if (pattern.sequence == at_ && failures_ < times_) {
      ++failures_;
      throw DeviceFault(kind_, "camera 'scripted'",
                        "camera 'scripted' stopped responding (failure " +
                            std::to_string(failures_.load()) + "). Check its cable.");
    }
    sequences.push_back(pattern.sequence);
    return ForwardingMeasurement::Acquire(pattern);
  }
  // Makes every capture from now on fail (times = forever).
  void FailForever() { times_ = 1 << 30; }
  std::atomic<int> failures_{0};
  std::vector<int64_t> sequences;

 private:
  int64_t at_;
  std::atomic<int> times_;
  FaultKind kind_;
};

// Every event the status callback heard, with its status; thread-safe.
struct Events {
  std::mutex mutex;
  std::vector<std::pair<FaultEvent, FaultStatus>> list;
  void Add(FaultEvent e, const FaultStatus& s) {
    std::lock_guard<std::mutex> lock(mutex);
    list.emplace_back(e, s);
  }
  int Count(FaultEvent e) {
    std::lock_guard<std::mutex> lock(mutex);
    int n = 0;
    for (const auto& p : list) n += p.first == e;
    return n;
  }
};

void CompareTensors(const HierarchicalTensor& a, const HierarchicalTensor& b) {
  QCOMPARE(a.nodes().size(), b.nodes().size());
  for (size_t i = 0; i < a.nodes().size(); ++i) {
    QCOMPARE(int(a.nodes()[i].kind), int(b.nodes()[i].kind));
    QCOMPARE(a.nodes()[i].a, b.nodes()[i].a);
    QCOMPARE(a.nodes()[i].b, b.nodes()[i].b);
  }
  QVERIFY(a.factors() == b.factors());  // bit for bit
}

// Waits up to `timeout` for `done`, polling.
template <typename F>
bool WaitFor(F done, std::chrono::milliseconds timeout = 10s) {
  const auto until = std::chrono::steady_clock::now() + timeout;
  while (!done()) {
    if (std::chrono::steady_clock::now() > until) return false;
    std::this_thread::sleep_for(2ms);
  }
  return true;
}

}  // namespace

class TestFaults : public QObject {
  Q_OBJECT
 private slots:
  // A camera that stops responding at capture 5 for three attempts: the acquisition pauses
  // (controller and callback say so, with the message), reconnects, resumes by itself and
  // ends with exactly the unfaulted run's tensor; no capture is lost or taken twice.
  void pausesAndResumesWithTheSameResult() {
    DenseMeasurement clean(Groove16(), Noisy());
    const AcquisitionResult reference = Acquire(clean, AcquisitionOptions{});

    DenseMeasurement device(Groove16(), Noisy());
    ScriptedFaults scripted(device, 5, 3, FaultKind::kDisconnected);
    Events events;
    std::atomic<int> reconnects{0};
    std::atomic<bool> named_the_camera{true};
    FaultToleranceOptions fo;
    fo.retry_interval_ms = 60;
    RunCallbacks cb;
    cb.on_fault = [&](FaultEvent e, const FaultStatus& s) { events.Add(e, s); };
    DeviceFaultHandling handling{fo, [&](const DeviceFault& f) {
                                   if (f.device() != "camera 'scripted'") named_the_camera = false;
                                   ++reconnects;
                                 }};
    RunController c(scripted, NoValidation(), cb, handling);
    QVERIFY(!c.paused_by_fault());
    c.Start();
    QVERIFY(WaitFor([&] { return c.paused_by_fault(); }));
    const FaultStatus paused = c.fault();
    QVERIFY(paused.waiting);
    QCOMPARE(paused.capture, int64_t(5));
    QCOMPARE(paused.device, std::string("camera 'scripted'"));
    QVERIFY2(paused.message.find("camera 'scripted' stopped responding") != std::string::npos,
             paused.message.c_str());
    QVERIFY(c.running());
    const auto outcome = c.Wait();
    const AcquisitionResult& r = outcome->run.result;
    QVERIFY(!c.paused_by_fault());
    QVERIFY(r.complete);
    QCOMPARE(r.patterns, reference.patterns);
    CompareTensors(*r.tensor, *reference.tensor);
    QCOMPARE(scripted.failures_.load(), 3);
    QCOMPARE(reconnects.load(), 3);  // before each new attempt
    QVERIFY(named_the_camera.load());
    QCOMPARE(events.Count(FaultEvent::kPaused), 1);
    QCOMPARE(events.Count(FaultEvent::kStillWaiting), 2);
    QCOMPARE(events.Count(FaultEvent::kResumed), 1);
    QCOMPARE(c.fault().recovered, int64_t(1));
    QCOMPARE(c.fault().attempts, 3);
    // Every capture reached the device exactly once, in order.
    QCOMPARE(int64_t(scripted.sequences.size()), r.patterns);
    for (size_t i = 0; i < scripted.sequences.size(); ++i)
      QCOMPARE(scripted.sequences[i], int64_t(i));
    // Three attempts 60 ms apart.
    QVERIFY(events.list.back().second.waited_s >= 0.15);
  }

  // With the journal above the fault-tolerant layer, the session holds every capture once.
  void journalRecordsEachCaptureOnce() {
    const std::string dir = sp::test::ScratchDir(
        "faults-journal-" + std::to_string(QCoreApplication::applicationPid()));
    QDir(QString::fromStdString(dir)).removeRecursively();
    DenseMeasurement clean(Groove8(), Noisy());
    const AcquisitionResult reference = Acquire(clean, AcquisitionOptions{});
    DenseMeasurement device(Groove8(), Noisy());
    ScriptedFaults scripted(device, 2, 2, FaultKind::kTimeout);
    FaultToleranceOptions fo;
    fo.retry_interval_ms = 10;
    FaultTolerantMeasurement ft(scripted, fo);
    JournalIdentity id{"groove8", "faults", 8, 8, 1, 7};
    JournaledMeasurement j(ft, dir, id);
    const AcquisitionResult r = Acquire(j, AcquisitionOptions{});
    QVERIFY(r.complete);
    QCOMPARE(j.captured(), reference.patterns);
    QCOMPARE(j.frames_on_disk(), reference.patterns);
    QCOMPARE(ft.status().recovered, int64_t(1));
    // Frames are returned as stored (float32); the unfaulted run through a journal matches.
    const std::string dir2 = dir + "-clean";
    QDir(QString::fromStdString(dir2)).removeRecursively();
    DenseMeasurement clean2(Groove8(), Noisy());
    JournaledMeasurement j2(clean2, dir2, id);
    CompareTensors(*r.tensor, *Acquire(j2, AcquisitionOptions{}).tensor);
  }

  // Saturation flags are part of a frame: a session replayed from its journal gives the engine
  // the same flags, so the replayed acquisition ends with the same tensor. Replaying onto a
  // device that clips without flagging shows they came from the journal: that device alone
  // gives another tensor.
  void journalKeepsSaturationFlags() {
    using Clipping = sp::test::ClippingMeasurement;
    const std::string dir = sp::test::ScratchDir(
        "faults-saturation-" + std::to_string(QCoreApplication::applicationPid()));
    QDir(QString::fromStdString(dir)).removeRecursively();
    const DenseTransport t = Groove8();
    const double clip = 0.3 * DenseMeasurement(t, {}).Exact(Image::Ones(t.rays(), 1)).maxCoeff();
    JournalIdentity id{"groove8", "saturation", 8, 8, 1, 7};
    DenseMeasurement device(t, Noisy());
    Clipping flagging(device, clip, true);
    std::shared_ptr<const HierarchicalTensor> first;
    int64_t saturated = 0;
    {
      JournaledMeasurement j(flagging, dir, id);
      const AcquisitionResult r = Acquire(j, AcquisitionOptions{});
      QVERIFY(r.complete && r.saturated > 0);
      first = r.tensor;
      saturated = r.saturated;
    }
    DenseMeasurement device2(t, Noisy());
    Clipping unflagged(device2, clip, false);
    {
      JournaledMeasurement j(unflagged, dir, id);
      const AcquisitionResult r = Acquire(j, AcquisitionOptions{});
      QCOMPARE(j.replayed(), r.patterns);
      QCOMPARE(r.saturated, saturated);
      CompareTensors(*first, *r.tensor);
    }
    DenseMeasurement device3(t, Noisy());
    Clipping unflagged_alone(device3, clip, false);
    const AcquisitionResult alone = Acquire(unflagged_alone, AcquisitionOptions{});
    QCOMPARE(alone.saturated, int64_t(0));
    QVERIFY(alone.tensor->factors() != first->factors());
    QDir(QString::fromStdString(dir)).removeRecursively();
  }

  // Cancel while waiting for a device: the wait ends promptly with AcquisitionCancelled,
  // naming the device, and the status callback hears it.
  void cancelWhilePaused() {
    DenseMeasurement device(Groove16(), {});
    ScriptedFaults scripted(device, 3, 1 << 30, FaultKind::kDisconnected);
    Events events;
    FaultToleranceOptions fo;
    fo.retry_interval_ms = 50;
    fo.give_up_after_s = 10;  // a failing test ends instead of waiting forever
    RunCallbacks cb;
    cb.on_fault = [&](FaultEvent e, const FaultStatus& s) { events.Add(e, s); };
    RunController c(scripted, NoValidation(), cb, DeviceFaultHandling{fo, {}});
    c.Start();
    QVERIFY(WaitFor([&] { return c.paused_by_fault(); }));
    std::this_thread::sleep_for(200ms);
    QVERIFY(c.running());
    const auto t0 = std::chrono::steady_clock::now();
    c.Cancel();
    const auto outcome = c.Wait();
    QVERIFY(std::chrono::steady_clock::now() - t0 < 1s);
    QVERIFY(outcome->cancelled);
    QVERIFY(outcome->error.empty());
    const std::string msg = outcome->cancelled_waiting;
    QVERIFY2(msg.find("cancelled while waiting for camera 'scripted'") != std::string::npos,
             msg.c_str());
    QVERIFY2(msg.find("stopped responding") != std::string::npos, msg.c_str());
    QVERIFY_THROWS_EXCEPTION(AcquisitionCancelled, std::rethrow_exception(outcome->exception));
    QCOMPARE(events.Count(FaultEvent::kCancelled), 1);
    QVERIFY(!c.paused_by_fault());
    QCOMPARE(device.captures(), int64_t(3));  // nothing was captured after the fault
  }

  // A finite wait gives up with the fault's message.
  void givesUpAfterTheTimeout() {
    DenseMeasurement device(Groove16(), {});
    ScriptedFaults scripted(device, 1, 1 << 30, FaultKind::kDisconnected);
    FaultToleranceOptions fo;
    fo.retry_interval_ms = 40;
    fo.give_up_after_s = 0.3;
    Events events;
    FaultCallbacks fc;
    fc.on_status = [&](FaultEvent e, const FaultStatus& s) { events.Add(e, s); };
    FaultTolerantMeasurement ft(scripted, fo, fc);
    const auto t0 = std::chrono::steady_clock::now();
    try {
      Acquire(ft, AcquisitionOptions{});
      QFAIL("the acquisition went on without its camera");
    } catch (const DeviceFault& e) {
      const std::string msg = e.what();
      QVERIFY2(msg.find("gave up after waiting 0.3 s for camera 'scripted'") != std::string::npos,
               msg.c_str());
      QCOMPARE(e.kind(), FaultKind::kDisconnected);
    }
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    QVERIFY(s >= 0.3 && s < 2);
    QCOMPARE(events.Count(FaultEvent::kGaveUp), 1);
    QVERIFY(scripted.failures_.load() >= 4);  // retried meanwhile
  }

  // A configuration fault (wrong pixel format) is not retried by the clock: it waits for the
  // user, whose Resume retries it.
  void configurationFaultWaitsForTheUser() {
    DenseMeasurement clean(Groove16(), {});
    const AcquisitionResult reference = Acquire(clean, AcquisitionOptions{});
    DenseMeasurement device(Groove16(), {});
    ScriptedFaults scripted(device, 4, 1, FaultKind::kConfiguration);
    FaultToleranceOptions fo;
    fo.retry_interval_ms = 10;
    fo.give_up_after_s = 10;
    RunController c(scripted, NoValidation(), {}, DeviceFaultHandling{fo, {}});
    c.Start();
    QVERIFY(WaitFor([&] { return c.paused_by_fault(); }));
    std::this_thread::sleep_for(200ms);  // twenty intervals
    QCOMPARE(scripted.failures_.load(), 1);
    QCOMPARE(c.fault().attempts, 0);
    QCOMPARE(c.fault().kind, FaultKind::kConfiguration);
    c.Resume();  // the user fixed the setting
    const auto outcome = c.Wait();
    const AcquisitionResult& r = outcome->run.result;
    QVERIFY(r.complete);
    CompareTensors(*r.tensor, *reference.tensor);
    QCOMPARE(c.fault().attempts, 1);
  }

  // The reconnection fails twice (the device is not back yet, with a message of its own), then
  // works; the status carries the newest message meanwhile.
  void reconnectFailuresKeepWaiting() {
    DenseMeasurement device(Groove16(), {});
    ScriptedFaults scripted(device, 2, 1, FaultKind::kDisconnected);
    std::atomic<int> calls{0};
    Events events;
    FaultToleranceOptions fo;
    fo.retry_interval_ms = 10;
    FaultCallbacks fc;
    fc.on_status = [&](FaultEvent e, const FaultStatus& s) { events.Add(e, s); };
    fc.reconnect = [&](const DeviceFault&) {
      if (++calls <= 2)
        throw DeviceFault(FaultKind::kDisconnected, "camera 'scripted'",
                          "camera 'scripted' not found; available: virtual");
    };
    FaultTolerantMeasurement ft(scripted, fo, fc);
    const AcquisitionResult r = Acquire(ft, AcquisitionOptions{});
    QVERIFY(r.complete);
    QCOMPARE(calls.load(), 3);
    QCOMPARE(events.Count(FaultEvent::kStillWaiting), 2);
    QCOMPARE(events.list[1].second.message,
             std::string("camera 'scripted' not found; available: virtual"));
    QCOMPARE(events.Count(FaultEvent::kResumed), 1);
  }

  // Errors that are not device faults end the acquisition as before.
  void otherErrorsPassThrough() {
    class Broken : public DenseMeasurement {
     public:
      using DenseMeasurement::DenseMeasurement;
      Capture Acquire(const Pattern& p) override {
        if (captures() == 2) throw MeasurementError("capture 3 has a non-finite value");
        return DenseMeasurement::Acquire(p);
      }
    };
    Broken m(Groove16(), {});
    FaultTolerantMeasurement ft(m, FaultToleranceOptions{});
    QVERIFY_THROWS_EXCEPTION(MeasurementError, Acquire(ft, AcquisitionOptions{}));
    QCOMPARE(ft.status().waiting, false);
  }

  void optionsAreChecked() {
    FaultToleranceOptions o;
    o.retry_interval_ms = 0;
    QVERIFY_THROWS_EXCEPTION(std::invalid_argument, o.Check());
  }
};

SP_TEST_MAIN(TestFaults)
#include "test_faults.moc"
