// The acquisition controller: background run, pause, resume and cancel between patterns.

#include <atomic>
#include <chrono>
#include <thread>

#include "core/engine/acquisition_controller.h"
#include "core/engine/dense_measurement.h"
#include "tests/core/fixtures.h"
#include "tests/test_main.h"

using namespace sp::core;
using namespace std::chrono_literals;

namespace {

DenseTransport Groove16() { return sp::test::LabScene("groove-textured", 16, 16); }

}  // namespace

class TestController : public QObject {
  Q_OBJECT
 private slots:
  void runsToCompletionOnItsThread() {
    DenseMeasurement m(Groove16(), {});
    std::atomic<std::thread::id> engine_thread{};
    AcquisitionCallbacks cb;
    cb.on_level = [&](const LevelStats&) { engine_thread = std::this_thread::get_id(); };
    AcquisitionController c(m, AcquisitionOptions{}, cb);
    c.Start();
    const AcquisitionResult& r = c.Wait();
    QVERIFY(r.complete);
    QVERIFY(engine_thread.load() != std::this_thread::get_id());
    QCOMPARE(r.patterns, m.captures());
  }

  void pauseHoldsAndResumeContinues() {
    DenseMeasurement m(Groove16(), {});
    std::atomic<int64_t> progress{0};
    AcquisitionCallbacks cb;
    cb.on_progress = [&](const AcquisitionProgress& p) { progress = p.patterns_so_far; };
    AcquisitionController c(m, AcquisitionOptions{}, cb);
    c.Pause();
    c.Start();
    std::this_thread::sleep_for(100ms);
    // Level 0 is taken before the first pause point; nothing after it while paused.
    QVERIFY(progress.load() <= 1);
    QVERIFY(c.running());
    c.Resume();
    const AcquisitionResult& r = c.Wait();
    QVERIFY(r.complete);
    QVERIFY(progress.load() == r.patterns);
  }

  void cancelKeepsTheLastCompletedLevel() {
    DenseMeasurement m(Groove16(), {});
    AcquisitionController* self = nullptr;
    AcquisitionCallbacks cb;
    cb.on_level = [&](const LevelStats& l) {
      if (l.level == 2) self->Cancel();
    };
    AcquisitionController c(m, AcquisitionOptions{}, cb);
    self = &c;
    c.Start();
    const AcquisitionResult& r = c.Wait();
    QVERIFY(!r.complete);
    QCOMPARE(int(r.levels.size()), 3);
    QCOMPARE(r.patterns, m.captures());
    r.tensor->Validate();
    // The progressive approximation renders finite, non-zero light.
    const Image img = r.tensor->Render(Image::Ones(r.tensor->rays(), 1));
    QVERIFY(AllFinite(img));
    QVERIFY(img.sum() > 0);
    QVERIFY(r.tensor->counts().unresolved > 0);
  }

  void engineErrorsReachWait() {
    class Broken : public DenseMeasurement {
     public:
      using DenseMeasurement::DenseMeasurement;
      Capture Acquire(const Pattern& p) override {
        if (captures() == 2) throw MeasurementError("camera vanished");
        return DenseMeasurement::Acquire(p);
      }
    };
    Broken m(Groove16(), {});
    AcquisitionController c(m, AcquisitionOptions{});
    c.Start();
    QVERIFY_THROWS_EXCEPTION(MeasurementError, c.Wait());
  }
};

SP_TEST_MAIN(TestController)
#include "test_controller.moc"
