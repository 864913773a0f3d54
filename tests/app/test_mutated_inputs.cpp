// symphoto-cli from outside, on files damaged at random: every file it reads (.npy transports,
// tensors, PNG and EXR patterns, calibrations with their maps, session journals and frames) is
// mutated with a seeded generator (bits flipped, bytes overwritten, cut short, chunks repeated,
// numbers replaced by extreme ones), and each run must end by itself within its time, without a
// signal, either succeeding or refusing with a message; a refused run leaves no output behind,
// and a damaged session that is captured again from the damage gives the uninterrupted tensor.

#include <QCryptographicHash>
#include <QDir>
#include <QFile>
#include <QFileInfo>
#include <QtTest>
#include <random>

#include "tests/app/cli_run.h"
#include "tests/app/same_tensor.h"
#include "tests/test_main.h"

namespace {

constexpr int kTimeoutMs = 120000;

QString Dir() { return QString::fromStdString(sp::test::ScratchDir("mutated_inputs")); }

QString FreshDir(const QString& name) {
  QDir d(Dir() + "/" + name);
  d.removeRecursively();
  QDir().mkpath(d.path());
  return d.path();
}

QByteArray Read(const QString& path) {
  QFile f(path);
  return f.open(QIODevice::ReadOnly) ? f.readAll() : QByteArray();
}

void Write(const QString& path, const QByteArray& bytes) {
  QFile f(path);
  QVERIFY2(f.open(QIODevice::WriteOnly | QIODevice::Truncate), qPrintable(path));
  QVERIFY(f.write(bytes) == bytes.size());
}

QStringList Files(const QString& dir) {
  return QDir(dir).entryList(QDir::Files | QDir::NoDotAndDotDot, QDir::Name);
}

// One random mutation of `in`; what it did goes to `what` (for the failure message).
QByteArray Mutate(QByteArray in, std::mt19937& rng, QString* what) {
  auto pick = [&rng](qsizetype n) { return qsizetype(std::uniform_int_distribution<qsizetype>(0, n - 1)(rng)); };
  if (in.isEmpty()) in = QByteArray(1, '\0');
  switch (std::uniform_int_distribution<int>(0, 5)(rng)) {
    case 0: {  // a few bits flipped
      const int n = 1 + pick(8);
      for (int i = 0; i < n; ++i) in[pick(in.size())] = char(in[pick(in.size())] ^ (1 << pick(8)));
      *what = QString("%1 bits flipped").arg(n);
      break;
    }
    case 1: {  // a run of bytes overwritten with random ones
      const qsizetype at = pick(in.size());
      const qsizetype n = std::min<qsizetype>(1 + pick(16), in.size() - at);
      for (qsizetype i = 0; i < n; ++i) in[at + i] = char(pick(256));
      *what = QString("%1 bytes overwritten at %2").arg(n).arg(at);
      break;
    }
    case 2: {  // cut short
      const qsizetype at = pick(in.size());
      in.truncate(at);
      *what = QString("cut to %1 bytes").arg(at);
      break;
    }
    case 3: {  // a chunk repeated in place
      const qsizetype at = pick(in.size());
      const QByteArray chunk = in.mid(at, 1 + pick(64));
      in.insert(at, chunk);
      *what = QString("%1 bytes repeated at %2").arg(chunk.size()).arg(at);
      break;
    }
    case 4: {  // bytes inserted
      const qsizetype at = pick(in.size());
      QByteArray junk;
      for (int i = 0, n = 1 + int(pick(8)); i < n; ++i) junk.append(char(pick(256)));
      in.insert(at, junk);
      *what = QString("%1 bytes inserted at %2").arg(junk.size()).arg(at);
      break;
    }
    default: {  // a number replaced by an extreme one (text formats); else a byte set to 0xff
      static const char* const kNumbers[] = {"0", "-1", "1e308", "-1e308", "nan", "inf", "4294967297",
                                             "9223372036854775808", "1e-320", "-0"};
      QList<qsizetype> digits;
      for (qsizetype i = 0; i < in.size(); ++i)
        if (in[i] >= '0' && in[i] <= '9' && (i == 0 || in[i - 1] < '0' || in[i - 1] > '9')) digits.append(i);
      if (digits.isEmpty()) {
        const qsizetype at = pick(in.size());
        in[at] = char(0xff);
        *what = QString("byte %1 set to 0xff").arg(at);
        break;
      }
      const qsizetype at = digits[pick(digits.size())];
      qsizetype end = at;
      while (end < in.size() && ((in[end] >= '0' && in[end] <= '9') || in[end] == '.' || in[end] == 'e' ||
                                 in[end] == '-' || in[end] == '+'))
        ++end;
      const char* n = kNumbers[pick(std::size(kNumbers))];
      in.replace(at, end - at, n);
      *what = QString("number at %1 replaced by %2").arg(at).arg(n);
      break;
    }
  }
  return in;
}

// Why a run counts as a failure, or "" when it ended well: it crashed, hung or was killed; it
// failed without saying why; or it failed and left output in `out_dir` (which must hold only
// what a successful run writes).
QString Misbehaviour(const sp::test::CliRun& r, const QString& out_dir) {
  if (r.code < 0) return "crashed, was killed by a signal or did not finish in time";
  if (r.code == 0) return {};
  if (!r.err.contains("symphoto-cli:") && !r.err.contains("acquire:") && !r.err.contains("relight:"))
    return "failed without a message: " + r.err.left(400);
  if (!Files(out_dir).isEmpty()) return "failed and left " + Files(out_dir).join(", ");
  return {};
}


}  // namespace

