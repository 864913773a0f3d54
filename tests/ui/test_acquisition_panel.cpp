// A small acquisition through the acquisition panel: the table fills level by level while the
// run goes on, the chart gets a point per level, pause holds, cancel keeps the progressive
// tensor; the run controller's other methods; the engine's callbacks arrive on the GUI thread.

#include <QAbstractItemModelTester>
#include <QComboBox>
#include <QLabel>
#include <QProgressBar>
#include <QRegularExpression>
#include <QSettings>
#include <QSignalSpy>
#include <QTemporaryDir>
#include <QThread>
#include <algorithm>
#include <vector>

#include "core/io/npy.h"
#include "tests/core/fixtures.h"
#include "tests/ui/ui_test_main.h"
#include "ui/acquisition/acquisition_panel.h"
#include "ui/acquisition/error_chart.h"
#include "ui/acquisition/level_table_model.h"
#include "ui/acquisition/source_form.h"
#include "ui/acquisition/levels_view.h"
#include "ui/hierarchy/hierarchy_analysis.h"
#include "ui/session/run_record.h"
#include "ui/session/session_settings.h"

using namespace sp::ui;
using sp::test::Groove16;

class TestAcquisitionPanel : public QObject {
  Q_OBJECT

 private slots:
  void tableFillsLevelByLevelAndChartHasPoints() {
    AcquisitionPanel panel;
    LevelTableModel* model = panel.levels()->model();
    QAbstractItemModelTester tester(model, QAbstractItemModelTester::FailureReportingMode::QtTest);
    QSignalSpy ready(&panel, &AcquisitionPanel::sourceReady);
    QSignalSpy finished(&panel, &AcquisitionPanel::runFinished);
    QSignalSpy progressed(panel.session(), &AcquisitionSession::progressed);
    QSignalSpy frames(panel.session(), &AcquisitionSession::frameCaptured);
    // Each level arrives on the GUI thread, as its own row, while the run is still going.
    std::vector<int> rows_when_inserted;
    std::vector<bool> running_when_inserted;
    bool on_gui_thread = true;
    connect(model, &QAbstractItemModel::rowsInserted, this,
            [&](const QModelIndex&, int first, int last) {
              QCOMPARE(first, last);
              rows_when_inserted.push_back(first);
              running_when_inserted.push_back(panel.running());
              on_gui_thread = on_gui_thread && QThread::currentThread() == qApp->thread();
            });
    // The progress bar names the level, the pattern of the level's count, and the level's ETA.
    auto* bar = panel.findChild<QProgressBar*>();
    QVERIFY(bar != nullptr);
    QStringList formats;
    connect(panel.session(), &AcquisitionSession::progressed, this,
            [&] { formats << bar->format(); });
    panel.setSourceSpec(Groove16());
    panel.setMethod(sp::core::Method::kSymmetric);
    panel.start();  // waits for the scene, then starts
    QVERIFY(finished.wait(120000));
    QVERIFY(!formats.isEmpty());
    const QRegularExpression shape(
        QStringLiteral("^level \\d+ \u00b7 pattern \\d+ / \\d+ \u00b7 ETA \\d+:\\d\\d$"));
    int matching = 0;
    for (const QString& f : formats) matching += shape.match(f).hasMatch() ? 1 : 0;
    QVERIFY2(matching > 0, qPrintable(formats.join(QStringLiteral(" | "))));
    QCOMPARE(ready.count(), 1);
    const auto outcome =
        finished.first().at(0).value<std::shared_ptr<const sp::core::RunOutcome>>();
    QVERIFY(outcome->error.empty());
    QVERIFY(outcome->run.result.complete);
    QVERIFY(outcome->run.result.tensor != nullptr);
    const auto& levels = outcome->run.result.levels;
    QVERIFY(levels.size() >= 3);
    QCOMPARE(model->rowCount(), int(levels.size()));
    QCOMPARE(int(rows_when_inserted.size()), int(levels.size()));
    for (size_t k = 0; k < levels.size(); ++k) {
      QCOMPARE(rows_when_inserted[k], int(k));
      QVERIFY(running_when_inserted[k]);  // live, not filled in at the end
      QCOMPARE(model->levels()[k].level, levels[k].level);
      QCOMPARE(model->levels()[k].patterns, levels[k].patterns);
      QCOMPARE(model->levels()[k].rank1, levels[k].rank1);
    }
    QVERIFY(on_gui_thread);
    QCOMPARE(model->totalPatterns(), outcome->run.result.patterns);
    // The virtual lab has ground truth: one point per level with an error.
    int with_error = 0;
    for (const auto& l : levels) with_error += l.relit_error > 0 ? 1 : 0;
    QVERIFY(with_error >= 3);
    QCOMPARE(panel.levels()->chart()->pointCount(), with_error);
    QVERIFY(progressed.count() > 0);
    QVERIFY(frames.count() > 0);
    const auto frame = frames.last().at(0).value<std::shared_ptr<const sp::core::CaptureFrame>>();
    QCOMPARE(frame->value.rows(), int64_t(256));
    QCOMPARE(frame->pattern.rows(), int64_t(256));
    QVERIFY(!panel.running());

    // A second run adds a second curve beside the first.
    panel.setMethod(sp::core::Method::kDual);
    panel.start();
    QVERIFY(finished.wait(120000));
    QCOMPARE(panel.levels()->chart()->runCount(), 2);
    QVERIFY(panel.levels()->chart()->pointCount() > 0);
  }

