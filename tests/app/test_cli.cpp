// symphoto-cli end to end: acquisition reports, relighting, calibration of a rig and acquisition
// through it, and refusals of bad input.

#include <QJsonArray>
#include <QJsonDocument>
#include <QJsonObject>
#include <QRegularExpression>
#include <QProcess>
#include <cmath>

#include "core/engine/dense_measurement.h"
#include "core/io/image_file.h"
#include "core/io/npy.h"
#include "core/io/tensor_file.h"
#include "tests/core/fixtures.h"
#include "tests/app/cli_run.h"
#include "tests/test_main.h"

using namespace sp::core;

namespace {

using Run = sp::test::CliRun;

Run Cli(const QStringList& args) { return sp::test::RunCli(args); }

QString Dir() { return QString::fromStdString(sp::test::ScratchDir("cli")); }

QJsonObject ReadJson(const QString& path) {
  QFile f(path);
  if (!f.open(QIODevice::ReadOnly)) return {};
  return QJsonDocument::fromJson(f.readAll()).object();
}

QString WriteScene(const QString& name, const DenseTransport& t) {
  const QString path = Dir() + "/" + name;
  WriteNpyTransport(path.toStdString(), t);
  return path;
}

// Writes float32 (n, n) .npy bytes by hand (the library's writer refuses NaN, rightly).
QString WriteRawNpy(const QString& name, const Eigen::MatrixXf& m) {
  const QString path = Dir() + "/" + name;
  QByteArray header = QByteArray("{'descr': '<f4', 'fortran_order': False, 'shape': (") +
                      QByteArray::number(qlonglong(m.rows())) + ", " + QByteArray::number(qlonglong(m.cols())) + "), }";
  while ((10 + header.size() + 1) % 64 != 0) header += ' ';
  header += '\n';
  QFile f(path);
  f.open(QIODevice::WriteOnly);
  f.write("\x93NUMPY\x01\x00", 8);
  const quint16 len = quint16(header.size());
  f.write(reinterpret_cast<const char*>(&len), 2);
  f.write(header);
  const Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> rm = m;
  f.write(reinterpret_cast<const char*>(rm.data()), qint64(rm.size() * 4));
  return path;
}

DenseTransport Groove(int size) { return sp::test::LabScene("groove-textured", size, size); }

}  // namespace

class TestCli : public QObject {
  Q_OBJECT
 private slots:
  void version() {
    const Run r = Cli({"--version"});
    QCOMPARE(r.code, 0);
    QVERIFY2(r.out.contains("symphoto-cli 0."), qPrintable(r.out));
  }

  void acquireWritesReportAndTensor() {
    const QString npy = Dir() + "/g16.npy", json = Dir() + "/g16.json", h5 = Dir() + "/g16.h5";
    QFile::remove(json);
    QFile::remove(h5);
    QCOMPARE(Cli({"export-scene", "--scene", "groove-textured", "--size", "16x16", "--out", npy}).code, 0);
    const Run r = Cli({"acquire", "--scene", npy, "--width", "16", "--height", "16", "--noise-relative", "1e-4",
                       "--json", json, "--tensor", h5});
    QVERIFY2(r.code == 0, qPrintable(r.err));
    QVERIFY2(r.out.contains("level  0:") && r.out.contains("complete:"), qPrintable(r.out));
    const QJsonObject j = ReadJson(json);
    QCOMPARE(j["rays"].toInt(), 256);
    QCOMPARE(j["brute_force_patterns"].toInt(), 256);
    QVERIFY(j["patterns"].toInt() > 1);
    QVERIFY(j["storage_bytes"].toDouble() > 0);
    QVERIFY(j["relit_error"].toDouble() < 0.01);
    QVERIFY(j["engine_s"].toDouble() >= 0);
    // The error by class of light, and the validation beside it (32 captures by default).
    const QJsonObject error = j["error"].toObject();
    QCOMPARE(j["relit_error"].toDouble(), error["headline"].toDouble());
    QCOMPARE(error["classes"].toObject()["point"].toObject()["patterns"].toInt(), 256);
    const QJsonObject validation = j["validation"].toObject();
    QCOMPARE(validation["captures"].toInt(), 32);
    QCOMPARE(j["validation_captures"].toInt(), 32);
    QVERIFY(validation["low"].toDouble() <= validation["estimate"].toDouble());
    QVERIFY(validation["estimate"].toDouble() <= validation["high"].toDouble());
    QVERIFY(validation["truth"].toDouble() > 0);
    QVERIFY2(r.out.contains("validation: 32 captures"), qPrintable(r.out));
    const QJsonArray levels = j["levels"].toArray();
    QVERIFY(levels.size() >= 4);
    int total = 0;
    for (const auto& v : levels) {
      const QJsonObject l = v.toObject();
      for (const char* key : {"level", "patterns", "rank1", "empty", "pixel", "subdivided", "engine_s", "relit_error",
                              "error"})
        QVERIFY2(l.contains(key), key);
      total += l["patterns"].toInt();
    }
    QCOMPARE(total, j["patterns"].toInt());

    // Relight from the file: the image equals the tensor's own rendering of the pattern.
    const QString png = Dir() + "/bar.png", exr = Dir() + "/relit.exr";
    QCOMPARE(Cli({"make-pattern", "--kind", "bar", "--size", "16x16", "--out", png}).code, 0);
    const Run rl = Cli({"relight", "--tensor", h5, "--pattern", png, "--out", exr});
    QVERIFY2(rl.code == 0, qPrintable(rl.err));
    const ImageFile relit = ReadImageFile(exr.toStdString());
    const HierarchicalTensor t = ReadTensorFile(h5.toStdString());
    const Image want = t.Render(ReadImageFile(png.toStdString()).pixels);
    QCOMPARE(relit.width, 16);
    QVERIFY(want.norm() > 0);
    QVERIFY((relit.pixels - want).norm() <= 1e-6 * want.norm());
  }

