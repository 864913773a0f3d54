// The capture journal: an acquisition killed at random points resumes from its session
// directory without recapturing what is on disk, and ends with the same tensor and the same
// capture time as an uninterrupted run with the same seed. A session is used by one process at
// a time; Ctrl-C and SIGTERM stop after the capture in progress; a session started with other
// options is refused naming them; acquire refuses contradictory options before any work.

#include <QJsonArray>
#include <QJsonDocument>
#include <QJsonObject>
#include <QProcess>
#include <QRandomGenerator>
#include <QThread>
#include <signal.h>

#include <cmath>

#include "core/io/image_file.h"
#include "core/io/tensor_file.h"
#include "tests/app/cli_run.h"
#include "tests/app/same_tensor.h"
#include "tests/test_main.h"

using namespace sp::core;

namespace {

QString Dir() { return QString::fromStdString(sp::test::ScratchDir("journal")); }

int64_t JournalLines(const QString& session) {
  QFile f(session + "/journal.jsonl");
  if (!f.open(QIODevice::ReadOnly)) return 0;
  return f.readAll().count('\n');
}

QStringList Args(const QString& session, const QString& tensor, const QString& json = QString()) {
  QStringList a = {"acquire", "--scene", "groove-textured", "--size", "24x20", "--channels", "1",
                   "--seed", "5", "--tensor", tensor, "--quiet"};
  if (!json.isEmpty()) a << "--json" << json;
  if (!session.isEmpty()) a << "--session" << session << "--pace" << "0.002";
  return a;
}

using Run = sp::test::CliRun;

Run Cli(const QStringList& args) { return sp::test::RunCli(args, 120000); }

// The child gets SIGINT and SIGTERM at their defaults even when this process runs with them
// ignored (a background job): acquire leaves an ignored signal ignored.
void DefaultSignals(QProcess& p) {
  p.setChildProcessModifier([] {
    ::signal(SIGINT, SIG_DFL);
    ::signal(SIGTERM, SIG_DFL);
  });
}

QJsonObject ReadJson(const QString& path) {
  QFile f(path);
  if (!f.open(QIODevice::ReadOnly)) return {};
  return QJsonDocument::fromJson(f.readAll()).object();
}


// Empty when the reports' capture times (total and per level) are exactly equal, else what differs.
QString CaptureTimeDifference(const QJsonObject& a, const QJsonObject& b) {
  if (a["capture_s"].toDouble() != b["capture_s"].toDouble() || !a.contains("capture_s"))
    return QString("capture_s %1 against %2").arg(a["capture_s"].toDouble(), 0, 'g', 17).arg(b["capture_s"].toDouble(), 0, 'g', 17);
  const QJsonArray la = a["levels"].toArray(), lb = b["levels"].toArray();
  if (la.size() != lb.size()) return QString("%1 levels against %2").arg(la.size()).arg(lb.size());
  for (int i = 0; i < la.size(); ++i) {
    const double x = la[i].toObject()["capture_s"].toDouble(), y = lb[i].toObject()["capture_s"].toDouble();
    if (x != y) return QString("level %1: capture_s %2 against %3").arg(i).arg(x, 0, 'g', 17).arg(y, 0, 'g', 17);
  }
  return QString();
}

// The uninterrupted, journaled run every resumed one is compared with.
QString RefTensor() { return Dir() + "/ref.h5"; }
QString RefJson() { return Dir() + "/ref.json"; }

}  // namespace

class TestJournal : public QObject {
  Q_OBJECT
 private slots:
  void initTestCase() {
    const QString ref_session = Dir() + "/uninterrupted";
    QFile::remove(RefTensor());
    QFile::remove(RefJson());
    QDir(ref_session).removeRecursively();
    // The uninterrupted run, journaled too (frames are stored and returned as float32).
    const Run r = Cli(Args(ref_session, RefTensor(), RefJson()));
    QVERIFY2(r.code == 0, qPrintable(r.out + r.err));
    QVERIFY(ReadJson(RefJson())["capture_s"].toDouble() > 0);
  }