class TestMutatedInputs : public QObject {
  Q_OBJECT

  QString good_;  // valid inputs, made once by the CLI itself
  QString Good(const QString& name) const { return good_ + "/" + name; }

  // Runs `count` mutants of `victim` (a file inside `input_dir`, whose pristine copy is
  // `pristine`) through `args` (with "{out}" replaced by a fresh output directory). `check`, if
  // given, judges a successful run further.
  void RunMutants(const QString& name, const QString& pristine_dir, const QString& victim, int count,
                  const QStringList& args, const std::function<QString(const QString&)>& check = {}) {
    // The same mutants in every run: the generator is seeded from the kind's name (FNV-1a; qHash
    // is seeded per process).
    uint32_t seed = 2166136261u ^ uint32_t(sp::test::kSeed);
    for (const char c : name.toStdString()) seed = (seed ^ uint8_t(c)) * 16777619u;
    std::mt19937 rng(seed);
    int refused = 0, recaptured = 0, accepted = 0;
    for (int i = 0; i < count; ++i) {
      const QString input = FreshDir(name + "_in");
      for (const QString& f : Files(pristine_dir)) QVERIFY(QFile::copy(pristine_dir + "/" + f, input + "/" + f));
      for (const QString& sub : QDir(pristine_dir).entryList(QDir::Dirs | QDir::NoDotAndDotDot)) {
        QDir().mkpath(input + "/" + sub);
        for (const QString& f : Files(pristine_dir + "/" + sub))
          QVERIFY(QFile::copy(pristine_dir + "/" + sub + "/" + f, input + "/" + sub + "/" + f));
      }
      QString what;
      const QByteArray mutant = Mutate(Read(input + "/" + victim), rng, &what);
      Write(input + "/" + victim, mutant);
      const QString out = FreshDir(name + "_out");
      QStringList a = args;
      for (QString& s : a) s.replace("{in}", input).replace("{out}", out);
      const sp::test::CliRun r = sp::test::RunCli(a, kTimeoutMs);
      QString bad = Misbehaviour(r, out);
      if (bad.isEmpty() && r.code == 0 && check) bad = check(out);
      if (!bad.isEmpty()) {
        const QString keep = Dir() + "/" + name + "-finding-" + QString::number(i);
        QFile::remove(keep);
        QFile::copy(input + "/" + victim, keep);
        QFAIL(qPrintable(QString("%1 mutant %2 (%3; kept as %4): %5").arg(name).arg(i).arg(what, keep, bad)));
      }
      if (r.code != 0)
        ++refused;
      else if (r.err.contains("captured again"))
        ++recaptured;
      else
        ++accepted;
    }
    qInfo("%s: %d mutants, %d refused with a message, %d recaptured from the damage, %d accepted", qPrintable(name),
          count, refused, recaptured, accepted);
    QVERIFY2(refused + recaptured > 0, "no mutant was refused or recaptured: the mutations do not reach the loader");
  }