  void grooveAt64NeedsSixTimesFewerPatterns() {
    // The engine's headline on a 64x64 textured V-groove with noise at 1e-4 of the brightest
    // floodlit pixel: at least 6x fewer patterns than brute force, relit error at most 1%.
    const QString npy = WriteScene("g64.npy", Groove(64)), json = Dir() + "/g64.json";
    const Run r = Cli({"acquire", "--scene", npy, "--size", "64x64", "--noise-relative", "1e-4", "--json", json,
                       "--quiet"});
    QVERIFY2(r.code == 0, qPrintable(r.err));
    const QJsonObject j = ReadJson(json);
    const double ratio = j["brute_force_patterns"].toDouble() / j["patterns"].toDouble();
    qInfo("64x64 groove: %d patterns, %.1fx fewer than brute force, relit error %.3f%%",
          j["patterns"].toInt(), ratio, 100 * j["relit_error"].toDouble());
    QVERIFY(ratio >= 6);
    QVERIFY(j["relit_error"].toDouble() <= 0.01);
  }

  void refusesBadInput_data() {
    QTest::addColumn<QString>("fault");
    QTest::addColumn<QString>("message");
    QTest::newRow("asymmetric") << "asymmetric" << "is not symmetric: |T[";
    QTest::newRow("size mismatch") << "size" << "does not match";
    QTest::newRow("NaN entry") << "nan" << "NaN";
    QTest::newRow("missing file") << "missing" << "missing.npy";
    QTest::newRow("bad tolerance") << "tolerance" << "tolerance";
    QTest::newRow("unknown scene") << "scene" << "unknown scene";
    QTest::newRow("json directory missing") << "json-dir" << "does not exist";
    QTest::newRow("more validation captures than rays")
        << "validate" << "--validate: captures must be at most the rays (64)";
    QTest::newRow("unknown class of light") << "class" << "unknown class of light 'spot'";
    QTest::newRow("too many threads") << "threads" << "--threads";
    QTest::newRow("floodlit validation")
        << "floodlit" << "--validate-classes: classes must be classes other than floodlit";
  }
  // --threads reaches the engine, and the tensor does not depend on it.
  void sameResultOnOneThreadAsOnTwo() {
    const QString npy = Dir() + "/threads16.npy";
    QCOMPARE(Cli({"export-scene", "--scene", "groove-textured", "--size", "16x16", "--out", npy}).code, 0);
    QJsonObject j[2];
    for (int t = 1; t <= 2; ++t) {
      const QString json = Dir() + QString("/threads%1.json").arg(t);
      QFile::remove(json);
      const Run r = Cli({"acquire", "--scene", npy, "--width", "16", "--height", "16", "--noise-relative", "1e-4",
                         "--validate", "0", "--threads", QString::number(t), "--json", json});
      QVERIFY2(r.code == 0, qPrintable(r.err));
      j[t - 1] = ReadJson(json);
      QCOMPARE(j[t - 1]["threads"].toInt(), t);
    }
    QCOMPARE(j[0]["patterns"].toInt(), j[1]["patterns"].toInt());
    QCOMPARE(j[0]["storage_bytes"].toDouble(), j[1]["storage_bytes"].toDouble());
    QCOMPARE(j[0]["relit_error"].toDouble(), j[1]["relit_error"].toDouble());
  }