  void killedAndResumedEqualsUninterrupted() {
    const QString out = Dir() + "/resumed.h5", json = Dir() + "/resumed.json", session = Dir() + "/session";
    QFile::remove(out);
    QFile::remove(json);
    QDir(session).removeRecursively();

    QRandomGenerator rng(sp::test::kSeed);
    int kills = 0;
    int64_t before = 0;
    for (int attempt = 0; attempt < 40 && kills < 5; ++attempt) {
      QProcess p;
      p.start(SP_CLI_PATH, Args(session, out, json));
      QVERIFY(p.waitForStarted());
      // Let it capture a random number of new frames, then kill it without warning.
      const int64_t target = before + 5 + rng.bounded(25);
      while (p.state() == QProcess::Running && JournalLines(session) < target) QThread::msleep(2);
      if (p.state() != QProcess::Running) {
        p.waitForFinished();
        break;  // it finished before the target: the acquisition is complete
      }
      ::kill(pid_t(p.processId()), SIGKILL);
      p.waitForFinished();
      ++kills;
      const int64_t after = JournalLines(session);
      QVERIFY2(after >= before, "frames on disk were lost");
      before = after;
    }
    QVERIFY2(kills >= 5, qPrintable(QString("only %1 interruptions before the end").arg(kills)));
    QVERIFY(!QFile::exists(out));  // killed runs never wrote a partial tensor
    QVERIFY(!QFile::exists(json));

    // Resume to the end.
    const Run last = Cli(Args(session, out, json));
    QCOMPARE(last.code, 0);
    QVERIFY2(last.out.contains(QString("%1 frames replayed from disk").arg(before)), qPrintable(last.out));
    QVERIFY(sp::test::SameTensor(RefTensor(), out));
    // Each resume took the virtual lab's black-level frames again; they are counted once.
    const QString differs = CaptureTimeDifference(ReadJson(json), ReadJson(RefJson()));
    QVERIFY2(differs.isEmpty(), qPrintable(differs));
  }

  void interruptedBySignalResumes_data() {
    QTest::addColumn<int>("signal");
    QTest::addColumn<int>("exit_code");
    QTest::newRow("SIGINT (Ctrl-C)") << int(SIGINT) << 130;
    QTest::newRow("SIGTERM") << int(SIGTERM) << 143;
  }

  void interruptedBySignalResumes() {
    QFETCH(int, signal);
    QFETCH(int, exit_code);
    const QString tag = QString::number(signal);
    const QString session = Dir() + "/signal" + tag, out = Dir() + "/signal" + tag + ".h5";
    const QString json = Dir() + "/signal" + tag + ".json";
    QDir(session).removeRecursively();
    QFile::remove(out);
    QFile::remove(json);

    QProcess p;
    DefaultSignals(p);
    p.start(SP_CLI_PATH, Args(session, out, json));
    QVERIFY(p.waitForStarted());
    while (p.state() == QProcess::Running && JournalLines(session) < 12) QThread::msleep(2);
    QVERIFY2(p.state() == QProcess::Running, "the acquisition ended before the signal");
    ::kill(pid_t(p.processId()), signal);
    QVERIFY(p.waitForFinished(60000));
    QCOMPARE(int(p.exitStatus()), int(QProcess::NormalExit));  // it handled the signal
    QCOMPARE(p.exitCode(), exit_code);
    const QString err = QString::fromLocal8Bit(p.readAllStandardError());
    QVERIFY2(err.contains("acquire: interrupted; rerun the same command to resume"), qPrintable(err));
    QVERIFY(!QFile::exists(out));
    QVERIFY(!QFile::exists(json));
    const int64_t on_disk = JournalLines(session);
    QVERIFY(on_disk >= 12);

    // The same command resumes from every frame on disk and ends as the uninterrupted run.
    const Run resumed = Cli(Args(session, out, json));
    QVERIFY2(resumed.code == 0, qPrintable(resumed.out + resumed.err));
    QVERIFY2(resumed.out.contains(QString("session %1: %2 frames replayed from disk").arg(session).arg(on_disk)),
             qPrintable(resumed.out));
    QVERIFY(sp::test::SameTensor(RefTensor(), out));
    const QString differs = CaptureTimeDifference(ReadJson(json), ReadJson(RefJson()));
    QVERIFY2(differs.isEmpty(), qPrintable(differs));
  }