  void pauseHoldsAndCancelKeepsTheProgressiveTensor() {
    AcquisitionPanel panel;
    QSignalSpy finished(&panel, &AcquisitionPanel::runFinished);
    QSignalSpy levels(panel.session(), &AcquisitionSession::levelFinished);
    panel.setSourceSpec(Groove16());
    panel.setPace(0.01);  // 1% of the rig's pace: ~20 ms per capture
    panel.start();
    QTRY_VERIFY_WITH_TIMEOUT(levels.count() >= 2, 60000);
    panel.togglePause();
    QVERIFY(panel.session()->paused());
    QTest::qWait(300);  // queued levels still arrive; then nothing while paused
    const int held = levels.count();
    QTest::qWait(500);
    QCOMPARE(levels.count(), held);
    panel.togglePause();
    QVERIFY(!panel.session()->paused());
    QTRY_VERIFY_WITH_TIMEOUT(levels.count() > held, 60000);
    panel.cancel();
    QVERIFY(finished.wait(60000));
    const auto outcome =
        finished.first().at(0).value<std::shared_ptr<const sp::core::RunOutcome>>();
    QVERIFY(outcome->cancelled);
    QVERIFY(outcome->run.result.tensor != nullptr);
    QVERIFY(!outcome->run.result.complete);
    outcome->run.result.tensor->Validate();
    QCOMPARE(int(outcome->run.result.levels.size()), panel.levels()->model()->rowCount());
  }