  void progressBetweenLevelLines() {
    // Not on a terminal (a pipe here), --progress-every 0 prints a progress line after every
    // pattern: each level's lines count 1 to its pattern count, before its level line, and the
    // validation's count its captures. --quiet prints none.
    const QStringList args = {"acquire", "--scene", "groove-textured", "--size", "16x16"};
    const Run r = Cli(args + QStringList{"--progress-every", "0"});
    QVERIFY2(r.code == 0, qPrintable(r.err));
    const QRegularExpression progress(
        QStringLiteral(R"(^progress: level (\d+): pattern (\d+) of (\d+) \((\d+) so far\))"));
    const QRegularExpression level(QStringLiteral(R"(^level +(\d+): +(\d+) pattern)"));
    const QRegularExpression validation(QStringLiteral(R"(^progress: validation: capture (\d+) of 32)"));
    int64_t expected = 1, so_far = 1, levels = 0, validations = 0;  // level 0: the floodlit image
    int current = -1;
    for (const QString& line : r.out.split('\n')) {
      if (const auto p = progress.match(line); p.hasMatch()) {
        current = p.captured(1).toInt();
        QCOMPARE(p.captured(2).toLongLong(), expected++);
        QCOMPARE(p.captured(4).toLongLong(), ++so_far);
      } else if (const auto l_match = level.match(line); l_match.hasMatch()) {
        const int l = l_match.captured(1).toInt();
        const int64_t patterns = l_match.captured(2).toLongLong();
        if (l > 0 && patterns > 0) {
          QCOMPARE(current, l);
          QCOMPARE(expected - 1, patterns);  // the last progress line was pattern N of N
        }
        expected = 1;
        ++levels;
      } else if (const auto v = validation.match(line); v.hasMatch()) {
        QCOMPARE(v.captured(1).toLongLong(), validations++);  // from 0, as it starts
      }
    }
    QVERIFY(levels >= 4);
    QCOMPARE(validations, int64_t(33));
    QVERIFY(r.out.contains(QStringLiteral("validation: 32 captures")));
    const Run quiet = Cli(args + QStringList{"--progress-every", "0", "--quiet"});
    QVERIFY2(quiet.code == 0, qPrintable(quiet.err));
    QVERIFY(!quiet.out.contains(QStringLiteral("progress:")));
    // By default only runs longer than 10 s print one.
    const Run plain = Cli(args);
    QVERIFY(!plain.out.contains(QStringLiteral("progress:")));
    QVERIFY(plain.out.contains(QStringLiteral("level  1:")));
    // On a terminal (script(1) gives the run one) the line is rewritten in place and erased
    // before each level line, and carries no 'progress:' prefix.
    QProcess script;
    script.start(QStringLiteral("script"),
                 {"-qec", QStringLiteral(SP_CLI_PATH) + " " + args.join(' '), "/dev/null"});
    QVERIFY(script.waitForFinished(600000));
    QCOMPARE(script.exitCode(), 0);
    const QString tty = QString::fromLocal8Bit(script.readAllStandardOutput());
    QVERIFY(tty.contains(QRegularExpression(QStringLiteral(R"(\rlevel 1: pattern \d+ of \d+)"))));
    QVERIFY(tty.contains(QRegularExpression(QStringLiteral(R"(\r +\rlevel  1: )"))));
    QVERIFY(!tty.contains(QStringLiteral("progress:")));
  }

