// symphoto-cli's words to a new user: the summary against brute force, units, number checks that
// name their bound, suggestions for a mistyped option, outputs refused by extension, inputs
// named by their option, and relit PNGs that are meant for looking at.

#include <QDir>
#include <QFile>
#include <QJsonDocument>
#include <QJsonObject>
#include <QProcess>
#include <QRegularExpression>

#include "core/io/image_file.h"
#include "tests/app/cli_run.h"
#include "tests/test_main.h"

namespace {

using Run = sp::test::CliRun;

Run Cli(const QStringList& args) { return sp::test::RunCli(args); }

QString Dir() { return QString::fromStdString(sp::test::ScratchDir("cli_messages")); }

// No file of `dir` but those in `before` (nothing written, no temporary left).
bool NothingNew(const QStringList& before) {
  return QDir(Dir()).entryList(QDir::Files | QDir::Dirs | QDir::NoDotAndDotDot) == before;
}

QStringList Files() { return QDir(Dir()).entryList(QDir::Files | QDir::Dirs | QDir::NoDotAndDotDot); }

// A 12x12 tensor of the groove (made once).
QString Tensor() {
  const QString h5 = Dir() + "/groove12.h5";
  if (!QFile::exists(h5)) {
    const Run r = Cli({"acquire", "--scene", "groove-textured", "--size", "12x12", "--channels", "1",
                       "--validate", "0", "--tensor", h5, "--quiet"});
    if (r.code != 0) qWarning("%s", qPrintable(r.err));
  }
  return h5;
}

}  // namespace

class TestCliMessages : public QObject {
  Q_OBJECT
 private slots:
  void summaryComparesWithBruteForce() {
    // 8x8 rays of the plane take more patterns than the 64 of brute force: "more", not "0.9x fewer".
    const QString json = Dir() + "/plane8.json";
    const Run small = Cli({"acquire", "--scene", "plane", "--size", "8x8", "--validate", "0", "--json", json});
    QCOMPARE(small.code, 0);
    const QJsonObject j = QJsonDocument::fromJson([&] {
                            QFile f(json);
                            f.open(QIODevice::ReadOnly);
                            return f.readAll();
                          }()).object();
    const int patterns = j["patterns"].toInt();
    QVERIFY2(patterns > 64, qPrintable(small.out));
    QVERIFY2(small.out.contains(QString("%1 patterns (brute force 64, %2x more)")
                                    .arg(patterns)
                                    .arg(double(patterns) / 64, 0, 'f', 1)),
             qPrintable(small.out));
    QVERIFY2(small.out.contains(" kB,"), qPrintable(small.out));       // not "0.00 MB"
    QVERIFY2(small.out.contains("level  0:     1 pattern  |"), qPrintable(small.out));  // not "1 patterns"
    // The summary's capture time in seconds, as the level lines and the JSON (minutes only beside).
    QVERIFY2(small.out.contains(QRegularExpression("rays, symmetric: .* capture \\d+\\.\\d s")), qPrintable(small.out));
    QVERIFY(j["units"].toObject()["time"].toString().startsWith("s"));
    QVERIFY(j["units"].toObject()["error"].toString().contains("fraction"));

    const Run larger = Cli({"acquire", "--scene", "groove-textured", "--size", "16x16", "--channels", "1",
                            "--validate", "0"});
    QCOMPARE(larger.code, 0);
    QVERIFY2(larger.out.contains("x fewer)"), qPrintable(larger.out));
    QVERIFY2(larger.out.contains(" s ("), qPrintable(larger.out));  // a long capture shows minutes beside
  }

  void numberChecksNameTheirBound_data() {
    QTest::addColumn<QStringList>("args");
    QTest::addColumn<QString>("message");
    QTest::newRow("rig settle") << QStringList{"acquire", "--camera", "virtual:plane", "--settle-ms", "-1"}
                                << "--settle-ms: must be a number >= 0, got -1";
    QTest::newRow("loopback settle") << QStringList{"loopback", "--settle-ms", "-5"}
                                     << "--settle-ms: must be a number >= 0, got -5";
    QTest::newRow("loopback timeout") << QStringList{"loopback", "--timeout-ms", "0"}
                                      << "--timeout-ms: must be a number > 0, got 0";
    QTest::newRow("exposure") << QStringList{"acquire", "--camera", "virtual:plane", "--exposure-us", "nan"}
                              << "--exposure-us: 'nan' is not a finite number";
  }
  void numberChecksNameTheirBound() {
    QFETCH(QStringList, args);
    QFETCH(QString, message);
    const Run r = Cli(args);
    QVERIFY(r.code != 0);
    QVERIFY2(r.err.contains(message), qPrintable(r.err));
    QVERIFY2(!r.err.contains("1797693"), qPrintable(r.err));  // no DBL_MAX in 300 digits
  }