  void damagedSessionIsRecapturedNotCrashed_data() {
    QTest::addColumn<QString>("damage");
    QTest::newRow("field name of the first line") << "field";
    QTest::newRow("a line that is not JSON") << "line";
    QTest::newRow("a frame that is not EXR") << "frame";
    QTest::newRow("a variance frame cut short") << "variance";
    QTest::newRow("a frame whose pixels were changed") << "pixels";
  }
  void damagedSessionIsRecapturedNotCrashed() {
    // A session damaged on disk resumes: what cannot be replayed is captured again, and the
    // tensor is the uninterrupted run's. Never a crash.
    QFETCH(QString, damage);
    const QString session = Dir() + "/damaged", out = Dir() + "/damaged.h5";
    QDir(session).removeRecursively();
    QFile::remove(out);
    QCOMPARE(QProcess::execute(SP_CLI_PATH, Args(session, out)), 0);
    QFile::remove(out);
    const int64_t lines = JournalLines(session);
    QVERIFY(lines > 20);
    QFile journal(session + "/journal.jsonl");
    QVERIFY(journal.open(QIODevice::ReadOnly));
    QList<QByteArray> text = journal.readAll().split('\n');
    journal.close();
    if (damage == "field") text[0].replace("\"seconds\"", "\"secunds\"");
    if (damage == "line") text[10] = "{\"index\": 10, \"key\": ";
    if (damage == "field" || damage == "line") {
      QVERIFY(journal.open(QIODevice::WriteOnly | QIODevice::Truncate));
      journal.write(text.join('\n'));
      journal.close();
    }
    if (damage == "frame" || damage == "variance") {
      QFile frame(session + (damage == "frame" ? "/frames/000012.exr" : "/frames/000012_var.exr"));
      QVERIFY(frame.open(QIODevice::ReadWrite));
      if (damage == "frame") frame.write("not an EXR file at all");
      else frame.resize(frame.size() / 2);
      frame.close();
    }
    if (damage == "pixels") {
      // Still a valid EXR of the right size, with finite values: only the digest can tell.
      const std::string path = (session + "/frames/000012.exr").toStdString();
      sp::core::ImageFile f = sp::core::ReadImageFile(path);
      f.pixels(f.pixels.rows() / 2, 0) += 0.25;
      sp::core::WriteExr(path, f);
    }
    const Run r = Cli(Args(session, out));
    QVERIFY2(r.code == 0, qPrintable(QString("exit %1: %2").arg(r.code).arg(r.err)));
    QVERIFY(sp::test::SameTensor(RefTensor(), out));
    if (damage == "frame" || damage == "variance" || damage == "pixels")
      QVERIFY2(r.err.contains("frame 13") && r.err.contains("captured again"), qPrintable(r.err));
    QCOMPARE(JournalLines(session), lines);  // one line per frame again, nothing twice
  }