  void everyRunIsJournaledAndAFinishedOneRemoved() {
    QTemporaryDir root;
    QVERIFY(root.isValid());
    AcquisitionPanel panel;
    panel.setSessionsRoot(root.path());
    QSignalSpy finished(&panel, &AcquisitionPanel::runFinished);
    QSignalSpy levels(panel.session(), &AcquisitionSession::levelFinished);
    panel.setSourceSpec(Groove16());
    panel.setValidationCaptures(4);
    panel.start();
    QTRY_VERIFY_WITH_TIMEOUT(panel.running(), 60000);
    const QString dir = panel.sessionDirectory();
    QVERIFY(dir.startsWith(root.path()));
    QVERIFY(QFile::exists(dir + QStringLiteral("/run.json")));
    QVERIFY2(panel.sessionText().contains(dir), qPrintable(panel.sessionText()));
    QVERIFY(finished.wait(60000));
    auto outcome = finished.takeFirst().at(0).value<std::shared_ptr<const sp::core::RunOutcome>>();
    QVERIFY(outcome->run.result.complete);
    // Every capture, the validation's too, went through the journal.
    QCOMPARE(outcome->session_captured,
             outcome->run.result.patterns + outcome->validation.captures +
                 outcome->validation.noise_check_captures);
    QVERIFY(!QFileInfo::exists(dir));  // a finished run's frames are not kept
    QVERIFY2(panel.sessionText().contains(QStringLiteral("removed")), qPrintable(panel.sessionText()));

    // Cancelled by the user: removed too.
    panel.setPace(0.01);
    panel.start();
    QTRY_VERIFY_WITH_TIMEOUT(levels.count() >= 3, 60000);
    const QString cancelled = panel.sessionDirectory();
    panel.cancel();
    QVERIFY(finished.wait(60000));
    finished.clear();
    QVERIFY(!QFileInfo::exists(cancelled));
    QVERIFY(FindInterruptedRuns(root.path()).empty());
  }

  void aRunStoppedOtherwiseIsOfferedAndResumes() {
    // The window closed mid-run (the session stopped, not the panel's Cancel): the session stays,
    // is found as interrupted, and resumes from its frames to the end.
    QTemporaryDir root;
    QVERIFY(root.isValid());
    QString dir;
    int64_t kept = 0;
    {
      AcquisitionPanel panel;
      panel.setSessionsRoot(root.path());
      QSignalSpy finished(&panel, &AcquisitionPanel::runFinished);
      QSignalSpy levels(panel.session(), &AcquisitionSession::levelFinished);
      panel.setSourceSpec(Groove16());
      panel.setPace(0.01);
      panel.start();
      QTRY_VERIFY_WITH_TIMEOUT(levels.count() >= 3, 60000);
      dir = panel.sessionDirectory();
      panel.session()->cancel();
      QVERIFY(finished.wait(60000));
      QVERIFY(QFileInfo::exists(dir));
      kept = finished.first().at(0).value<std::shared_ptr<const sp::core::RunOutcome>>()->session_captured;
      QVERIFY(kept > 0);
      // While a process holds the session it is not offered.
      sp::core::SessionLock held(dir.toStdString());
      QVERIFY(FindInterruptedRuns(root.path()).empty());
    }
    // A damaged record is named, and skipped.
    QVERIFY(QDir().mkpath(root.filePath(QStringLiteral("19990101-000000-000"))));
    QFile bad(root.filePath(QStringLiteral("19990101-000000-000/run.json")));
    QVERIFY(bad.open(QIODevice::WriteOnly));
    bad.write("{\"format\": \"symphoto-gui-run\", \"source\": 3");
    bad.close();
    QStringList problems;
    const std::vector<InterruptedRun> runs = FindInterruptedRuns(root.path(), &problems);
    QCOMPARE(problems.size(), 1);
    QVERIFY2(problems.front().contains(bad.fileName()) && problems.front().contains(QStringLiteral("not JSON")),
             qPrintable(problems.front()));
    QCOMPARE(int(runs.size()), 1);
    QCOMPARE(runs.front().directory, dir);
    QCOMPARE(runs.front().frames, kept);
    QCOMPARE(runs.front().record.settings.source, Groove16());
    QCOMPARE(runs.front().record.settings.pace, 0.01);

    AcquisitionPanel panel;  // a new start, with the default form
    panel.setSessionsRoot(root.path());
    QSignalSpy finished(&panel, &AcquisitionPanel::runFinished);
    panel.resumeRun(runs.front());
    QCOMPARE(panel.sourceSpec(), Groove16());
    QVERIFY(finished.wait(120000));
    const auto outcome = finished.first().at(0).value<std::shared_ptr<const sp::core::RunOutcome>>();
    QVERIFY2(outcome->error.empty(), outcome->error.c_str());
    QVERIFY(outcome->run.result.complete);
    QCOMPARE(outcome->session_replayed, kept);
    QCOMPARE(panel.sessionDirectory(), dir);
    QVERIFY(!QFileInfo::exists(dir));
  }

