// Self-validation after a run: the run controller captures patterns the acquisition never used
// on the same measurement and predicts them from the result (tensor or low-rank model); the
// estimate stands near the true error; cancelled runs have none; cancel, pause and a failing
// capture during validation keep the acquisition; the validation view lists the run's own
// captures without taking new ones; the acquisition panel shows the validation line.

#include <QComboBox>
#include <QLabel>
#include <QProgressBar>
#include <QRegularExpression>
#include <QSignalSpy>
#include <QTableWidget>
#include <atomic>
#include <cmath>
#include <condition_variable>
#include <map>
#include <mutex>
#include <set>

#include "core/engine/forwarding_measurement.h"
#include "core/run/run_controller.h"
#include "tests/ui/ui_test_main.h"
#include "ui/acquisition/acquisition_panel.h"
#include "ui/acquisition/error_chart.h"
#include "ui/acquisition/level_table_model.h"
#include "ui/acquisition/levels_view.h"
#include "ui/image/image_view.h"
#include "ui/main_window.h"
#include "ui/validation/validation_text.h"
#include "ui/validation/validation_view.h"

using namespace sp::ui;
using sp::test::Groove16;
using sp::core::LightClass;

namespace {

// The measurement of a run, seen from outside: every capture's sequence number; from
// `fail_from` on, captures fail as a device would (MeasurementError).
class Recorder : public sp::core::ForwardingMeasurement {
 public:
  explicit Recorder(sp::core::Measurement& inner, int64_t fail_from = -1)
      : ForwardingMeasurement(inner), fail_from_(fail_from) {}
  sp::core::Capture Acquire(const sp::core::Pattern& p) override {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      sequences_.push_back(p.sequence);
    }
    if (fail_from_ >= 0 && p.sequence >= fail_from_)
      throw sp::core::MeasurementError("the camera returned no frame (test)");
    return ForwardingMeasurement::Acquire(p);
  }
  std::vector<int64_t> sequences() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return sequences_;
  }

 private:
  int64_t fail_from_;
  mutable std::mutex mutex_;
  std::vector<int64_t> sequences_;
};

// A run of a RunController to its end: the outcome and every progress report.
struct Run {
  std::mutex mutex;
  std::condition_variable done;
  std::shared_ptr<const sp::core::RunOutcome> outcome;
  std::vector<sp::core::RunProgress> progress;
  std::atomic<int64_t> validation_taken{0};

  sp::core::RunCallbacks Callbacks() {
    sp::core::RunCallbacks cb;
    cb.on_progress = [this](const sp::core::RunProgress& p) {
      std::lock_guard<std::mutex> lock(mutex);
      progress.push_back(p);
      if (p.validating) validation_taken = p.pattern;
    };
    cb.on_finished = [this](std::shared_ptr<const sp::core::RunOutcome> o) {
      std::lock_guard<std::mutex> lock(mutex);
      outcome = std::move(o);
      done.notify_all();
    };
    return cb;
  }
  bool Wait(int seconds = 120) {
    std::unique_lock<std::mutex> lock(mutex);
    return done.wait_for(lock, std::chrono::seconds(seconds), [this] { return outcome != nullptr; });
  }
  std::vector<sp::core::RunProgress> Validating() {
    std::lock_guard<std::mutex> lock(mutex);
    std::vector<sp::core::RunProgress> v;
    for (const sp::core::RunProgress& p : progress)
      if (p.validating) v.push_back(p);
    return v;
  }
};

std::unique_ptr<sp::core::Measurement> Lab(const AcquisitionSource& source) {
  return source.NewMeasurement(source.spec().seed);
}

double MaxAbs(const sp::core::Image& a, const sp::core::Image& b) {
  return a.rows() == b.rows() && a.cols() == b.cols() ? (a - b).cwiseAbs().maxCoeff() : 1e300;
}

}  // namespace

class TestValidation : public QObject {
  Q_OBJECT

 private slots:
  void initTestCase() { source_ = AcquisitionSource::Build(Groove16()); }

  void hierarchicalRunIsValidatedAgainstTheTruth_data() {
    QTest::addColumn<int>("max_levels");
    // Complete, the true error is about the captures' noise floor; after 3 levels it is many
    // times above it.
    QTest::newRow("complete") << -1;
    QTest::newRow("3 levels") << 3;
  }