  void journaledAgreesWithAPlainRun() {
    // Frames are journaled as float32 and every journaled capture, live or replayed, is returned
    // as stored: a journaled run equals a resumed one bit for bit, and a run without --session
    // up to that rounding. Here the decisions are the same and the factors within 1e-6.
    const QString plain = Dir() + "/plain.h5";
    QFile::remove(plain);
    const Run r = Cli(Args(QString(), plain));
    QVERIFY2(r.code == 0, qPrintable(r.err));
    const HierarchicalTensor a = ReadTensorFile(plain.toStdString());
    const HierarchicalTensor b = ReadTensorFile(RefTensor().toStdString());
    QCOMPARE(a.nodes().size(), b.nodes().size());
    for (size_t i = 0; i < a.nodes().size(); ++i) {
      QVERIFY(a.nodes()[i].kind == b.nodes()[i].kind);
      QVERIFY(a.nodes()[i].a == b.nodes()[i].a && a.nodes()[i].b == b.nodes()[i].b);
    }
    QCOMPARE(a.factors().size(), b.factors().size());
    double worst = 0, scale = 0;
    for (size_t k = 0; k < a.factors().size(); ++k) {
      worst = std::max(worst, double(std::abs(a.factors()[k] - b.factors()[k])));
      scale = std::max(scale, double(std::abs(b.factors()[k])));
    }
    qInfo("plain against journaled: largest factor difference %.3g of the largest factor", worst / scale);
    QVERIFY(scale > 0);
    QVERIFY2(worst <= 1e-6 * scale, qPrintable(QString::number(worst / scale)));
  }

  void calibratedRunResumesWithItsCaptureTimes() {
    // Through a calibration the first capture also carries the black-level frames: a resumed
    // run reports the uninterrupted run's capture times, as on the plain virtual lab.
    const QString calib = Dir() + "/cal28.json";
    if (!QFile::exists(calib))
      QCOMPARE(Cli({"calibrate", "--size", "28x28", "--out", calib}).code, 0);
    auto args = [&](const QString& session, const QString& tensor, const QString& json) {
      return QStringList{"acquire", "--scene", "lightfield-3x3", "--calibration", calib, "--max-levels", "4",
                         "--validate", "0", "--tensor", tensor, "--json", json, "--quiet",
                         "--session", session, "--pace", "0.002"};
    };
    const QString ref_session = Dir() + "/cal_ref", ref = Dir() + "/cal_ref.h5", ref_json = Dir() + "/cal_ref.json";
    const QString session = Dir() + "/cal_resumed", out = Dir() + "/cal_resumed.h5", json = Dir() + "/cal_resumed.json";
    for (const QString& d : {ref_session, session}) QDir(d).removeRecursively();
    for (const QString& f : {ref, ref_json, out, json}) QFile::remove(f);
    const Run r = Cli(args(ref_session, ref, ref_json));
    QVERIFY2(r.code == 0, qPrintable(r.err));

    QProcess p;
    DefaultSignals(p);
    p.start(SP_CLI_PATH, args(session, out, json));
    QVERIFY(p.waitForStarted());
    while (p.state() == QProcess::Running && JournalLines(session) < 8) QThread::msleep(2);
    QVERIFY2(p.state() == QProcess::Running, "the acquisition ended before the signal");
    ::kill(pid_t(p.processId()), SIGINT);
    QVERIFY(p.waitForFinished(60000));
    QCOMPARE(p.exitCode(), 130);
    const Run resumed = Cli(args(session, out, json));
    QVERIFY2(resumed.code == 0, qPrintable(resumed.err));
    // The mirror rig draws its noise as a stream, so the frames captured after the resume have
    // other noise than the uninterrupted run's (as on a real rig): the tensor is equal in
    // distribution, not bit for bit, and so are the exposures they plan: the capture time
    // agrees within 0.5%, where the black-level frames counted twice were 3% (about 25 s).
    QVERIFY(QFile::exists(out));
    const double a = ReadJson(json)["capture_s"].toDouble(), b = ReadJson(ref_json)["capture_s"].toDouble();
    qInfo("calibrated 28x28, resumed against uninterrupted: capture_s %.2f against %.2f (%.3f%%)", a, b,
          100 * std::abs(a - b) / b);
    QVERIFY2(b > 0 && std::abs(a - b) <= 0.005 * b, qPrintable(QString("capture_s %1 against %2").arg(a).arg(b)));
  }

