// A journaled acquisition whose session directory refuses writes: a full disk or a directory
// made read-only pauses it (the message names the directory and the error), nothing partial is
// left in the session, it continues once the directory takes frames again and ends with the
// uninterrupted run's tensor; Ctrl-C while paused stops cleanly and the same command resumes.
// Without --session, a tensor that cannot be written is said, exits non-zero and leaves no file.
//
// The disk is real where it can be: as root, a 4 MiB tmpfs is mounted under the scratch
// directory, filled with a file and remounted read-only. Without the right to mount (not root,
// or a container without CAP_SYS_ADMIN), the write faults come from the test hook
// SP_TEST_WRITE_FAULT (core/io/atomic_file.h), and a non-root run makes a directory unwritable
// with chmod. Nothing is skipped: every case runs one way or the other. SP_TEST_NO_MOUNT=1
// makes a root run take the hook's way too.

#include <QDirIterator>
#include <QElapsedTimer>
#include <QJsonDocument>
#include <QJsonObject>
#include <QProcess>
#include <QThread>
#include <fcntl.h>
#include <signal.h>
#include <sys/mount.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstring>
#include <mutex>
#include <thread>
#include <vector>

#include "core/engine/acquisition.h"
#include "core/engine/dense_measurement.h"
#include "core/io/capture_journal.h"
#include "core/io/tensor_file.h"
#include "core/lab/scene_transport.h"
#include "core/lab/scenes.h"
#include "tests/app/cli_run.h"
#include "tests/app/same_tensor.h"
#include "tests/test_main.h"

using namespace sp::core;

namespace {

QString Dir() { return QString::fromStdString(sp::test::ScratchDir("session_storage")); }
QString Control() { return Dir() + "/write-fault"; }  // the test hook's control file
QString RefTensor() { return Dir() + "/ref.h5"; }

constexpr char kSize[] = "size=4m";

QStringList Args(const QString& session, const QString& tensor, const QString& pace = "0.005") {
  QStringList a = {"acquire", "--scene", "groove-textured", "--size", "24x20", "--channels", "1",
                   "--seed", "5", "--tensor", tensor, "--quiet"};
  if (!session.isEmpty()) a << "--session" << session << "--pace" << pace;
  return a;
}

// The child has the test hook's variable (its control file exists only while a fault is
// injected) and SIGINT at its default even when this process ignores it.
void Setup(QProcess& p) {
  QProcessEnvironment env = QProcessEnvironment::systemEnvironment();
  env.insert("SP_TEST_WRITE_FAULT", Control());
  p.setProcessEnvironment(env);
  p.setChildProcessModifier([] {
    ::signal(SIGINT, SIG_DFL);
    ::signal(SIGTERM, SIG_DFL);
  });
}

void Inject(const QString& what) {
  QFile f(Control());
  QVERIFY(f.open(QIODevice::WriteOnly | QIODevice::Truncate));
  f.write(what.toUtf8());
}
void StopInjecting() { QFile::remove(Control()); }

// A small file system of its own (tmpfs) at `path` while it lives, when this process may mount.
class SmallDisk {
 public:
  explicit SmallDisk(const QString& path) : path_(path) {
    QDir().mkpath(path);
    ::umount2(path.toLocal8Bit().constData(), MNT_DETACH);  // from a run that did not clean up
    if (qEnvironmentVariableIsSet("SP_TEST_NO_MOUNT")) {  // to run the other way as root
      why_ = "SP_TEST_NO_MOUNT is set";
      return;
    }
    mounted_ = ::geteuid() == 0 && ::mount("tmpfs", path.toLocal8Bit().constData(), "tmpfs", 0, kSize) == 0;
    if (!mounted_) why_ = ::geteuid() == 0 ? QString("mount: ") + std::strerror(errno) : QString("not root");
  }
  ~SmallDisk() {
    if (mounted_) ::umount2(path_.toLocal8Bit().constData(), MNT_DETACH);
  }
  bool mounted() const { return mounted_; }
  const QString& why_not() const { return why_; }