  void hierarchicalRunIsValidatedAgainstTheTruth() {
    QFETCH(int, max_levels);
    auto lab = Lab(*source_);
    auto recorder = std::make_unique<Recorder>(*lab);
    Recorder* rec = recorder.get();
    Run run;
    sp::core::RunOptions o;
    o.method.hierarchical.max_levels = max_levels;
    o.validation.captures = 32;
    sp::core::RunController c(std::move(recorder), o, run.Callbacks());
    c.Start();
    QVERIFY(run.Wait());
    c.Join();
    const sp::core::RunOutcome& out = *run.outcome;
    QVERIFY2(out.error.empty(), out.error.c_str());
    QVERIFY(!out.cancelled && !out.validation_cancelled);
    QVERIFY2(out.validation_error.empty(), out.validation_error.c_str());
    const sp::core::AcquisitionResult& r = out.run.result;
    QVERIFY(r.tensor != nullptr);
    QCOMPARE(r.complete, max_levels < 0);
    QVERIFY(r.error.valid());
    QCOMPARE(out.width, 16);
    QCOMPARE(out.height, 16);
    const sp::core::ValidationReport& v = out.validation;
    QCOMPARE(v.captures, int64_t(32));
    QCOMPARE(int(out.validation_samples.size()), 32);
    QCOMPARE(out.validation_samples_dropped, int64_t(0));
    QVERIFY(v.capture_s > 0);
    // The estimate: finite, inside its interval, above its noise floor's order, near the truth.
    QVERIFY(v.valid());
    QVERIFY(std::isfinite(v.estimate) && std::isfinite(v.low) && std::isfinite(v.high));
    QVERIFY(v.low <= v.estimate && v.estimate <= v.high);
    QVERIFY(v.noise_floor > 0 && v.noise_floor < 0.5);
    QVERIFY(v.truth >= 0);
    const QString figures = QStringLiteral("estimate %1 [%2, %3], floor %4, truth %5")
                                .arg(v.estimate)
                                .arg(v.low)
                                .arg(v.high)
                                .arg(v.noise_floor)
                                .arg(v.truth);
    if (max_levels > 0) QVERIFY2(v.truth > 5 * v.noise_floor, qPrintable(figures));
    if (v.truth > v.noise_floor)
      QVERIFY2(v.estimate <= 1.5 * v.truth && v.estimate >= v.truth / 1.5, qPrintable(figures));
    else  // about the floor: the noise is removed, the estimate still near the truth
      QVERIFY2(std::abs(v.estimate - v.truth) <= 0.5 * v.truth + v.noise_floor,
               qPrintable(figures));
    // The truth is the acquisition's own error by class: per class, and the worst over them.
    double worst = -1;
    std::set<LightClass> drawn(o.validation.classes.begin(), o.validation.classes.end());
    QCOMPARE(v.classes.size(), drawn.size());
    for (const sp::core::ClassEstimate& e : v.classes) {
      QVERIFY(drawn.count(e.cls) == 1);
      QCOMPARE(e.truth, r.error.of(e.cls).rms);
      worst = std::max(worst, e.truth);
    }
    QCOMPARE(v.truth, worst);
    // Each sample: a capture of a probe of the drawn classes, predicted by the tensor.
    std::map<LightClass, std::vector<std::pair<double, double>>> errors;  // (error, weight)
    for (const sp::core::ValidationSample& s : out.validation_samples) {
      QVERIFY(drawn.count(s.probe.cls) == 1);
      QCOMPARE(s.capture.value.rows(), int64_t(256));
      QCOMPARE(MaxAbs(s.prediction, r.tensor->Render(s.probe.Rasterize(16, 16))), 0.0);
      const SampleScore score = ScoreValidationSample(s);
      if (score.scored) errors[s.probe.cls].push_back({score.error, s.weight});
    }
    // The view's per-sample errors are the report's: their RMS per class, weighted by the share
    // of the class each sample stands for, is its estimate.
    for (const sp::core::ClassEstimate& e : v.classes) {
      const auto& list = errors[e.cls];
      QCOMPARE(e.captures, int64_t(list.size()));
      if (list.empty()) continue;
      double sum = 0, weights = 0;
      for (const auto& [x, w] : list) {
        QVERIFY(w > 0 && w <= 1);
        sum += w * x * x;
        weights += w;
      }
      QVERIFY(std::abs(std::sqrt(sum / weights) - e.estimate) <= 1e-12 * e.estimate);
    }
    // The validation captures went through the same measurement, after the acquisition's own,
    // numbered on from its last, then the noise check's repeat.
    const std::vector<int64_t> seq = rec->sequences();
    QCOMPARE(v.noise_check_captures, int64_t(1));
    QCOMPARE(int64_t(seq.size()), r.patterns + 32 + 1);
    for (int k = 0; k <= 32; ++k) QCOMPARE(seq[size_t(r.patterns + k)], r.patterns + k);
    QVERIFY(v.noise_ratio > 0.5 && v.noise_ratio < 2);  // the virtual lab's noise is its model's
    QVERIFY(!v.suspect);
    // Progress said so: validation i of 32, the acquisition's pattern count unchanged.
    const std::vector<sp::core::RunProgress> validating = run.Validating();
    QVERIFY(!validating.empty());
    QCOMPARE(validating.back().pattern, int64_t(32));
    QCOMPARE(validating.back().level_patterns, int64_t(32));
    QCOMPARE(validating.back().patterns_so_far, r.patterns);
    // The acquisition panel's line says the same.
    const QString line = ValidationSummary(out);
    QVERIFY2(line.contains(PercentText(v.estimate)) && line.contains(PercentText(v.noise_floor)) &&
                 line.contains(QStringLiteral("32 captures")) &&
                 line.contains(QStringLiteral("true ") + PercentText(v.truth)),
             qPrintable(line));
  }