  void interruptedWithoutSessionWritesNothing() {
    const QString out = Dir() + "/nosession.h5", json = Dir() + "/nosession.json";
    QFile::remove(out);
    QFile::remove(json);
    QProcess p;
    DefaultSignals(p);
    // Not quiet: the first level's line says the acquisition is under way.
    p.start(SP_CLI_PATH, {"acquire", "--scene", "groove-textured", "--size", "24x20", "--channels", "1", "--seed",
                          "5", "--pace", "0.002", "--tensor", out, "--json", json});
    QVERIFY(p.waitForStarted());
    QByteArray stdout_text;
    while (p.state() == QProcess::Running && !stdout_text.contains("level  1:")) {
      p.waitForReadyRead(20);
      stdout_text += p.readAllStandardOutput();
    }
    QVERIFY2(p.state() == QProcess::Running, "the acquisition ended before the signal");
    ::kill(pid_t(p.processId()), SIGINT);
    QVERIFY(p.waitForFinished(60000));
    QCOMPARE(int(p.exitStatus()), int(QProcess::NormalExit));
    QCOMPARE(p.exitCode(), 130);
    const QString err = QString::fromLocal8Bit(p.readAllStandardError());
    QVERIFY2(err.contains("acquire: interrupted; nothing was written (give --session DIR to make a run resumable)"),
             qPrintable(err));
    QVERIFY(!QFile::exists(out));
    QVERIFY(!QFile::exists(json));
  }

  void secondProcessOnASessionIsRefused() {
    const QString session = Dir() + "/shared", out = Dir() + "/shared.h5";
    const QString out2 = Dir() + "/shared2.h5", json2 = Dir() + "/shared2.json";
    QDir(session).removeRecursively();
    QFile::remove(out);
    QFile::remove(out2);
    QFile::remove(json2);
    QProcess first;
    QStringList slow = Args(session, out);
    slow[slow.indexOf("--pace") + 1] = "0.01";  // seconds of captures left when the second one starts
    first.start(SP_CLI_PATH, slow);
    QVERIFY(first.waitForStarted());
    while (first.state() == QProcess::Running && JournalLines(session) < 3) QThread::msleep(2);
    QVERIFY2(first.state() == QProcess::Running, "the first acquisition ended too soon");

    const Run second = Cli(Args(session, out2, json2));
    QVERIFY(second.code != 0);
    const QString want = QString("session %1 is in use by process %2; wait for it to finish or give another "
                                 "--session directory")
                             .arg(session)
                             .arg(first.processId());
    QVERIFY2(second.err.contains(want), qPrintable(second.err));
    QVERIFY(!QFile::exists(out2));
    QVERIFY(!QFile::exists(json2));

    // The first one was not disturbed: it ends with the uninterrupted run's tensor, and its
    // journal has every index once, in order.
    QVERIFY(first.waitForFinished(120000));
    QCOMPARE(first.exitCode(), 0);
    QVERIFY(sp::test::SameTensor(RefTensor(), out));
    QFile f(session + "/journal.jsonl");
    QVERIFY(f.open(QIODevice::ReadOnly));
    int64_t index = 0;
    for (const QByteArray& line : f.readAll().split('\n')) {
      if (line.isEmpty()) continue;
      QCOMPARE(int64_t(QJsonDocument::fromJson(line).object()["index"].toInteger()), index);
      ++index;
    }
    QVERIFY(index > 3);
    // Released at the end: the next run resumes (and replays everything).
    const Run again = Cli(Args(session, out2));
    QVERIFY2(again.code == 0, qPrintable(again.err));
    QVERIFY2(again.out.contains(QString("%1 frames replayed from disk, 0 captured").arg(index)), qPrintable(again.out));
  }