  void mistypedOptionGetsASuggestion_data() {
    QTest::addColumn<QStringList>("args");
    QTest::addColumn<QString>("hint");
    QTest::newRow("swap") << QStringList{"acquire", "--scene", "plane", "--tolernace", "0.1"}
                          << "--tolernace: did you mean --tolerance?";
    QTest::newRow("missing letter") << QStringList{"relight", "--tensr", "a.h5"} << "--tensr: did you mean --tensor?";
    QTest::newRow("prefix") << QStringList{"bench", "--brute-measure", "5"}
                            << "--brute-measure: did you mean --brute-measure-max-rays?";
  }
  void sharedOptionsReadTheSame() {
    // acquire and bench define these options once (app/cli/option_checks.h): the same help,
    // word for word, defaults apart.
    const Run acquire = Cli({"acquire", "--help"});
    const Run bench = Cli({"bench", "--help"});
    QCOMPARE(acquire.code, 0);
    QCOMPARE(bench.code, 0);
    // One option's help: from its name to the next option, the default and spacing dropped.
    auto help = [](const QString& text, const QString& option) {
      // The type and default run to two spaces or the line's end; the help follows.
      const QRegularExpression re(QStringLiteral("\\n\\s+") + QRegularExpression::escape(option) +
                                      QStringLiteral(" [^\\n]*?\\s{2,}(.*?)(?=\\n\\s+-)"),
                                  QRegularExpression::DotMatchesEverythingOption);
      return re.match(text).captured(1).simplified();
    };
    for (const QString option :
         {"--tolerance", "--channels", "--max-patterns", "--noise-relative", "--seed"}) {
      const QString a = help(acquire.out, option), b = help(bench.out, option);
      QVERIFY2(!a.isEmpty(), qPrintable(option + " is missing from acquire --help"));
      QVERIFY2(a == b, qPrintable(option + ": acquire says '" + a + "', bench '" + b + "'"));
    }
  }

  void mistypedOptionGetsASuggestion() {
    QFETCH(QStringList, args);
    QFETCH(QString, hint);
    const Run r = Cli(args);
    QVERIFY(r.code != 0);
    QVERIFY2(r.err.contains(hint), qPrintable(r.err));
  }

  void farFromAnyOptionGetsNoSuggestion() {
    const Run r = Cli({"acquire", "--scene", "plane", "--zzzzzz", "1"});
    QVERIFY(r.code != 0);
    QVERIFY2(!r.err.contains("did you mean"), qPrintable(r.err));
  }

  void outputsNeedTheirExtension_data() {
    QTest::addColumn<QStringList>("args");
    QTest::addColumn<QString>("message");
    for (const char* name : {"p.jpg", "p.bmp", "p"})
      QTest::newRow(name) << QStringList{"make-pattern", "--size", "8x8", "--out", Dir() + "/" + name}
                          << "a pattern is written as .png (8-bit drive levels) or .exr (float)";
    for (const char* name : {"t.png", "t"})
      QTest::newRow(qPrintable(QString("export ") + name))
          << QStringList{"export-scene", "--scene", "plane", "--size", "4x4", "--out", Dir() + "/" + name}
          << "is written as NumPy .npy";
  }
  void outputsNeedTheirExtension() {
    QFETCH(QStringList, args);
    QFETCH(QString, message);
    const QStringList before = Files();
    const Run r = Cli(args);
    QVERIFY(r.code != 0);
    QVERIFY2(r.err.contains(message), qPrintable(r.err));
    QVERIFY2(NothingNew(before), qPrintable(Files().join(' ')));
  }

