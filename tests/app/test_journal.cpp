// The capture journal: an acquisition killed at random points resumes from its session
// directory without recapturing what is on disk, and ends with the same tensor as an
// uninterrupted run with the same seed.

#include <QProcess>
#include <QRandomGenerator>
#include <QThread>
#include <signal.h>

#include "core/io/tensor_file.h"
#include "tests/test_main.h"

using namespace sp::core;

namespace {

QString Dir() { return QString::fromStdString(sp::test::ScratchDir("journal")); }

int64_t JournalLines(const QString& session) {
  QFile f(session + "/journal.jsonl");
  if (!f.open(QIODevice::ReadOnly)) return 0;
  return f.readAll().count('\n');
}

QStringList Args(const QString& session, const QString& tensor) {
  QStringList a = {"acquire", "--scene", "groove-textured", "--size", "24x20", "--channels", "1",
                   "--seed", "5", "--tensor", tensor, "--quiet"};
  if (!session.isEmpty()) a << "--session" << session << "--pace" << "0.002";
  return a;
}

}  // namespace

class TestJournal : public QObject {
  Q_OBJECT
 private slots:
  void killedAndResumedEqualsUninterrupted() {
    const QString ref = Dir() + "/ref.h5", out = Dir() + "/resumed.h5", session = Dir() + "/session";
    const QString ref_session = Dir() + "/uninterrupted";
    QFile::remove(ref);
    QFile::remove(out);
    QDir(session).removeRecursively();
    QDir(ref_session).removeRecursively();
    // The uninterrupted run, journaled too (frames are stored and returned as float32).
    QCOMPARE(QProcess::execute(SP_CLI_PATH, Args(ref_session, ref)), 0);

    QRandomGenerator rng(sp::test::kSeed);
    int kills = 0;
    int64_t before = 0;
    for (int attempt = 0; attempt < 40 && kills < 5; ++attempt) {
      QProcess p;
      p.start(SP_CLI_PATH, Args(session, out));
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

    // Resume to the end.
    QProcess last;
    last.start(SP_CLI_PATH, Args(session, out));
    QVERIFY(last.waitForFinished(120000));
    QCOMPARE(last.exitCode(), 0);
    const QString report = QString::fromLocal8Bit(last.readAllStandardOutput());
    QVERIFY2(report.contains(QString("%1 frames replayed from disk").arg(before)), qPrintable(report));

    const HierarchicalTensor a = ReadTensorFile(ref.toStdString());
    const HierarchicalTensor b = ReadTensorFile(out.toStdString());
    QCOMPARE(b.nodes().size(), a.nodes().size());
    for (size_t i = 0; i < a.nodes().size(); ++i) {
      QCOMPARE(int(b.nodes()[i].kind), int(a.nodes()[i].kind));
      QCOMPARE(b.nodes()[i].a, a.nodes()[i].a);
      QCOMPARE(b.nodes()[i].b, a.nodes()[i].b);
    }
    QVERIFY(a.factors() == b.factors());
  }

  void refusesAnotherSetup() {
    const QString session = Dir() + "/other";
    QDir(session).removeRecursively();
    QStringList a = {"acquire", "--scene", "plane", "--size", "8x8", "--session", session, "--quiet"};
    QCOMPARE(QProcess::execute(SP_CLI_PATH, a), 0);
    QProcess p;
    p.start(SP_CLI_PATH, {"acquire", "--scene", "plane", "--size", "8x8", "--tolerance", "0.3", "--session", session});
    QVERIFY(p.waitForFinished());
    QVERIFY(p.exitCode() != 0);
    const QString err = QString::fromLocal8Bit(p.readAllStandardError());
    QVERIFY2(err.contains("was started as") && err.contains("tolerance=0.3"), qPrintable(err));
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
};

SP_TEST_MAIN(TestJournal)
#include "test_journal.moc"