  void refusesAnotherSetup_data() {
    QTest::addColumn<QStringList>("change");
    QTest::addColumn<QString>("message");
    const QString s = "session " + Dir() + "/other";
    QTest::newRow("tolerance") << QStringList{"--tolerance", "0.3"}
                               << s + " was started with --tolerance 0.25; this run has --tolerance 0.3: rerun with "
                                      "--tolerance 0.25, or give another --session directory";
    QTest::newRow("seed") << QStringList{"--seed", "9"}
                          << s + " was started with --seed 1; this run has --seed 9: rerun with --seed 1, or give "
                                 "another --session directory";
    QTest::newRow("size and method")
        << QStringList{"--size", "8x6", "--method", "dual"}
        << s + " was started with --size 8x8 and --method symmetric; this run has --size 8x6 and --method dual: "
               "rerun with --size 8x8 and --method symmetric, or give another --session directory";
    QTest::newRow("three and a flag")
        << QStringList{"--seed", "3", "--tolerance", "0.1", "--max-levels", "2", "--count-only"}
        << s + " was started with --seed 1, --tolerance 0.25 and --max-levels -1, and without --count-only; this run "
               "has --seed 3, --tolerance 0.1, --max-levels 2 and --count-only: rerun with --seed 1, --tolerance 0.25 "
               "and --max-levels -1, and without --count-only, or give another --session directory";
    QTest::newRow("a flag") << QStringList{"--count-only"}
                            << s + " was started without --count-only; this run has --count-only: rerun without "
                                   "--count-only, or give another --session directory";
    QTest::newRow("scene") << QStringList{"--scene", "groove-white"}
                           << s + " was started with --scene plane; this run has --scene groove-white: rerun with "
                                  "--scene plane, or give another --session directory";
  }

  void refusesAnotherSetup() {
    QFETCH(QStringList, change);
    QFETCH(QString, message);
    const QString session = Dir() + "/other", tensor = Dir() + "/other.h5", json = Dir() + "/other.json";
    const QStringList a = {"acquire", "--scene", "plane", "--size", "8x8", "--session", session, "--quiet"};
    if (!other_started_) {
      QDir(session).removeRecursively();
      QCOMPARE(Cli(a).code, 0);
      other_started_ = true;
    }
    QFile::remove(tensor);
    QFile::remove(json);
    QStringList b = QStringList(a) << "--tensor" << tensor << "--json" << json;
    for (int i = 0; i < change.size(); ++i) {
      const int at = b.indexOf(change[i]);
      const bool valued = i + 1 < change.size() && !change[i + 1].startsWith("--");
      if (at >= 0 && valued)
        b[at + 1] = change[i + 1];
      else
        b << change[i] << (valued ? QStringList{change[i + 1]} : QStringList{});
      if (valued) ++i;
    }
    const Run r = Cli(b);
    QVERIFY(r.code != 0);
    QVERIFY2(r.err.contains(message), qPrintable(r.err));
    QVERIFY(!QFile::exists(tensor));
    QVERIFY(!QFile::exists(json));
  }

  void truncatedJournalLineIsRecaptured() {
    const QString session = Dir() + "/cut", t1 = Dir() + "/cut1.h5", t2 = Dir() + "/cut2.h5";
    QDir(session).removeRecursively();
    QStringList a = {"acquire", "--scene", "plane", "--size", "8x8", "--session", session, "--quiet"};
    QCOMPARE(QProcess::execute(SP_CLI_PATH, QStringList(a) << "--tensor" << t1), 0);
    // Cut the journal in the middle of its last line, as a crash during the append would.
    QFile f(session + "/journal.jsonl");
    QVERIFY(f.open(QIODevice::ReadWrite));
    const QByteArray all = f.readAll();
    const int64_t lines = all.count('\n');
    QVERIFY(f.resize(all.size() - 7));
    f.close();
    QProcess p;
    p.start(SP_CLI_PATH, QStringList(a) << "--tensor" << t2);
    QVERIFY(p.waitForFinished());
    QCOMPARE(p.exitCode(), 0);
    const QString out = QString::fromLocal8Bit(p.readAllStandardOutput());
    QVERIFY2(out.contains(QString("%1 frames replayed from disk, 1 captured").arg(lines - 1)), qPrintable(out));
    QVERIFY(ReadTensorFile(t1.toStdString()).factors() == ReadTensorFile(t2.toStdString()).factors());
  }