  // Writes a file until the disk is full; true when it ended with ENOSPC.
  bool Fill() {
    const int fd = ::open((path_ + "/filler").toLocal8Bit().constData(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    if (fd < 0) return false;
    std::vector<char> block(4096, 'x');
    int err = 0;
    for (;;) {
      if (::write(fd, block.data(), block.size()) < 0) {
        err = errno;
        break;
      }
    }
    ::close(fd);
    return err == ENOSPC;
  }
  void Free() { QFile::remove(path_ + "/filler"); }
  // After Fill: frees `bytes` at the end of the filler, so that a write of more runs out midway.
  bool Leave(qint64 bytes) {
    QFile filler(path_ + "/filler");
    return filler.size() > bytes && filler.resize(filler.size() - bytes);
  }
  // A file system with a file open for writing cannot be made read-only (EBUSY): tried again
  // while a frame is being written.
  bool SetReadOnly(bool read_only) {
    const unsigned long flags = MS_REMOUNT | (read_only ? MS_RDONLY : 0);
    for (int i = 0; i < 200; ++i) {
      if (::mount("tmpfs", path_.toLocal8Bit().constData(), "tmpfs", flags, kSize) == 0) return true;
      if (errno != EBUSY) return false;
      QThread::msleep(5);
    }
    return false;
  }

 private:
  QString path_;
  bool mounted_ = false;
  QString why_;
};

// Reads the child's output until it contains `text`; false after `timeout_ms` or at its end.
bool WaitForOutput(QProcess& p, QString* out, const QString& text, int timeout_ms = 30000) {
  QElapsedTimer t;
  t.start();
  for (;;) {
    *out += QString::fromLocal8Bit(p.readAllStandardOutput());
    if (out->contains(text)) return true;
    if (t.elapsed() > timeout_ms || p.state() != QProcess::Running) return false;
    p.waitForReadyRead(100);
  }
}

int64_t JournalLines(const QString& session) {
  QFile f(session + "/journal.jsonl");
  if (!f.open(QIODevice::ReadOnly)) return 0;
  return f.readAll().count('\n');
}

void WaitForLines(QProcess& p, const QString& session, int64_t lines) {
  while (p.state() == QProcess::Running && JournalLines(session) < lines) QThread::msleep(5);
}

// Empty when the session holds whole frames and lines only: every journal line complete and
// numbered in order, exactly a value and a variance frame for each, no temporary file.
QString Inconsistency(const QString& session) {
  QFile f(session + "/journal.jsonl");
  if (!f.open(QIODevice::ReadOnly)) return "no journal";
  const QByteArray text = f.readAll();
  if (!text.isEmpty() && !text.endsWith('\n')) return "the journal ends in a partial line: " + text.right(80);
  const QList<QByteArray> lines = text.split('\n');
  for (int i = 0; i + 1 < lines.size(); ++i) {
    const QJsonDocument j = QJsonDocument::fromJson(lines[i]);
    if (!j.isObject() || j.object()["index"].toInt(-1) != i) return QString("journal line %1: %2").arg(i + 1).arg(lines[i]);
  }
  const int64_t n = lines.size() - 1;
  QStringList frames = QDir(session + "/frames").entryList(QDir::Files);
  if (frames.size() != 2 * n) return QString("%1 frame files for %2 journal lines").arg(frames.size()).arg(n);
  for (int64_t i = 0; i < n; ++i)
    for (const char* suffix : {".exr", "_var.exr"})
      if (!frames.contains(QString("%1%2").arg(i, 6, 10, QChar('0')).arg(suffix)))
        return QString("frame %1 has no %2 file").arg(i + 1).arg(suffix);
  for (QDirIterator it(session, QDir::Files, QDirIterator::Subdirectories); it.hasNext();)
    if (it.next().contains(".tmp-")) return "a temporary file is left: " + it.filePath();
  return QString();
}

// Starts the journaled acquisition of Args(session, out) and waits until 40 of its frames are
// journaled; false when it ended before that.
bool StartAndWaitForFrames(QProcess& p, const QString& session, const QString& out) {
  Setup(p);
  p.start(SP_CLI_PATH, Args(session, out));
  if (!p.waitForStarted()) return false;
  WaitForLines(p, session, 40);
  return p.state() == QProcess::Running;
}

// Empty when the paused run resumes ("takes frames again"), ends with exit code 0 and leaves
// the uninterrupted run's tensor at `out` and whole frames only in `session`; else what failed.
// `text` gathers the run's standard output.
QString EndsAsUninterrupted(QProcess& p, QString* text, const QString& session, const QString& out) {
  if (!WaitForOutput(p, text, "takes frames again")) return "no resume: " + *text;
  if (!p.waitForFinished(60000)) return "did not finish: " + *text;
  *text += QString::fromLocal8Bit(p.readAllStandardOutput());
  if (p.exitCode() != 0) return QString("exit code %1: ").arg(p.exitCode()) + *text + p.readAllStandardError();
  if (!sp::test::SameTensor(RefTensor(), out)) return "another tensor than the uninterrupted run's";
  return Inconsistency(session);
}


}  // namespace

class TestSessionStorage : public QObject {
  Q_OBJECT
 private slots:
  void initTestCase() {
    StopInjecting();
    const QString session = Dir() + "/uninterrupted";
    QDir(session).removeRecursively();
    QFile::remove(RefTensor());
    const sp::test::CliRun r = sp::test::RunCli(Args(session, RefTensor(), "0"), 120000);
    QVERIFY2(r.code == 0, qPrintable(r.out + r.err));
  }
  void cleanup() { StopInjecting(); }

