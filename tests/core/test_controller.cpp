// The run controller: every method on its own thread, pause, resume and cancel between
// patterns, the tensor of each level, and the engine's errors in the outcome.

#include <QTemporaryDir>
#include <atomic>
#include <chrono>
#include <mutex>
#include <thread>
#include <vector>

#include "core/engine/dense_measurement.h"
#include "core/run/run_controller.h"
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
    std::atomic<int> finished{0};
    RunCallbacks cb;
    cb.on_level = [&](const LevelStats&) { engine_thread = std::this_thread::get_id(); };
    cb.on_finished = [&](std::shared_ptr<const RunOutcome>) { ++finished; };
    RunController c(m, RunOptions{}, cb);
    c.Start();
    const auto outcome = c.Wait();
    QVERIFY(outcome != nullptr);
    QVERIFY2(outcome->error.empty(), outcome->error.c_str());
    QVERIFY(!outcome->exception);
    const AcquisitionResult& r = outcome->run.result;
    QVERIFY(r.complete);
    QVERIFY(engine_thread.load() != std::this_thread::get_id());
    // Then the validation, on the same measurement: 32 captures the acquisition never used,
    // and the capture of its noise check.
    QCOMPARE(outcome->validation.captures, int64_t(32));
    QCOMPARE(r.patterns + outcome->validation.captures + outcome->validation.noise_check_captures,
             m.captures());
    QCOMPARE(finished.load(), 1);
    QVERIFY(!c.running());
  }

  void tensorOfEveryLevelOnTheRunsThread() {
    // One tensor per level, after its on_level, on the run's own thread (no second engine
    // thread): the last is the outcome's, and the earlier ones still hold their own levels.
    DenseMeasurement m(Groove16(), {});
    std::mutex mutex;
    std::vector<std::pair<int, std::shared_ptr<const HierarchicalTensor>>> tensors;
    std::vector<std::thread::id> threads;
    int levels = 0;
    RunCallbacks cb;
    cb.on_level = [&](const LevelStats&) {
      std::lock_guard<std::mutex> lock(mutex);
      ++levels;
      threads.push_back(std::this_thread::get_id());
    };
    cb.on_tensor = [&](int level, std::shared_ptr<const HierarchicalTensor> t) {
      std::lock_guard<std::mutex> lock(mutex);
      QCOMPARE(levels, level + 1);
      tensors.emplace_back(level, std::move(t));
      threads.push_back(std::this_thread::get_id());
    };
    RunController c(m, RunOptions{}, cb);
    c.Start();
    const auto outcome = c.Wait();
    const AcquisitionResult& r = outcome->run.result;
    QVERIFY(r.complete);
    QCOMPARE(tensors.size(), r.levels.size());
    for (const std::thread::id id : threads) QVERIFY(id == threads.front());
    for (size_t l = 0; l < tensors.size(); ++l) {
      QCOMPARE(tensors[l].first, int(l));
      QCOMPARE(tensors[l].second->counts().unresolved > 0, l + 1 < tensors.size());
    }
    QVERIFY(tensors.back().second->factors() == r.tensor->factors());
  }

  void pauseHoldsAndResumeContinues() {
    DenseMeasurement m(Groove16(), {});
    std::atomic<int64_t> progress{0};
    RunCallbacks cb;
    cb.on_progress = [&](const RunProgress& p) { progress = p.patterns_so_far; };
    RunController c(m, RunOptions{}, cb);
    c.Pause();
    c.Start();
    std::this_thread::sleep_for(100ms);
    // Level 0 is taken before the first pause point; nothing after it while paused.
    QVERIFY(progress.load() <= 1);
    QVERIFY(m.captures() <= 1);
    QVERIFY(c.running());
    QVERIFY(c.paused());
    c.Resume();
    const auto outcome = c.Wait();
    QVERIFY(outcome->run.result.complete);
    QCOMPARE(progress.load(), outcome->run.result.patterns);
  }

  void cancelKeepsTheLastCompletedLevel() {
    DenseMeasurement m(Groove16(), {});
    RunController* self = nullptr;
    RunCallbacks cb;
    cb.on_level = [&](const LevelStats& l) {
      if (l.level == 2) self->Cancel();
    };
    RunController c(m, RunOptions{}, cb);
    self = &c;
    c.Start();
    const auto outcome = c.Wait();
    QVERIFY(outcome->cancelled);
    QVERIFY(outcome->error.empty());
    const AcquisitionResult& r = outcome->run.result;
    QVERIFY(!r.complete);
    QCOMPARE(int(r.levels.size()), 3);
    QCOMPARE(r.patterns, m.captures());
    r.tensor->Validate();
    // The progressive approximation renders finite, non-zero light.
    const Image img = r.tensor->Render(Image::Ones(r.tensor->rays(), 1));
    QVERIFY(AllFinite(img));
    QVERIFY(img.sum() > 0);
    QVERIFY(r.tensor->counts().unresolved > 0);
    QCOMPARE(outcome->validation.captures, int64_t(0));  // a cancelled run is not validated
  }

  void journaledRunResumesToTheSameTensor() {
    // A journaled run stopped part way (here: cancelled after level 2; a killed process leaves
    // its session the same way, tests/ui/test_gui_resume) resumes from its session directory, replaying the frames on disk, and ends
    // with the tensor of a run never interrupted. The validation is journaled after them.
    QTemporaryDir dir;
    QVERIFY(dir.isValid());
    DenseMeasurementOptions noise;
    noise.noise_sigma = 1e-4;
    noise.seed = 7;
    SessionJournaling journal;
    journal.directory = dir.filePath(QStringLiteral("session")).toStdString();
    journal.identity = JournalIdentity{"groove-textured", "method=symmetric", 16, 16, 1, 7};
    RunOptions options;
    options.validation.captures = 4;

    // The reference is journaled too: a journal returns every capture as stored (float32).
    SessionJournaling reference_journal = journal;
    reference_journal.directory = dir.filePath(QStringLiteral("reference")).toStdString();
    DenseMeasurement reference_m(Groove16(), noise);
    RunController reference(reference_m, options, {}, std::nullopt, reference_journal);
    reference.Start();
    const auto uninterrupted = reference.Wait();
    QVERIFY(uninterrupted->run.result.complete);
    QCOMPARE(uninterrupted->session_captured, reference_m.captures());

    int64_t first_captured = 0;
    {
      DenseMeasurement m(Groove16(), noise);
      RunController* self = nullptr;
      RunCallbacks cb;
      cb.on_level = [&](const LevelStats& l) {
        if (l.level == 2) self->Cancel();
      };
      RunController c(m, options, cb, std::nullopt, journal);
      self = &c;
      c.Start();
      const auto cut = c.Wait();
      QVERIFY(cut->cancelled);
      QCOMPARE(cut->session_directory, journal.directory);
      QCOMPARE(cut->session_replayed, int64_t(0));
      QCOMPARE(cut->session_captured, m.captures());
      first_captured = cut->session_captured;
      QVERIFY(first_captured > 0);
    }
    DenseMeasurement m(Groove16(), noise);
    auto resumed = std::make_unique<RunController>(m, options, RunCallbacks{}, std::nullopt, journal);
    resumed->Start();
    const auto outcome = resumed->Wait();
    resumed.reset();  // releases the session
    QVERIFY2(outcome->error.empty(), outcome->error.c_str());
    QVERIFY(outcome->run.result.complete);
    QCOMPARE(outcome->session_replayed, first_captured);
    QCOMPARE(outcome->session_captured, m.captures());  // only the frames not on disk
    QVERIFY(outcome->session_recaptured.empty());
    QVERIFY(outcome->run.result.tensor->factors() == uninterrupted->run.result.tensor->factors());
    QCOMPARE(outcome->run.result.patterns, uninterrupted->run.result.patterns);
    QCOMPARE(outcome->validation.estimate, uninterrupted->validation.estimate);

    // Another identity is refused before anything runs.
    SessionJournaling other = journal;
    other.identity.seed = 8;
    DenseMeasurement m2(Groove16(), noise);
    QVERIFY_THROWS_EXCEPTION(SessionMismatch, RunController(m2, options, {}, std::nullopt, other));
  }

  void baselinesPauseAndCancel() {
    // Brute force and Lanczos have no pause points of their own: the capture tap holds them.
    for (const Method method : {Method::kBrute, Method::kLanczos}) {
      DenseMeasurement m(Groove16(), {});
      RunOptions o;
      o.method.method = method;
      o.method.lanczos.pattern_budget = 60;
      RunController* self = nullptr;
      std::atomic<int64_t> seen{0};
      RunCallbacks cb;
      cb.on_capture = [&](std::shared_ptr<const CaptureFrame> f) {
        seen = f->index + 1;
        if (f->index == 9) self->Pause();
      };
      RunController c(m, o, cb);
      self = &c;
      c.Start();
      QVERIFY(WaitUntil([&] { return seen.load() >= 10; }));
      std::this_thread::sleep_for(100ms);
      QCOMPARE(m.captures(), int64_t(10));  // held at the pause
      c.Cancel();
      const auto outcome = c.Wait();
      QVERIFY(outcome->cancelled);
      QCOMPARE(m.captures(), int64_t(10));
    }
  }

  void engineErrorsReachTheOutcome() {
    class Broken : public DenseMeasurement {
     public:
      using DenseMeasurement::DenseMeasurement;
      Capture Acquire(const Pattern& p) override {
        if (captures() == 2) throw MeasurementError("camera vanished");
        return DenseMeasurement::Acquire(p);
      }
    };
    Broken m(Groove16(), {});
    RunController c(m, RunOptions{}, {});
    c.Start();
    const auto outcome = c.Wait();
    QVERIFY(!outcome->cancelled);
    QVERIFY2(outcome->error.find("camera vanished") != std::string::npos, outcome->error.c_str());
    QVERIFY_THROWS_EXCEPTION(MeasurementError, std::rethrow_exception(outcome->exception));
  }

 private:
  template <typename F>
  static bool WaitUntil(F done) {
    const auto end = std::chrono::steady_clock::now() + 30s;
    while (!done()) {
      if (std::chrono::steady_clock::now() > end) return false;
      std::this_thread::sleep_for(5ms);
    }
    return true;
  }
};

SP_TEST_MAIN(TestController)
#include "test_controller.moc"