  void refusesContradictoryOptions_data() {
    QTest::addColumn<QStringList>("options");
    QTest::addColumn<QString>("message");
    QTest::newRow("negative symmetry tolerance")
        << QStringList{"--symmetry-tolerance", "-1"}
        << "--symmetry-tolerance -1: give a finite value >= 0, the largest accepted |T_ij - T_ji| relative to max |T|";
    QTest::newRow("both noise levels")
        << QStringList{"--noise-sigma", "0.01", "--noise-relative", "0.001"}
        << "--noise-sigma and --noise-relative: give one, the noise's standard deviation in units of T "
           "(--noise-sigma S) or as a fraction of the brightest floodlit pixel (--noise-relative F)";
    QTest::newRow("rms test without its threshold")
        << QStringList{"--test", "rms"} << "--test rms needs --rms-threshold T, the accepted RMS misfit in units of T";
    QTest::newRow("rms test with threshold 0")
        << QStringList{"--test", "rms", "--rms-threshold", "0"}
        << "--rms-threshold 0: the RMS test needs a threshold > 0 (the accepted RMS misfit, in units of T)";
    QTest::newRow("rms threshold with the noise-aware test")
        << QStringList{"--rms-threshold", "0.01"}
        << "--rms-threshold applies to --test rms; the noise-aware test accepts a misfit relative to the signal, "
           "set by --tolerance";
  }

  void refusesContradictoryOptions() {
    QFETCH(QStringList, options);
    QFETCH(QString, message);
    const QString tensor = Dir() + "/refused.h5", json = Dir() + "/refused.json", session = Dir() + "/refused";
    QFile::remove(tensor);
    QFile::remove(json);
    QDir(session).removeRecursively();
    const Run r = Cli(QStringList{"acquire", "--scene", "plane", "--size", "8x8", "--tensor", tensor, "--json", json,
                                  "--session", session}
                      << options);
    QVERIFY(r.code != 0);
    QVERIFY2(r.err.contains(message), qPrintable(r.err));
    QVERIFY(!QFile::exists(tensor));
    QVERIFY(!QFile::exists(json));
    QVERIFY(!QDir(session).exists());  // refused before the session is touched
  }

  void quietPrintsOnlyTheSummary() {
    const QString npy = Dir() + "/quiet.npy", session = Dir() + "/quiet";
    QDir(session).removeRecursively();
    const Run e = Cli({"export-scene", "--scene", "groove-white", "--size", "8x8", "--channels", "1", "--out", npy});
    QVERIFY2(e.code == 0, qPrintable(e.err));
    const QStringList a = {"acquire", "--scene", npy, "--size", "8x8", "--noise-relative", "1e-4", "--session", session};
    // Without --quiet: the noise level, the session, the levels, the summary.
    const Run loud = Cli(a);
    QVERIFY2(loud.code == 0, qPrintable(loud.err));
    QVERIFY2(loud.out.contains("noise sigma ") && loud.out.contains("session " + session + ": new"),
             qPrintable(loud.out));
    QVERIFY(loud.out.contains("level  0:"));
    // With it: the summary, the validation and the session's count only.
    QDir(session).removeRecursively();
    const Run quiet = Cli(QStringList(a) << "--quiet");
    QVERIFY2(quiet.code == 0, qPrintable(quiet.err));
    QVERIFY2(quiet.out.startsWith("8x8 rays, symmetric: "), qPrintable(quiet.out));
    QVERIFY2(!quiet.out.contains("noise sigma") && !quiet.out.contains(": new;") && !quiet.out.contains("level "),
             qPrintable(quiet.out));
    QVERIFY2(quiet.out.contains("session " + session + ": 0 frames replayed from disk"), qPrintable(quiet.out));
  }

 private:
  bool other_started_ = false;  // refusesAnotherSetup's session exists
};

SP_TEST_MAIN(TestJournal)
#include "test_journal.moc"