  void lanczosIsValidatedThroughItsModel() {
    Run run;
    sp::core::RunOptions o;
    o.method.method = sp::core::Method::kLanczos;
    o.method.lanczos.pattern_budget = 40;
    o.validation.captures = 16;
    sp::core::RunController c(Lab(*source_), o, run.Callbacks());
    c.Start();
    QVERIFY(run.Wait());
    c.Join();
    const sp::core::RunOutcome& out = *run.outcome;
    QVERIFY2(out.error.empty(), out.error.c_str());
    QVERIFY(out.run.result.tensor == nullptr);
    QCOMPARE(out.validation.captures, int64_t(16));
    QCOMPARE(int(out.validation_samples.size()), 16);
    QVERIFY(out.validation.valid());
    QVERIFY(out.validation.truth >= 0);
    for (const sp::core::ValidationSample& s : out.validation_samples)
      QCOMPARE(MaxAbs(s.prediction, out.run.lanczos.Render(s.probe.Rasterize(16, 16))), 0.0);
    // 40 Krylov captures of 256 rays leave a large error, and the validation sees it.
    QVERIFY2(out.validation.estimate > 0.05, qPrintable(QString::number(out.validation.estimate)));
  }

  void bruteForceAndNoCapturesHaveNoValidation() {
    for (bool brute : {true, false}) {
      auto lab = Lab(*source_);
      auto recorder = std::make_unique<Recorder>(*lab);
      Recorder* rec = recorder.get();
      Run run;
      sp::core::RunOptions o;
      o.method.method = brute ? sp::core::Method::kBrute : sp::core::Method::kSymmetric;
      o.validation.captures = brute ? 32 : 0;
      sp::core::RunController c(std::move(recorder), o, run.Callbacks());
      QCOMPARE(c.options().validation.captures, 0);
      c.Start();
      QVERIFY(run.Wait());
      c.Join();
      const sp::core::RunOutcome& out = *run.outcome;
      QVERIFY2(out.error.empty(), out.error.c_str());
      QCOMPARE(out.validation.captures, int64_t(0));
      QVERIFY(out.validation_samples.empty());
      QVERIFY(!out.validation_cancelled);
      QCOMPARE(int64_t(rec->sequences().size()), out.run.result.patterns);
      QVERIFY(run.Validating().empty());
      QVERIFY(ValidationSummary(out).isEmpty());
    }
  }

  void tooManyCapturesAreRefused() {
    sp::core::RunOptions o;
    o.validation.captures = 257;  // more than the rays
    bool refused = false;
    try {
      sp::core::RunController c(Lab(*source_), o, sp::core::RunCallbacks{});
    } catch (const std::invalid_argument& e) {
      refused = QString::fromUtf8(e.what()).contains(QStringLiteral("rays"));
    }
    QVERIFY(refused);
    o.validation.captures = -1;
    QVERIFY_THROWS_EXCEPTION(std::invalid_argument, o.Check());
  }