  void missingInputsAreNamedByTheirOption_data() {
    QTest::addColumn<QStringList>("args");
    QTest::addColumn<QString>("message");
    const QString missing = Dir() + "/missing";
    QTest::newRow("relight tensor") << QStringList{"relight", "--tensor", missing + ".h5", "--pattern", missing + ".png",
                                                   "--out", Dir() + "/o.exr"}
                                    << "--tensor '" + missing + ".h5': no such file";
    QTest::newRow("relight pattern") << QStringList{"relight", "--tensor", Tensor(), "--pattern", missing + ".png",
                                                    "--out", Dir() + "/o.exr"}
                                     << "--pattern '" + missing + ".png': no such file";
    QTest::newRow("a directory") << QStringList{"relight", "--tensor", Dir(), "--pattern", missing + ".png", "--out",
                                                Dir() + "/o.exr"}
                                 << "is a directory, not a file";
    QTest::newRow("acquire calibration") << QStringList{"acquire", "--scene", "lightfield-3x3", "--calibration",
                                                        missing + ".json"}
                                         << "--calibration '" + missing + ".json': no such file";
    QTest::newRow("acquire scene") << QStringList{"acquire", "--scene", missing + ".npy", "--size", "4x4"}
                                   << "--scene '" + missing + ".npy': no such file";
  }
  void missingInputsAreNamedByTheirOption() {
    QFETCH(QStringList, args);
    QFETCH(QString, message);
    Tensor();
    const QStringList before = Files();
    const Run r = Cli(args);
    QVERIFY(r.code != 0);
    QVERIFY2(r.err.contains(message), qPrintable(r.err));
    QVERIFY(NothingNew(before));
  }

  void relightPngIsForLooking() {
    const QString h5 = Tensor(), flood = Dir() + "/flood12.png", exr = Dir() + "/relit.exr";
    const QString shown = Dir() + "/shown.png", raw = Dir() + "/raw.png", brighter = Dir() + "/brighter.png";
    QCOMPARE(Cli({"make-pattern", "--kind", "flood", "--size", "12x12", "--out", flood}).code, 0);
    QCOMPARE(Cli({"relight", "--tensor", h5, "--pattern", flood, "--out", exr}).code, 0);
    const Run r = Cli({"relight", "--tensor", h5, "--pattern", flood, "--out", shown});
    QCOMPARE(r.code, 0);
    QVERIFY2(r.out.contains("linear tone curve") && r.out.contains("sRGB"), qPrintable(r.out));
    QCOMPARE(Cli({"relight", "--tensor", h5, "--pattern", flood, "--out", raw, "--tonemap", "raw"}).code, 0);
    QCOMPARE(Cli({"relight", "--tensor", h5, "--pattern", flood, "--out", brighter, "--exposure", "1"}).code, 0);
    const auto linear = sp::core::ReadImageFile(exr.toStdString()).pixels;
    const auto s = sp::core::ReadImageFile(shown.toStdString()).pixels;
    const auto w = sp::core::ReadImageFile(raw.toStdString()).pixels;
    const auto b = sp::core::ReadImageFile(brighter.toStdString()).pixels;
    // raw: the linear values clamped, to 8 bits.
    QVERIFY((w - linear.cwiseMin(1.0).cwiseMax(0.0)).cwiseAbs().maxCoeff() <= 0.5 / 255 + 1e-6);
    // shown: white at the 99.5% quantile, sRGB: far brighter than the raw values, and the
    // brightest pixels white.
    QVERIFY2(s.mean() > 2 * w.mean(), qPrintable(QString("%1 against %2").arg(s.mean()).arg(w.mean())));
    QVERIFY(s.maxCoeff() == 1.0);
    QVERIFY(b.mean() > s.mean());
  }

  void relightRefusesWhatItCannotDo_data() {
    QTest::addColumn<QStringList>("extra");
    QTest::addColumn<QString>("out");
    QTest::addColumn<QString>("message");
    QTest::newRow("dual") << QStringList{"--dual"} << "d.png" << "the tensor is symmetric";
    QTest::newRow("exposure on EXR") << QStringList{"--exposure", "1"} << "e.exr"
                                     << "apply to PNG output; --out";
    QTest::newRow("negative white") << QStringList{"--white", "-1"} << "w.png" << "--white";
    QTest::newRow("unknown curve") << QStringList{"--tonemap", "gamma"} << "g.png" << "--tonemap";
  }
  void relightRefusesWhatItCannotDo() {
    QFETCH(QStringList, extra);
    QFETCH(QString, out);
    QFETCH(QString, message);
    const QString h5 = Tensor(), flood = Dir() + "/flood12.png";
    QCOMPARE(Cli({"make-pattern", "--kind", "flood", "--size", "12x12", "--out", flood}).code, 0);
    const QStringList before = Files();
    const Run r = Cli(QStringList{"relight", "--tensor", h5, "--pattern", flood, "--out", Dir() + "/" + out} + extra);
    QVERIFY(r.code != 0);
    QVERIFY2(r.err.contains(message), qPrintable(r.err));
    QVERIFY(NothingNew(before));
  }
};

SP_TEST_MAIN(TestCliMessages)
#include "test_cli_messages.moc"