  void refusesBadInput() {
    QFETCH(QString, fault);
    QFETCH(QString, message);
    DenseTransport t = Groove(8);
    QString scene = Dir() + "/ok8.npy";
    QStringList extra;
    if (fault == "asymmetric") {
      t.channel[0](3, 40) += 0.01f;
      scene = WriteScene("asym.npy", t);
    } else if (fault == "nan") {
      t.channel[0](5, 6) = std::nanf("");
      scene = WriteRawNpy("nan.npy", t.channel[0]);
    } else if (fault == "missing") {
      scene = Dir() + "/missing.npy";
    } else if (fault == "scene") {
      scene = "no-such-scene";
    } else {
      scene = WriteScene("ok8.npy", t);
    }
    QString json = Dir() + "/refused.json";
    const QString tensor = Dir() + "/refused.h5", session = Dir() + "/refused.session";
    if (fault == "json-dir") json = Dir() + "/no/such/dir/out.json";
    QFile::remove(json);
    QFile::remove(tensor);
    QDir(session).removeRecursively();
    QStringList args = {"acquire", "--scene", scene, "--size", fault == "size" ? "8x9" : "8x8", "--json", json,
                        "--tensor", tensor, "--session", session};
    if (fault == "tolerance") args << "--tolerance" << "-1";
    if (fault == "validate") args << "--validate" << "65";
    if (fault == "class") args << "--validate-classes" << "point,spot";
    if (fault == "threads") args << "--threads" << "9";
    if (fault == "floodlit") args << "--validate-classes" << "line,floodlit";
    const Run r = Cli(args);
    QVERIFY2(r.code != 0, qPrintable(r.out));
    QVERIFY2(r.err.contains(message), qPrintable(r.err));
    QVERIFY(!QFile::exists(json));
    QVERIFY(!QFile::exists(tensor));
    QVERIFY2(!QFileInfo::exists(session), "a refused run left a session directory");
    QDir dir(Dir());
    QVERIFY2(dir.entryList({"*.tmp-*"}).isEmpty(), "a temporary file was left behind");
  }

  void calibratesTheMirrorArrayAndAcquiresTheLightField() {
    // The virtual lab's mirror-array rig: calibrate on its target, then the 8D acquisition of
    // lightfield-3x3 through the raw devices and the calibration.
    const QString calib = Dir() + "/mirror-calib.json";
    const QString json = Dir() + "/mirror-calibrated.json";
    const Run c = Cli({"calibrate", "--size", "36x36", "--out", calib});
    QVERIFY2(c.code == 0, qPrintable(c.out + c.err));
    QVERIFY2(c.out.contains("5. Segmentation of the views: pass: 9 views outlined"), qPrintable(c.out));
    QVERIFY(c.out.contains("(the truth: 2.200)"));
    const Run a = Cli({"acquire", "--scene", "lightfield-3x3", "--calibration", calib, "--json", json, "--quiet"});
    QVERIFY2(a.code == 0, qPrintable(a.out + a.err));
    QVERIFY2(a.out.contains("calibrated ray space: "), qPrintable(a.out));
    const QJsonObject report = ReadJson(json);
    QCOMPARE(report["width"].toInt(), 36);
    QVERIFY(report["complete"].toBool());
    // Against what the calibrated rig reads without noise, under broad light (2% measured); the
    // headline, single rays, is far worse: the calibrated reading is 8% asymmetric at that scale.
    const QJsonObject error = report["error"].toObject();
    QVERIFY(error["broad"].toDouble() >= 0);
    QVERIFY(error["broad"].toDouble() <= 0.03);
    QCOMPARE(report["relit_error"].toDouble(), error["headline"].toDouble());
    QVERIFY(report["relit_error"].toDouble() >= error["classes"].toObject()["point"].toObject()["rms"].toDouble());
    // A calibration made at another size does not fit the rig at this one.
    const Run other = Cli({"acquire", "--scene", "lightfield-3x3", "--size", "48x48", "--calibration", calib, "--quiet"});
    QVERIFY(other.code != 0);
    QVERIFY2(other.err.contains(calib), qPrintable(other.err));
  }