  void aFullDiskPausesTheRunUntilItTakesFramesAgain() {
    // The session directory refuses frames (ENOSPC, through the journal's test hook): the run
    // waits with the capture in memory and says why; once the disk takes frames again it goes
    // on, and ends as a run that never waited.
    QTemporaryDir root;
    const QString fault = root.filePath(QStringLiteral("write-fault"));
    qputenv("SP_TEST_WRITE_FAULT", fault.toLocal8Bit());
    AcquisitionPanel panel;
    panel.setSessionsRoot(root.filePath(QStringLiteral("sessions")));
    QSignalSpy finished(&panel, &AcquisitionPanel::runFinished);
    QSignalSpy levels(panel.session(), &AcquisitionSession::levelFinished);
    QSignalSpy storage(panel.session(), &AcquisitionSession::storageFault);
    panel.setSourceSpec(Groove16());
    panel.setValidationCaptures(0);
    panel.setPace(0.01);
    panel.start();
    QTRY_VERIFY_WITH_TIMEOUT(levels.count() >= 2, 60000);
    {
      QFile f(fault);
      QVERIFY(f.open(QIODevice::WriteOnly));
      f.write("ENOSPC /frames/");
    }
    auto* label = panel.findChild<QLabel*>(QStringLiteral("faultLabel"));
    QVERIFY(label);
    QTRY_VERIFY_WITH_TIMEOUT(!label->isHidden(), 30000);
    QVERIFY2(label->text().contains(QStringLiteral("No space left on device")) &&
                 label->text().contains(QStringLiteral("kept in memory")),
             qPrintable(label->text()));
    const int held = levels.count();
    QTest::qWait(1500);  // no capture goes by while the disk refuses it
    QCOMPARE(levels.count(), held);
    QVERIFY(panel.running());
    QVERIFY(QFile::remove(fault));
    QVERIFY(finished.wait(120000));
    qunsetenv("SP_TEST_WRITE_FAULT");
    const auto outcome = finished.first().at(0).value<std::shared_ptr<const sp::core::RunOutcome>>();
    QVERIFY2(outcome->error.empty(), outcome->error.c_str());
    QVERIFY(outcome->run.result.complete);
    QVERIFY(storage.count() >= 2);  // paused, then resumed
    QCOMPARE(outcome->session_captured, outcome->run.result.patterns);
    QVERIFY(label->isHidden());
  }