  // The disk fills up mid-run: paused, naming the directory and the error; the session holds
  // whole frames only; space comes back: it continues and ends as the uninterrupted run.
  void diskFullPausesAndResumes() {
    SmallDisk disk(Dir() + "/full");
    const QString session = Dir() + "/full/session", out = Dir() + "/full.h5";
    QDir(session).removeRecursively();
    QFile::remove(out);
    qInfo("%s", disk.mounted() ? "a 4 MiB tmpfs, filled for real"
                               : qPrintable("the test hook (" + disk.why_not() + ")"));
    QProcess p;
    QVERIFY2(StartAndWaitForFrames(p, session, out), "the acquisition ended before the disk was full");
    if (disk.mounted())
      QVERIFY(disk.Fill());
    else
      Inject("ENOSPC /frames/");
    QString text;
    QVERIFY2(WaitForOutput(p, &text, "acquire: paused: session " + session + " cannot store frame "), qPrintable(text));
    QVERIFY2(text.contains("No space left on device"), qPrintable(text));
    QVERIFY2(text.contains("acquire: waiting for session " + session + " to take frames again (free space on its disk)"),
             qPrintable(text));
    // Paused: no frame is added, none is partial.
    const int64_t lines = JournalLines(session);
    QThread::msleep(1200);
    QCOMPARE(JournalLines(session), lines);
    QCOMPARE(p.state(), QProcess::Running);
    const QString bad = Inconsistency(session);
    QVERIFY2(bad.isEmpty(), qPrintable(bad));

    if (disk.mounted())
      disk.Free();
    else
      StopInjecting();
    const QString end = EndsAsUninterrupted(p, &text, session, out);
    QVERIFY2(end.isEmpty(), qPrintable(end));
    QVERIFY2(text.contains("acquire: session " + session + " takes frames again after "), qPrintable(text));
    QVERIFY2(text.contains("; continuing"), qPrintable(text));
    // Every frame in the journal was captured by this one run, none replayed.
    const QString counts = QString("0 frames replayed from disk, %1 captured").arg(JournalLines(session));
    QVERIFY2(text.contains(counts), qPrintable(counts + " in: " + text.right(600)));
  }