  void calibratesAndAcquiresOnARig() {
    // The hardware layer's virtual camera and its simulated projector, a plain coaxial rig:
    // calibrate, then acquire in the calibration's ray space.
    const QString calib = Dir() + "/rig-calib.json";
    const QString json = Dir() + "/rig-calibrated.json";
    QFile::remove(calib);
    const Run c = Cli({"calibrate", "--camera", "virtual:subsurface", "--views", "1x1", "--size", "32x32",
                       "--out", calib});
    QVERIFY2(c.code == 0, qPrintable(c.out + c.err));
    QVERIFY2(c.out.contains("8. Projector response: pass"), qPrintable(c.out));
    QVERIFY(c.out.contains("black level not measured"));
    QVERIFY(c.out.contains("(simulated)"));
    QVERIFY(QFile::exists(calib));
    const Run a = Cli({"acquire", "--camera", "virtual:subsurface", "--calibration", calib, "--quiet", "--json", json});
    QVERIFY2(a.code == 0, qPrintable(a.out + a.err));
    QVERIFY2(a.out.contains("measured in the calibration's 32x32 rays"), qPrintable(a.out));
    const QJsonObject report = ReadJson(json);
    QCOMPARE(report["width"].toInt(), 32);
    QVERIFY(report["patterns"].toInt() > 0);
    // The report says how the camera's noise is known: measured by the calibration's noise step.
    QCOMPARE(report["camera_noise"].toString(), "measured (" + calib + ")");
    // Uncalibrated, the simulated camera knows its own; --camera-noise beside a calibration is
    // refused (the calibration holds the noise).
    const QString plain = Dir() + "/rig-plain.json";
    const Run u = Cli({"acquire", "--camera", "virtual:plane", "--size", "8x8", "--quiet", "--json", plain});
    QVERIFY2(u.code == 0, qPrintable(u.out + u.err));
    QCOMPARE(ReadJson(plain)["camera_noise"].toString(), QStringLiteral("the simulated camera's own"));
    // The noise measured on every capture from 4 repeats instead: said in the output and the
    // report, with how far the model is off (the simulated camera's own: not at all).
    const QString repeats = Dir() + "/rig-repeats.json";
    const Run r = Cli({"acquire", "--camera", "virtual:plane", "--size", "8x8", "--noise-from-repeats", "4",
                       "--quiet", "--json", repeats});
    QVERIFY2(r.code == 0, qPrintable(r.out + r.err));
    const QRegularExpressionMatch m =
        QRegularExpression("camera noise: measured from 4 repeats of each capture, ([0-9.]+)x").match(r.out);
    QVERIFY2(m.hasMatch(), qPrintable(r.out));
    QVERIFY2(m.captured(1).toDouble() > 0.7 && m.captured(1).toDouble() < 1.4, qPrintable(r.out));
    QVERIFY2(ReadJson(repeats)["camera_noise"].toString().startsWith("measured on every capture (4 repeats"),
             qPrintable(ReadJson(repeats)["camera_noise"].toString()));
    const Run rc = Cli({"acquire", "--camera", "virtual:plane", "--calibration", calib, "--noise-from-repeats", "4"});
    QVERIFY(rc.code != 0);
    QVERIFY2(rc.err.contains("leave out --noise-from-repeats"), qPrintable(rc.err));
    const Run both = Cli({"acquire", "--camera", "virtual:plane", "--calibration", calib, "--camera-noise", calib});
    QVERIFY(both.code != 0);
    QVERIFY2(both.err.contains("leave out --camera-noise"), qPrintable(both.err));
    // Refused: a size beside the calibration, a simulated misalignment on a rig. (Another scene
    // before the same virtual camera is accepted: app/cli_calibrate.)
    const Run sized = Cli({"acquire", "--camera", "virtual:subsurface", "--calibration", calib, "--size", "16x16"});
    QVERIFY(sized.code != 0);
    QVERIFY2(sized.err.contains("the ray space is the calibration's"), qPrintable(sized.err));
    const Run moved = Cli({"calibrate", "--camera", "virtual:plane", "--misalignment-x", "2", "--out", calib});
    QVERIFY(moved.code != 0);
    QVERIFY2(moved.err.contains("a real rig's is measured"), qPrintable(moved.err));
  }

  void symmetrizeOnRequest() {
    DenseTransport t = Groove(8);
    t.channel[0](3, 40) += 0.01f;
    const QString npy = WriteScene("asym2.npy", t);
    const Run r = Cli({"acquire", "--scene", npy, "--size", "8x8", "--symmetrize", "--quiet"});
    QVERIFY2(r.code == 0, qPrintable(r.err));
    QVERIFY(r.err.contains("--symmetrize"));
  }

  void relightRefusesWrongPatternSize() {
    const QString npy = WriteScene("r8.npy", Groove(8)), h5 = Dir() + "/r8.h5", png = Dir() + "/p9.png";
    QCOMPARE(Cli({"acquire", "--scene", npy, "--size", "8x8", "--tensor", h5, "--quiet"}).code, 0);
    QCOMPARE(Cli({"make-pattern", "--kind", "flood", "--size", "9x8", "--out", png}).code, 0);
    const QString out = Dir() + "/never.exr";
    QFile::remove(out);
    const Run r = Cli({"relight", "--tensor", h5, "--pattern", png, "--out", out});
    QVERIFY(r.code != 0);
    QVERIFY2(r.err.contains("9x8") && r.err.contains("8x8"), qPrintable(r.err));
    QVERIFY(!QFile::exists(out));
  }
};

SP_TEST_MAIN(TestCli)
#include "test_cli.moc"