  void runRecordReadsBackAndNamesItsFaults() {
    RunRecord r;
    r.settings.source = Groove16();
    r.settings.source.kind = SourceKind::kNpy;
    r.settings.source.npy_path = "/data/t.npy";
    r.settings.source.seed = 42;
    r.settings.source.npy_noise_relative = 2.5e-4;
    r.settings.source.npy_symmetrize = true;
    r.settings.source.calibration = "/data/rig.json";
    r.settings.method = sp::core::Method::kDual;
    r.settings.tolerance = 0.125;
    r.settings.rms_test = true;
    r.settings.rms_threshold = 3e-3;
    r.settings.max_levels = 4;
    r.settings.budget = 77;
    r.settings.validation_captures = 9;
    r.settings.pace = 0.5;
    r.devices.camera = QStringLiteral("Aravis-Fake-1");
    r.devices.screen = QStringLiteral("HDMI-1");
    r.devices.calibration = QStringLiteral("/data/cal.json");
    r.devices.noise_repeats = 3;
    r.label = QStringLiteral("t.npy 16x16 \u00b7 dual");
    r.started = QDateTime(QDate(2026, 12, 24), QTime(18, 30, 5, 123), Qt::UTC);
    const RunRecord back = ReadRunRecord(WriteRunRecord(r), QStringLiteral("run.json"));
    QCOMPARE(back.settings.source, r.settings.source);
    QCOMPARE(back.settings.method, r.settings.method);
    QCOMPARE(back.settings.tolerance, r.settings.tolerance);
    QCOMPARE(back.settings.rms_test, r.settings.rms_test);
    QCOMPARE(back.settings.rms_threshold, r.settings.rms_threshold);
    QCOMPARE(back.settings.max_levels, r.settings.max_levels);
    QCOMPARE(back.settings.budget, r.settings.budget);
    QCOMPARE(back.settings.validation_captures, r.settings.validation_captures);
    QCOMPARE(back.settings.pace, r.settings.pace);
    QVERIFY(back.devices == r.devices);
    QCOMPARE(back.label, r.label);
    QCOMPARE(back.started, r.started);
    // The identity a resume is checked against is the same from the record read back.
    const sp::core::JournalIdentity a = RunIdentity(r, 16, 16, 3), b = RunIdentity(back, 16, 16, 3);
    QVERIFY(sp::core::CompareIdentities(a, b).empty());
    QVERIFY2(a.scene == "rig:Aravis-Fake-1@screen:HDMI-1 calibration:/data/cal.json", a.scene.c_str());
    r.settings.tolerance = 0.25;
    QCOMPARE(int(sp::core::CompareIdentities(a, RunIdentity(r, 16, 16, 3)).size()), 1);

    auto fault = [](const QByteArray& json) {
      try {
        ReadRunRecord(json, QStringLiteral("/s/run.json"));
      } catch (const std::runtime_error& e) {
        return QString::fromStdString(e.what());
      }
      return QString();
    };
    QVERIFY(fault("[1]").contains(QStringLiteral("/s/run.json is not a JSON object")));
    QVERIFY(fault("{\"format\": \"other\"}").contains(QStringLiteral("not a symphoto run record")));
    const QString no_method =
        fault("{\"format\": \"symphoto-gui-run\", \"source\": {}, \"devices\": {}, \"method\": {\"method\": \"x\"}}");
    QVERIFY2(no_method.contains(QStringLiteral("names no method")), qPrintable(no_method));
    const QString bad_width = fault(
        "{\"format\": \"symphoto-gui-run\", \"source\": {\"width\": 1.5}, \"devices\": {}, \"method\": {}}");
    QVERIFY2(bad_width.contains(QStringLiteral("\"width\" that is not a whole number")), qPrintable(bad_width));
  }

  void settingsKeepTheSourceAsJson() {
    // Settings written before the source was one JSON text are read, and written back as one.
    QTemporaryDir dir;
    const QString ini = dir.filePath(QStringLiteral("s.ini"));
    {
      QSettings st(ini, QSettings::IniFormat);
      st.setValue(QStringLiteral("session/kind"), 1);
      st.setValue(QStringLiteral("session/npy"), QStringLiteral("/data/t.npy"));
      st.setValue(QStringLiteral("session/width"), 24);
      st.setValue(QStringLiteral("session/height"), 12);
      st.setValue(QStringLiteral("session/seed"), 9);
      st.setValue(QStringLiteral("session/npy_noise"), 0.002);
      st.setValue(QStringLiteral("session/method"), QStringLiteral("dual"));
    }
    QSettings st(ini, QSettings::IniFormat);
    const AcquisitionSettings old = ReadAcquisitionSettings(st);
    QCOMPARE(old.source.kind, SourceKind::kNpy);
    QCOMPARE(old.source.npy_path, std::string("/data/t.npy"));
    QCOMPARE(old.source.width, 24);
    QCOMPARE(old.source.seed, uint64_t(9));
    QCOMPARE(old.source.npy_noise_relative, 0.002);
    QCOMPARE(old.method, sp::core::Method::kDual);
    WriteAcquisitionSettings(old, st);
    QVERIFY(!st.contains(QStringLiteral("session/width")));
    QVERIFY(st.value(QStringLiteral("session/source")).toString().contains(QStringLiteral("\"npy\":\"/data/t.npy\"")));
    QCOMPARE(ReadAcquisitionSettings(st).source, old.source);
    st.setValue(QStringLiteral("session/source"), QStringLiteral("{\"width\": -3}"));  // not a source
    QCOMPARE(ReadAcquisitionSettings(st).source, SourceSpec());
  }