  // A journal line that fails half written (the hook writes half of it first) is cut back to
  // the last whole line while paused; the frame's files go with it.
  void partialJournalLineIsCutBack() {
    const QString session = Dir() + "/line", out = Dir() + "/line.h5";
    QDir(session).removeRecursively();
    QFile::remove(out);
    QProcess p;
    QVERIFY2(StartAndWaitForFrames(p, session, out), "the acquisition ended before the fault");
    Inject("EIO journal.jsonl");
    QString text;
    QVERIFY2(WaitForOutput(p, &text, "acquire: paused: session " + session + " cannot store frame "), qPrintable(text));
    QVERIFY2(text.contains(session + "/journal.jsonl: cannot append its line: Input/output error"), qPrintable(text));
    QVERIFY2(text.contains("(check the disk)"), qPrintable(text));
    QThread::msleep(300);
    const QString bad = Inconsistency(session);
    QVERIFY2(bad.isEmpty(), qPrintable(bad));
    StopInjecting();
    const QString end = EndsAsUninterrupted(p, &text, session, out);
    QVERIFY2(end.isEmpty(), qPrintable(end));
  }

  // The frames' directory becomes unwritable mid-run: as root (who ignores permissions) a
  // tmpfs mounted there is remounted read-only (the journal, open for appending, stays on the
  // parent file system: one with a file open for writing cannot be made read-only), chmod when
  // not root, the hook when neither is possible.
  void unwritableDirectoryPausesAndResumes() {
    const QString session = Dir() + "/ro", out = Dir() + "/ro.h5";
    ::umount2((session + "/frames").toLocal8Bit().constData(), MNT_DETACH);
    QDir(session).removeRecursively();
    QFile::remove(out);
    QDir().mkpath(session + "/frames");
    SmallDisk disk(session + "/frames");
    const bool root = ::geteuid() == 0;
    QProcess p;
    QVERIFY2(StartAndWaitForFrames(p, session, out), "the acquisition ended before the directory became unwritable");
    QString error;
    if (disk.mounted()) {
      QVERIFY(disk.SetReadOnly(true));
      error = "Read-only file system";
    } else if (!root) {
      QVERIFY(QFile::setPermissions(session + "/frames", QFile::ReadOwner | QFile::ExeOwner));
      error = "Permission denied";
    } else {
      Inject("EACCES /frames/");
      error = "Permission denied";
    }
    QString text;
    QVERIFY2(WaitForOutput(p, &text, "acquire: paused: session " + session), qPrintable(text));
    QVERIFY2(text.contains(error), qPrintable(text));
    QVERIFY2(text.contains(disk.mounted() ? "(remount its file system read-write)" : "(make the directory writable)"),
             qPrintable(text));
    QThread::msleep(300);
    if (disk.mounted()) {
      QVERIFY(disk.SetReadOnly(false));
    } else if (!root) {
      QVERIFY(QFile::setPermissions(session + "/frames", QFile::ReadOwner | QFile::WriteOwner | QFile::ExeOwner));
    } else {
      StopInjecting();
    }
    const QString bad = Inconsistency(session);
    QVERIFY2(bad.isEmpty(), qPrintable(bad));
    const QString end = EndsAsUninterrupted(p, &text, session, out);
    QVERIFY2(end.isEmpty(), qPrintable(end));
  }