  void cancelledRunHasNoValidation() {
    auto lab = Lab(*source_);
    auto recorder = std::make_unique<Recorder>(*lab);
    Recorder* rec = recorder.get();
    Run run;
    std::atomic<int> levels{0};
    sp::core::RunCallbacks cb = run.Callbacks();
    cb.on_level = [&](const sp::core::LevelStats&) { ++levels; };
    sp::core::RunOptions o;
    o.pace = 0.01;  // ~20 ms a capture
    sp::core::RunController c(std::move(recorder), o, cb);
    c.Start();
    QTRY_VERIFY_WITH_TIMEOUT(levels >= 2, 60000);
    c.Cancel();
    QVERIFY(run.Wait());
    c.Join();
    const sp::core::RunOutcome& out = *run.outcome;
    QVERIFY(out.cancelled);
    QVERIFY(out.run.result.tensor != nullptr);  // the progressive result
    QVERIFY(!out.run.result.complete);
    QCOMPARE(out.validation.captures, int64_t(0));
    QVERIFY(out.validation_samples.empty());
    QVERIFY(run.Validating().empty());
    // No capture after the cancel: the acquisition's ran in order and stopped.
    const std::vector<int64_t> seq = rec->sequences();
    for (size_t k = 0; k < seq.size(); ++k) QCOMPARE(seq[k], int64_t(k));
    QVERIFY(ValidationSummary(out).isEmpty());
  }

  void pauseHoldsAndCancelEndsTheValidationButKeepsTheTensor() {
    auto lab = Lab(*source_);
    auto recorder = std::make_unique<Recorder>(*lab);
    Recorder* rec = recorder.get();
    Run run;
    sp::core::RunOptions o;
    o.pace = 0.01;
    o.validation.captures = 64;
    sp::core::RunController c(std::move(recorder), o, run.Callbacks());
    c.Start();
    QTRY_VERIFY_WITH_TIMEOUT(run.validation_taken >= 2, 120000);
    c.Pause();
    QTest::qWait(200);  // the capture under way finishes
    const size_t held = rec->sequences().size();
    QTest::qWait(400);
    QCOMPARE(rec->sequences().size(), held);
    c.Resume();
    QTRY_VERIFY_WITH_TIMEOUT(rec->sequences().size() > held + 1, 30000);
    c.Cancel();
    QVERIFY(run.Wait());
    c.Join();
    const sp::core::RunOutcome& out = *run.outcome;
    QVERIFY2(out.error.empty(), out.error.c_str());
    QVERIFY(!out.cancelled);  // the acquisition itself had finished
    QVERIFY(out.run.result.complete);
    QVERIFY(out.run.result.tensor != nullptr);
    QVERIFY(out.validation_cancelled);
    QCOMPARE(out.validation.captures, int64_t(0));
    const int taken = int(out.validation_samples.size());
    QVERIFY2(taken >= 3 && taken < 64, qPrintable(QString::number(taken)));
    QCOMPARE(int64_t(rec->sequences().size()), out.run.result.patterns + taken);
    QVERIFY(ValidationSummary(out).contains(QStringLiteral("cancelled after %1").arg(taken)));
  }

  void failingValidationCaptureKeepsTheAcquisition() {
    // The run is deterministic: a first run tells how many patterns the acquisition takes.
    int64_t patterns = 0;
    {
      Run run;
      sp::core::RunOptions o;
      o.validation.captures = 0;
      sp::core::RunController c(Lab(*source_), o, run.Callbacks());
      c.Start();
      QVERIFY(run.Wait());
      c.Join();
      patterns = run.outcome->run.result.patterns;
    }
    auto lab = Lab(*source_);
    Run run;
    sp::core::RunOptions o;
    o.validation.captures = 16;
    sp::core::RunController c(std::make_unique<Recorder>(*lab, patterns + 3), o, run.Callbacks());
    c.Start();
    QVERIFY(run.Wait());
    c.Join();
    const sp::core::RunOutcome& out = *run.outcome;
    QVERIFY2(out.error.empty(), out.error.c_str());
    QVERIFY(!out.cancelled);
    QCOMPARE(out.run.result.patterns, patterns);
    QVERIFY(out.run.result.complete && out.run.result.tensor != nullptr);
    QVERIFY(QString::fromStdString(out.validation_error).contains(QStringLiteral("no frame")));
    QCOMPARE(out.validation.captures, int64_t(0));
    QCOMPARE(int(out.validation_samples.size()), 3);
    QVERIFY(ValidationSummary(out).startsWith(QStringLiteral("Validation failed")));
  }