  void sessionShowsTheTensorOfEachLevel() {
    // The engine's copy of each level's tensor reaches the GUI thread as levelSnapshot, in
    // order, a level skipped (never repeated) when the GUI falls behind, all before finished().
    AcquisitionSession session;
    QSignalSpy finished(&session, &AcquisitionSession::finished);
    std::vector<int> levels;
    bool on_gui_thread = true;
    connect(&session, &AcquisitionSession::levelSnapshot, this,
            [&](int level, std::shared_ptr<const sp::core::HierarchicalTensor> t) {
              QVERIFY(t != nullptr);
              t->Validate();
              // The tensor after level l has nodes down to level l + 1 (the unresolved children).
              QVERIFY(int(CountNodesByLevel(*t).size()) <= level + 2);
              levels.push_back(level);
              on_gui_thread = on_gui_thread && QThread::currentThread() == qApp->thread();
            });
    sp::core::RunOptions o;
    QVERIFY(session.start(AcquisitionSource::Build(Groove16()), o));
    QVERIFY(finished.wait(120000));
    const auto outcome =
        finished.first().at(0).value<std::shared_ptr<const sp::core::RunOutcome>>();
    QVERIFY(outcome->run.result.complete);
    QVERIFY(on_gui_thread);
    QVERIFY(!levels.empty());
    QVERIFY(std::is_sorted(levels.begin(), levels.end()));
    QVERIFY(std::adjacent_find(levels.begin(), levels.end()) == levels.end());
    QVERIFY(levels.back() < int(outcome->run.result.levels.size()));
  }

  void unlitChildReachesTheEngine() {
    // The form's choice is the run's: at 13x11 the run then takes at most one pattern per ray.
    AcquisitionPanel panel;
    auto* combo = panel.findChild<QComboBox*>(QStringLiteral("unlitChildCombo"));
    QVERIFY(combo != nullptr);
    QCOMPARE(panel.runOptions().method.hierarchical.unlit_child, sp::core::UnlitChild::kNever);
    combo->setCurrentIndex(combo->findData(int(sp::core::UnlitChild::kWhenNeeded)));
    const sp::core::RunOptions o = panel.runOptions();
    QCOMPARE(o.method.hierarchical.unlit_child, sp::core::UnlitChild::kWhenNeeded);
    sp::core::SceneOptions so;
    so.width = 13;
    so.height = 11;
    sp::core::RunController run(
        std::make_unique<sp::core::VirtualLab>(sp::core::MakeScene("groove-textured", so),
                                               sp::core::CameraModelOptions{}, 1),
        o, {});
    run.Start();
    const auto outcome = run.Wait();
    QVERIFY2(outcome->error.empty(), outcome->error.c_str());
    const sp::core::AcquisitionResult& r = outcome->run.result;
    QVERIFY(r.complete);
    QVERIFY(r.patterns <= 13 * 11);
    QVERIFY(r.levels[1].derived_blocks > 0);
  }