  // Ctrl-C while paused for the disk: the wait ends at once, exit 130, the journal holds whole
  // frames; once there is space the same command replays them and ends as the uninterrupted run.
  void interruptWhilePausedStopsCleanly() {
    SmallDisk disk(Dir() + "/sigint");
    const QString session = Dir() + "/sigint/session", out = Dir() + "/sigint.h5";
    QDir(session).removeRecursively();
    QFile::remove(out);
    QProcess p;
    QVERIFY2(StartAndWaitForFrames(p, session, out), "the acquisition ended before the disk was full");
    if (disk.mounted())
      QVERIFY(disk.Fill());
    else
      Inject("ENOSPC");
    QString text;
    QVERIFY2(WaitForOutput(p, &text, "acquire: paused: "), qPrintable(text));
    QElapsedTimer t;
    t.start();
    ::kill(pid_t(p.processId()), SIGINT);
    QVERIFY(p.waitForFinished(10000));
    qInfo("stopped %lld ms after SIGINT", static_cast<long long>(t.elapsed()));
    QCOMPARE(int(p.exitStatus()), int(QProcess::NormalExit));
    QCOMPARE(p.exitCode(), 130);
    const QString err = QString::fromLocal8Bit(p.readAllStandardError());
    QVERIFY2(err.contains("acquire: interrupted; rerun the same command to resume"), qPrintable(err));
    QVERIFY(!QFile::exists(out));
    const QString bad = Inconsistency(session);
    QVERIFY2(bad.isEmpty(), qPrintable(bad));
    const int64_t on_disk = JournalLines(session);
    QVERIFY(on_disk >= 40);

    if (disk.mounted())
      disk.Free();
    else
      StopInjecting();
    const sp::test::CliRun r = sp::test::RunCli(Args(session, out, "0"), 60000, Setup);
    QVERIFY2(r.code == 0, qPrintable(r.out + r.err));
    QVERIFY2(r.out.contains(QString("%1 frames replayed from disk").arg(on_disk)), qPrintable(r.out));
    QVERIFY(sp::test::SameTensor(RefTensor(), out));
  }

  // The journal's interface, in process through the hook: without WaitOnStorageFaults a
  // refused frame is a StorageFault naming the directory and the errno; with it, the wait
  // gives up after give_up_after_s or ends on Cancel(), and the session holds no partial frame.
  void journalStorageFaultInterface() {
    qputenv("SP_TEST_WRITE_FAULT", Control().toLocal8Bit());
    SceneOptions so;
    so.width = so.height = 8;
    so.channels = 1;
    const DenseTransport t = ToDense(*MakeScene("groove-textured", so));
    DenseMeasurementOptions mo;
    mo.noise_sigma = 1e-4;
    const JournalIdentity id{"groove8", "storage", 8, 8, 1, 7};
    const QString dir = Dir() + "/api";
    const std::string d = dir.toStdString();
    QDir(dir).removeRecursively();
    Inject("ENOSPC /frames/");
    {
      DenseMeasurement m(t, mo);
      JournaledMeasurement j(m, d, id);
      try {
        Acquire(j, AcquisitionOptions{});
        QFAIL("no StorageFault");
      } catch (const StorageFault& e) {
        QCOMPARE(e.directory(), d);
        QCOMPARE(e.error(), ENOSPC);
        QVERIFY2(QString(e.what()).contains(dir + " cannot store frame 1: " + dir + "/frames/000000.exr"), e.what());
        QVERIFY2(QString(e.what()).contains("No space left on device"), e.what());
      }
      QVERIFY_THROWS_EXCEPTION(std::invalid_argument, j.WaitOnStorageFaults({0, -1, {}}));
    }
    QVERIFY(Inconsistency(dir).isEmpty());

    std::mutex mutex;
    std::vector<FaultEvent> events;
    auto record = [&](FaultEvent e, const StorageStatus& s) {
      std::lock_guard<std::mutex> lock(mutex);
      events.push_back(e);
      if (e == FaultEvent::kPaused && (s.directory != d || s.error != ENOSPC || s.capture != 0 || !s.waiting))
        events.push_back(FaultEvent::kGaveUp);  // a wrong status shows as a second give-up
    };
    {
      DenseMeasurement m(t, mo);
      JournaledMeasurement j(m, d, id);
      j.WaitOnStorageFaults({20, 0.2, record});
      QElapsedTimer timer;
      timer.start();
      QVERIFY_THROWS_EXCEPTION(StorageFault, Acquire(j, AcquisitionOptions{}));
      QVERIFY(timer.elapsed() >= 180);
      std::lock_guard<std::mutex> lock(mutex);
      QVERIFY(events.size() >= 3);
      QCOMPARE(events.front(), FaultEvent::kPaused);
      QCOMPARE(events.back(), FaultEvent::kGaveUp);
      QCOMPARE(std::count(events.begin(), events.end(), FaultEvent::kGaveUp), 1l);
      QVERIFY(j.storage_status().attempts >= 2);
      QVERIFY(!j.storage_status().waiting);
    }
    QVERIFY(Inconsistency(dir).isEmpty());
    events.clear();
    {
      DenseMeasurement m(t, mo);
      JournaledMeasurement j(m, d, id);
      j.WaitOnStorageFaults({20, -1, record});
      std::atomic<int> outcome{0};  // 1: cancelled, 2: something else
      std::thread engine([&] {
        try {
          Acquire(j, AcquisitionOptions{});
          outcome = 2;
        } catch (const AcquisitionCancelled&) {
          outcome = 1;
        } catch (...) {
          outcome = 2;
        }
      });
      QTRY_VERIFY_WITH_TIMEOUT(j.storage_status().waiting, 10000);
      j.Cancel();
      engine.join();
      QCOMPARE(outcome.load(), 1);
      QCOMPARE(events.back(), FaultEvent::kCancelled);
    }
    QVERIFY(Inconsistency(dir).isEmpty());
    qunsetenv("SP_TEST_WRITE_FAULT");
  }