  void panelPassesTheCapturesAndShowsTheValidation() {
    AcquisitionPanel panel;
    QSignalSpy finished(&panel, &AcquisitionPanel::runFinished);
    QCOMPARE(panel.runOptions().validation.captures, 32);  // the default
    panel.setValidationCaptures(12);
    QCOMPARE(panel.runOptions().validation.captures, 12);
    panel.setSourceSpec(Groove16());
    // While the validation captures are taken, the progress bar counts them.
    auto* bar = panel.findChild<QProgressBar*>();
    QVERIFY(bar != nullptr);
    QStringList formats;
    connect(panel.session(), &AcquisitionSession::progressed, this,
            [&](const sp::core::RunProgress& p) {
              if (p.validating) formats << bar->format();
            });
    panel.start();
    QVERIFY(finished.wait(120000));
    const auto out = finished.first().at(0).value<std::shared_ptr<const sp::core::RunOutcome>>();
    QCOMPARE(out->validation.captures, int64_t(12));
    QVERIFY(!formats.isEmpty());
    const QRegularExpression shape(
        QStringLiteral("^validation \u00b7 capture (\\d+) / 12 \u00b7 ETA (\\d+:\\d\\d|\u2013)$"));
    for (const QString& f : formats) QVERIFY2(shape.match(f).hasMatch(), qPrintable(f));
    QCOMPARE(shape.match(formats.last()).captured(1), QStringLiteral("12"));
    QCOMPARE(bar->format(), QStringLiteral("done"));
    const QString text = panel.validationText();
    QCOMPARE(text, ValidationSummary(*out));
    QVERIFY2(text.contains(PercentText(out->validation.estimate)) &&
                 text.contains(QStringLiteral("12 captures")) &&
                 text.contains(QStringLiteral("true ")),
             qPrintable(text));
    // The level table's class columns are the run's errors by class.
    const LevelTableModel* model = panel.levels()->model();
    const auto& levels = out->run.result.levels;
    QCOMPARE(model->rowCount(), int(levels.size()));
    int with_classes = 0;
    for (int row = 0; row < model->rowCount(); ++row) {
      const sp::core::ErrorByClass& e = levels[size_t(row)].error;
      auto raw = [&](int column) {
        return model->data(model->index(row, column), Qt::UserRole).toDouble();
      };
      auto text_of = [&](int column) {
        return model->data(model->index(row, column)).toString();
      };
      if (!e.valid()) {
        QCOMPARE(raw(LevelTableModel::kPointError), -1.0);
        continue;
      }
      ++with_classes;
      QCOMPARE(raw(LevelTableModel::kRelitError), e.headline);
      QCOMPARE(raw(LevelTableModel::kPointError), e.of(LightClass::kPoint).rms);
      QCOMPARE(raw(LevelTableModel::kLineError), e.of(LightClass::kLine).rms);
      QCOMPARE(raw(LevelTableModel::kBroadError), e.broad);
      QCOMPARE(text_of(LevelTableModel::kLineError), PercentText(e.of(LightClass::kLine).rms));
      // The headline is the worst class but floodlit.
      QVERIFY(e.headline >= e.of(LightClass::kPoint).rms);
      QVERIFY(e.headline >= e.broad);
    }
    QVERIFY(with_classes >= 3);
    // The chart has the point and line curves of the run beside the headline.
    const ErrorChart* chart = panel.levels()->chart();
    QCOMPARE(chart->pointCount(ErrorChart::kPoint), with_classes);
    QCOMPARE(chart->pointCount(ErrorChart::kLine), with_classes);
    QCOMPARE(chart->points(ErrorChart::kPoint).last().y(),
             levels.back().error.of(LightClass::kPoint).rms);
    QCOMPARE(chart->curveName(ErrorChart::kPoint), QStringLiteral("symmetric: point"));
    // With validation set to none the next run has none, and the panel says nothing about it.
    panel.setValidationCaptures(0);
    panel.start();
    QVERIFY(finished.wait(120000));
    const auto none = finished.last().at(0).value<std::shared_ptr<const sp::core::RunOutcome>>();
    QCOMPARE(none->validation.captures, int64_t(0));
    QVERIFY(panel.validationText().isEmpty());
  }

