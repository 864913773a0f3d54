// The GUI's acquisitions are journaled: the main window, a process of its own
// (gui_run_process), is killed with SIGKILL part way through a run on the virtual lab; started
// again, it offers the interrupted run, resumes it from the frames on disk, and ends with the
// tensor that an uninterrupted run gives, bit for bit. A finished run's session is removed.

#include <QDir>
#include <QElapsedTimer>
#include <QFile>
#include <QProcess>
#include <QRegularExpression>
#include <csignal>

#include "tests/app/same_tensor.h"
#include "tests/test_main.h"

namespace {

QString Helper() {
  return QString::fromLocal8Bit(qgetenv("SP_BINARY_DIR")) + QStringLiteral("/tests/ui/gui_run_process");
}

// The main window's process with its data (the sessions) and settings under `home`.
void Prepare(QProcess& p, const QString& home) {
  QProcessEnvironment env = QProcessEnvironment::systemEnvironment();
  env.insert(QStringLiteral("XDG_DATA_HOME"), home + QStringLiteral("/data"));
  env.insert(QStringLiteral("XDG_CONFIG_HOME"), home + QStringLiteral("/config"));
  env.insert(QStringLiteral("QT_QPA_PLATFORM"), QStringLiteral("offscreen"));
  p.setProcessEnvironment(env);
  p.setProcessChannelMode(QProcess::MergedChannels);
}

QString SessionsOf(const QString& home) {
  return home + QStringLiteral("/data/symphoto/symphoto/sessions");
}

QStringList Sessions(const QString& home) {
  return QDir(SessionsOf(home)).entryList(QDir::Dirs | QDir::NoDotAndDotDot);
}

int64_t JournalLines(const QString& session) {
  QFile f(session + QStringLiteral("/journal.jsonl"));
  if (!f.open(QIODevice::ReadOnly)) return 0;
  return f.readAll().count('\n');
}

// Runs the window to the end of its run; returns its output, or fails the test.
QString RunToEnd(const QString& mode, const QString& home, const QString& out) {
  QProcess p;
  Prepare(p, home);
  p.start(Helper(), {mode, home + QStringLiteral("/settings.ini"), out});
  if (!p.waitForFinished(240000)) {
    p.kill();
    p.waitForFinished();
  }
  const QString text = QString::fromLocal8Bit(p.readAll());
  if (p.exitStatus() != QProcess::NormalExit || p.exitCode() != 0)
    qWarning("%s %s ended with %d:\n%s", qPrintable(Helper()), qPrintable(mode), p.exitCode(),
             qPrintable(text));
  return p.exitStatus() == QProcess::NormalExit && p.exitCode() == 0 ? text : QString();
}

int64_t Count(const QString& text, const char* key) {
  const QRegularExpressionMatch m =
      QRegularExpression(QString::fromLatin1(key) + QStringLiteral("=(\\d+)")).match(text);
  return m.hasMatch() ? m.captured(1).toLongLong() : -1;
}

}  // namespace

class TestGuiResume : public QObject {
  Q_OBJECT
 private slots:
  void killedWindowResumesToTheUninterruptedTensor() {
    const QString root = QString::fromStdString(sp::test::ScratchDir("ui_gui_resume"));
    QDir(root).removeRecursively();
    const QString reference_home = root + QStringLiteral("/reference");
    const QString home = root + QStringLiteral("/killed");
    QVERIFY(QDir().mkpath(reference_home) && QDir().mkpath(home));

    // Uninterrupted: the run ends, its tensor is saved, and its session is gone.
    const QString reference = root + QStringLiteral("/reference.h5");
    const QString done = RunToEnd(QStringLiteral("run"), reference_home, reference);
    QVERIFY2(!done.isEmpty(), "the uninterrupted run did not finish");
    QVERIFY2(done.contains(QStringLiteral("complete=1")), qPrintable(done));
    QCOMPARE(Count(done, "replayed"), int64_t(0));
    const int64_t total = Count(done, "captured");
    QVERIFY2(total > 100, qPrintable(done));
    QVERIFY2(Sessions(reference_home).isEmpty(), qPrintable(Sessions(reference_home).join(' ')));

    // Killed without warning once a third of the frames are on disk.
    QProcess p;
    Prepare(p, home);
    p.start(Helper(), {QStringLiteral("run"), home + QStringLiteral("/settings.ini"),
                       root + QStringLiteral("/killed.h5")});
    QVERIFY(p.waitForStarted());
    QElapsedTimer clock;
    clock.start();
    QString session;
    int64_t lines = 0;
    while (clock.elapsed() < 120000 && p.state() == QProcess::Running) {
      const QStringList s = Sessions(home);
      if (s.size() == 1) {
        session = SessionsOf(home) + QLatin1Char('/') + s.front();
        lines = JournalLines(session);
        if (lines >= total / 3) break;
      }
      QThread::msleep(5);
    }
    QVERIFY2(p.state() == QProcess::Running,
             qPrintable(QStringLiteral("the run ended before it could be killed:\n") +
                        QString::fromLocal8Bit(p.readAll())));
    ::kill(pid_t(p.processId()), SIGKILL);
    QVERIFY(p.waitForFinished(30000));
    QCOMPARE(p.exitStatus(), QProcess::CrashExit);
    QVERIFY(!QFile::exists(root + QStringLiteral("/killed.h5")));
    const int64_t kept = JournalLines(session);
    QVERIFY2(kept >= lines && kept < total, qPrintable(QString::number(kept)));
    QVERIFY(QFile::exists(session + QStringLiteral("/run.json")));
    qInfo("killed with %lld of %lld frames on disk", static_cast<long long>(kept),
          static_cast<long long>(total));

    // Started again: the window offers the run, resumes it, replays every frame kept.
    const QString resumed = root + QStringLiteral("/resumed.h5");
    const QString again = RunToEnd(QStringLiteral("resume"), home, resumed);
    QVERIFY2(!again.isEmpty(), "the resumed run did not finish");
    QVERIFY2(again.contains(QStringLiteral("complete=1")), qPrintable(again));
    QCOMPARE(Count(again, "replayed"), kept);
    QCOMPARE(Count(again, "replayed") + Count(again, "captured"), total);
    QVERIFY2(again.contains(QStringLiteral("session ") + session), qPrintable(again));
    QVERIFY2(Sessions(home).isEmpty(), qPrintable(Sessions(home).join(' ')));
    QVERIFY(sp::test::SameTensor(reference, resumed));
  }
};

SP_TEST_MAIN(TestGuiResume)
#include "test_gui_resume.moc"