 private slots:
  void initTestCase() {
    good_ = FreshDir("good");
    const QStringList make[] = {
        {"export-scene", "--scene", "groove-textured", "--size", "8x8", "--out", Good("npy/t.npy")},
        {"acquire", "--scene", "groove-textured", "--size", "8x8", "--tensor", Good("tensor/t.h5"), "--quiet"},
        {"make-pattern", "--kind", "blocks", "--size", "8x8", "--out", Good("png/p.png")},
        {"make-pattern", "--kind", "random", "--size", "8x8", "--out", Good("exr/p.exr")},
        {"acquire", "--scene", "plane", "--size", "8x8", "--session", Good("session"), "--tensor",
         Good("session_ref.h5"), "--quiet"},
        {"calibrate", "--size", "28x28", "--out", Good("calib/cal.json")},
    };
    for (const char* d : {"npy", "tensor", "png", "exr", "calib"}) QDir().mkpath(Good(d));
    for (const QStringList& args : make) {
      const sp::test::CliRun r = sp::test::RunCli(args, 300000);
      QVERIFY2(r.code == 0, qPrintable(args.join(' ') + ": " + r.err));
    }
    QVERIFY(QFile::remove(Good("session/lock")) || !QFile::exists(Good("session/lock")));
  }

  void npyTransport() {
    RunMutants("npy", Good("npy"), "t.npy", 40,
               {"acquire", "--scene", "{in}/t.npy", "--size", "8x8", "--tensor", "{out}/t.h5", "--quiet"});
  }

  void tensorFile() {
    RunMutants("tensor", Good("tensor"), "t.h5", 40,
               {"relight", "--tensor", "{in}/t.h5", "--pattern", Good("png/p.png"), "--out", "{out}/r.png"});
  }

  void pngPattern() {
    RunMutants("png", Good("png"), "p.png", 40,
               {"relight", "--tensor", Good("tensor/t.h5"), "--pattern", "{in}/p.png", "--out", "{out}/r.exr"});
  }

  void exrPattern() {
    RunMutants("exr", Good("exr"), "p.exr", 30,
               {"relight", "--tensor", Good("tensor/t.h5"), "--pattern", "{in}/p.exr", "--out", "{out}/r.png"});
  }

  void calibration_data() {
    QTest::addColumn<QString>("victim");
    QTest::addColumn<int>("count");
    QTest::newRow("json") << "cal.json" << 16;
    QTest::newRow("projector map") << "cal.projector.exr" << 8;
    QTest::newRow("camera map") << "cal.camera.exr" << 8;
  }
  void calibration() {
    QFETCH(QString, victim);
    QFETCH(int, count);
    RunMutants("calib_" + QString(victim).replace('.', '_'), Good("calib"), victim, count,
               {"acquire", "--scene", "lightfield-3x3", "--calibration", "{in}/cal.json", "--max-patterns", "3",
                "--validate", "0", "--tensor", "{out}/t.h5", "--quiet"});
  }

  // A damaged session is recaptured from the damage on, or refused: when the run succeeds, its
  // tensor is the uninterrupted run's.
  void sessionJournal_data() {
    QTest::addColumn<QString>("victim");
    QTest::addColumn<int>("count");
    QTest::newRow("journal") << "journal.jsonl" << 20;
    QTest::newRow("manifest") << "session.json" << 12;
    QTest::newRow("frame") << "frames/000002.exr" << 10;
  }
  void sessionJournal() {
    QFETCH(QString, victim);
    QFETCH(int, count);
    QVERIFY2(QFile::exists(Good("session/" + victim)), qPrintable(Files(Good("session")).join(", ")));
    const QString ref = Good("session_ref.h5");
    RunMutants("session_" + QString(victim).replace('.', '_').replace('/', '_'), Good("session"), victim, count,
               {"acquire", "--scene", "plane", "--size", "8x8", "--session", "{in}", "--tensor", "{out}/t.h5",
                "--quiet"},
               [ref](const QString& out) {
                 return sp::test::SameTensor(out + "/t.h5", ref) ? QString() : QString("resumed to another tensor");
               });
  }
};

SP_TEST_MAIN(TestMutatedInputs)
#include "test_mutated_inputs.moc"