  void validationViewListsTheRunsCaptures() {
    MainWindow w(nullptr);
    w.resize(1400, 900);
    w.show();
    AcquisitionPanel* panel = w.acquisitionPanel();
    QSignalSpy finished(panel, &AcquisitionPanel::runFinished);
    panel->setSourceSpec(Groove16());
    panel->setValidationCaptures(20);
    panel->start();
    QVERIFY(finished.wait(120000));
    const auto out = finished.first().at(0).value<std::shared_ptr<const sp::core::RunOutcome>>();
    QCOMPARE(int(out->validation_samples.size()), 20);
    ValidationView* v = w.validationView();
    QCOMPARE(v->runValidation(), out);
    QCOMPARE(v->sampleCount(), 20);
    // The view turned to the run's captures and shows the first.
    auto* combo = v->findChild<QComboBox*>();
    QVERIFY(combo != nullptr);
    QCOMPARE(combo->currentData().toInt(), int(ValidationView::kRunCaptures));
    QCOMPARE(v->selectedSample(), 0);
    // One row per capture: its class and error.
    QTableWidget* samples = v->sampleTable();
    QCOMPARE(samples->rowCount(), 20);
    for (int row = 0; row < 20; ++row) {
      const sp::core::ValidationSample& s = out->validation_samples[size_t(row)];
      QCOMPARE(samples->item(row, 1)->data(Qt::UserRole).toInt(), int(s.probe.cls));
      QCOMPARE(samples->item(row, 1)->text(), LightClassLabel(s.probe.cls));
      QCOMPARE(samples->item(row, 2)->data(Qt::UserRole).toDouble(),
               ScoreValidationSample(s).error);
    }
    // One row per class of the report: its estimate, interval and truth.
    QTableWidget* classes = v->classTable();
    QCOMPARE(classes->rowCount(), int(out->validation.classes.size()));
    for (int row = 0; row < classes->rowCount(); ++row) {
      const sp::core::ClassEstimate& e = out->validation.classes[size_t(row)];
      QCOMPARE(classes->item(row, 0)->text(), LightClassLabel(e.cls));
      QCOMPARE(classes->item(row, 2)->data(Qt::UserRole).toDouble(), e.estimate);
      QCOMPARE(classes->item(row, 2)->text(), PercentText(e.estimate));
      QCOMPARE(classes->item(row, 5)->data(Qt::UserRole).toDouble(), e.truth);
      QVERIFY(e.truth >= 0);
    }
    // A chosen sample: its pattern, the run's own capture (no new one: the same noise) and the
    // prediction, with the difference.
    for (int k : {0, 7, 19}) {
      v->selectSample(k);
      QCOMPARE(v->selectedSample(), k);
      const ValidationResult* r = v->result();
      QVERIFY(r != nullptr);
      QCOMPARE(r->run_sample, k);
      const sp::core::ValidationSample& s = out->validation_samples[size_t(k)];
      QCOMPARE(MaxAbs(r->capture, s.capture.value), 0.0);
      QCOMPARE(MaxAbs(r->prediction, s.prediction), 0.0);
      QCOMPARE(MaxAbs(r->pattern, s.probe.Rasterize(16, 16)), 0.0);
      QCOMPARE(r->relative_rms, ScoreValidationSample(s).error);
      QCOMPARE(samples->currentRow(), k);
      const auto views = v->findChildren<ImageView*>();
      QCOMPARE(views.size(), 4);
      for (ImageView* iv : views) QCOMPARE(iv->image().size(), QSize(16, 16));
    }
    // Choosing a row in the list shows that capture.
    samples->setCurrentCell(4, 0);
    QCOMPARE(v->selectedSample(), 4);
    QCOMPARE(v->result()->run_sample, 4);
    // Another pattern takes a new capture; coming back shows the run's again.
    QSignalSpy validated(v, &ValidationView::validated);
    v->setPatternChoice(ValidationView::kBar);
    v->validate();
    QVERIFY(validated.wait(30000));
    QCOMPARE(v->result()->run_sample, -1);
    v->setPatternChoice(ValidationView::kRunCaptures);
    v->validate();
    QCOMPARE(v->result()->run_sample, 4);

    // A cancelled run has none: the list empties and the view says why.
    panel->setPace(0.01);
    QSignalSpy levels(panel->session(), &AcquisitionSession::levelFinished);
    panel->start();
    QTRY_VERIFY_WITH_TIMEOUT(levels.count() >= 2, 60000);
    panel->cancel();
    QVERIFY(finished.wait(60000));
    QCOMPARE(v->sampleCount(), 0);
    QCOMPARE(samples->rowCount(), 0);
    QCOMPARE(classes->rowCount(), 0);
    QVERIFY(v->result() == nullptr);
    bool says_cancelled = false;
    for (QLabel* l : v->findChildren<QLabel*>())
      says_cancelled = says_cancelled || (l->isVisibleTo(v) && l->text().contains("cancelled"));
    QVERIFY(says_cancelled);
  }

 private:
  std::shared_ptr<const AcquisitionSource> source_;
};

SP_UI_TEST_MAIN(TestValidation)
#include "test_validation.moc"