  void runControllerRunsTheBaselinesAndCancelsThem() {
    const auto source = AcquisitionSource::Build(Groove16());
    for (sp::core::Method m : {sp::core::Method::kBrute, sp::core::Method::kLanczos}) {
      AcquisitionSession session;
      QSignalSpy finished(&session, &AcquisitionSession::finished);
      QSignalSpy levels(&session, &AcquisitionSession::levelFinished);
      QSignalSpy progressed(&session, &AcquisitionSession::progressed);
      sp::core::RunOptions o;
      o.method.method = m;
      o.method.lanczos.pattern_budget = 40;
      QVERIFY(session.start(source, o));
      QVERIFY(finished.wait(120000));
      const auto outcome =
          finished.first().at(0).value<std::shared_ptr<const sp::core::RunOutcome>>();
      QVERIFY2(outcome->error.empty(), outcome->error.c_str());
      QVERIFY(!outcome->cancelled);
      QVERIFY(levels.count() >= 1);
      QVERIFY(outcome->run.result.relit_error >= 0);
      QVERIFY(progressed.count() > 0);
      const auto last = progressed.last().at(0).value<sp::core::RunProgress>();
      QCOMPARE(last.patterns_so_far, outcome->run.result.patterns);
    }
    // Brute force cancelled through the capture tap: it stops and keeps nothing.
    AcquisitionSession session;
    QSignalSpy finished(&session, &AcquisitionSession::finished);
    QSignalSpy progressed(&session, &AcquisitionSession::progressed);
    sp::core::RunOptions o;
    o.method.method = sp::core::Method::kBrute;
    o.pace = 0.005;
    QVERIFY(session.start(source, o));
    QTRY_VERIFY_WITH_TIMEOUT(progressed.count() > 0, 30000);
    session.cancel();
    QVERIFY(finished.wait(30000));
    const auto outcome =
        finished.first().at(0).value<std::shared_ptr<const sp::core::RunOutcome>>();
    QVERIFY(outcome->cancelled);
    QVERIFY(outcome->run.result.patterns < 256);
  }

  void asymmetricTransportIsRefusedUnlessSymmetrized() {
    // The same check as the command line's (core::AsymmetryText at core::kSymmetryTolerance):
    // the worst pair of rays named, and the GUI's remedy.
    sp::core::DenseTransport t = sp::test::LabScene("groove-textured", 8, 8);
    t.channel[0](3, 40) += 0.01f;
    const std::string path = sp::test::ScratchDir("acquisition_panel") + "/asymmetric.npy";
    sp::core::WriteNpyTransport(path, t);
    SourceSpec s;
    s.kind = SourceKind::kNpy;
    s.npy_path = path;
    s.width = 8;
    s.height = 8;
    try {
      AcquisitionSource::Build(s);
      QFAIL("an asymmetric transport was accepted");
    } catch (const SourceError& e) {
      QCOMPARE(e.field(), std::string("symmetry"));
      const QString message = SourceForm::failureText(e);
      QVERIFY2(message.contains(QStringLiteral("is not symmetric: |T[40][3] - T[3][40]|")),
               e.what());
      QVERIFY2(message.contains(QStringLiteral("Tick \"Symmetrize\"")), qPrintable(message));
    }
    s.npy_symmetrize = true;
    const auto source = AcquisitionSource::Build(s);
    QVERIFY(source != nullptr);
  }

  // On devices the line under the form says what is measured, also once the scene (the live
  // preview's and the validation's) has been built after the devices were chosen.
  void theFormSaysWhatTheDevicesMeasure() {
    AcquisitionPanel panel;
    QSignalSpy ready(&panel, &AcquisitionPanel::sourceReady);
    DeviceChoice d;
    d.camera = QStringLiteral("virtual");
    panel.setDevices(d);
    panel.setSourceSpec(Groove16());
    panel.rebuildSource();
    QVERIFY(ready.wait(20000));
    const QString line = panel.findChild<SourceForm*>()->status();
    QVERIFY2(line.startsWith(QStringLiteral("Acquisitions run on the devices (camera virtual)")),
             qPrintable(line));
  }

  void badSceneSaysWhatIsWrong() {
    AcquisitionPanel panel;
    QSignalSpy failed(&panel, &AcquisitionPanel::sourceFailed);
    SourceSpec s = Groove16();
    s.kind = SourceKind::kNpy;
    s.npy_path = "/nonexistent/transport.npy";
    panel.setSourceSpec(s);
    panel.rebuildSource();
    QVERIFY(failed.wait(10000));
    QVERIFY(failed.first().at(0).toString().contains(QStringLiteral("transport.npy")));
  }
};

SP_UI_TEST_MAIN(TestAcquisitionPanel)
#include "test_acquisition_panel.moc"