  // Without --session, a tensor that cannot be written: exit 1, the message names the option,
  // the file and the error, and nothing is left at the path or beside it; also when the disk
  // fills during the write (the tensor is about 120 kB). HDF5 1.10 crashed at exit (SIGSEGV
  // in its library shutdown) after a file write of its own ran out of space midway.
  void tensorWriteFailsWithoutSession_data() {
    QTest::addColumn<qint64>("room");  // bytes left free on the small disk
    QTest::newRow("disk full") << qint64(0);
    QTest::newRow("disk fills during the write") << qint64(48 * 1024);
  }
  void tensorWriteFailsWithoutSession() {
    QFETCH(qint64, room);
    SmallDisk disk(Dir() + "/out");
    const QString dir = Dir() + "/out", out = dir + "/t.h5";
    QFile::remove(out);
    const bool root = ::geteuid() == 0;
    QString error = "No space left on device";
    if (disk.mounted()) {
      QVERIFY(disk.Fill());
      if (room > 0) QVERIFY(disk.Leave(room));
    } else if (!root) {
      QVERIFY(QFile::setPermissions(dir, QFile::ReadOwner | QFile::ExeOwner));
      error = "Permission denied";
    } else {
      Inject("ENOSPC .h5");
    }
    const sp::test::CliRun r = sp::test::RunCli(Args(QString(), out), 60000, Setup);
    if (disk.mounted()) disk.Free();
    if (!disk.mounted() && !root) QFile::setPermissions(dir, QFile::ReadOwner | QFile::WriteOwner | QFile::ExeOwner);
    QCOMPARE(r.code, 1);
    QVERIFY2(r.err.contains("--tensor " + out + ": "), qPrintable(r.err));
    QVERIFY2(r.err.contains(error), qPrintable(r.err));
    QVERIFY2(r.err.contains("nothing was written there and the acquisition is lost"), qPrintable(r.err));
    QVERIFY(!QFile::exists(out));
    QStringList left = QDir(dir).entryList(QDir::Files);
    left.removeAll("filler");
    QVERIFY2(left.isEmpty(), qPrintable(left.join(' ')));
  }
};

SP_TEST_MAIN(TestSessionStorage)
#include "test_session_storage.moc"
