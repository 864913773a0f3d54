// symphoto-cli calibrate and acquire --calibration as a new user meets them: the sizes the
// virtual lab's mirror rig calibrates at (refused below, before the devices, with the smallest
// that works), the misalignment example of the user guide, a calibration used at another size,
// the options named in their messages, a calibration file renamed or missing a map, and the
// virtual lab's camera in front of another scene. Every refusal: its words, a non-zero exit and
// no file left.

#include <QDir>
#include <QJsonObject>
#include <QJsonDocument>
#include <QFile>
#include <QImage>
#include <QProcess>
#include <QRegularExpression>
#include <cmath>

#include "tests/app/cli_run.h"
#include "tests/test_main.h"

namespace {

using Run = sp::test::CliRun;

Run Cli(const QStringList& args) { return sp::test::RunCli(args); }

QString Dir() { return QString::fromStdString(sp::test::ScratchDir("cli_calibrate")); }

// The files of a fresh subdirectory of the scratch directory.
QString FreshDir(const QString& name) {
  const QString dir = Dir() + "/" + name;
  QDir(dir).removeRecursively();
  QDir().mkpath(dir);
  return dir;
}

QStringList Files(const QString& dir) {
  return QDir(dir).entryList(QDir::Files | QDir::NoDotAndDotDot, QDir::Name);
}

// A calibration of the virtual lab's mirror rig at the smallest size it takes (made once).
QString Calibration28() {
  const QString dir = Dir() + "/cal28";
  const QString json = dir + "/cal.json";
  if (!QFile::exists(json)) {
    QDir().mkpath(dir);
    const Run r = Cli({"calibrate", "--size", "28x28", "--out", json});
    if (r.code != 0) qWarning("%s", qPrintable(r.out + r.err));
  }
  return json;
}

// The camera offset the alignment step printed, camera pixels (-1 when there is none).
double AlignmentOffset(const QString& out) {
  static const QRegularExpression re(
      QStringLiteral("3\\. Coaxial alignment: \\w+: .* = ([0-9.]+) px from coaxial"));
  const QRegularExpressionMatch m = re.match(out);
  return m.hasMatch() ? m.captured(1).toDouble() : -1;
}

}  // namespace

class TestCliCalibrate : public QObject {
  Q_OBJECT
 private slots:
  void refusesSizesTooSmallBeforeTheDevices_data() {
    QTest::addColumn<QString>("size");
    QTest::addColumn<QString>("smallest");
    // 9x9 and 18x18 failed the alignment step ("0 of 0 dots found ... misaligned"), 21x21 to
    // 27x27 the symmetry check ("realign the rig"), all on the ideal rig.
    QTest::newRow("9x9") << "9x9"
                         << "--size 28x28";
    QTest::newRow("18x18") << "18x18"
                           << "--size 28x28";
    QTest::newRow("27x27, just below") << "27x27"
                                       << "--size 28x28";
    QTest::newRow("40x20, one side") << "40x20"
                                     << "--size 40x28";
  }
  void refusesSizesTooSmallBeforeTheDevices() {
    QFETCH(QString, size);
    QFETCH(QString, smallest);
    const QString dir = FreshDir("small");
    const Run r = Cli({"calibrate", "--size", size, "--out", dir + "/cal.json"});
    QVERIFY(r.code != 0);
    QVERIFY2(r.err.contains("--size " + size +
                            ": the virtual lab's mirror rig calibrates at 28x28 "
                            "rays or more; the smallest size that works here is " +
                            smallest),
             qPrintable(r.err));
    QVERIFY2(r.err.contains("symmetry check"), qPrintable(r.err));  // the reason
    QVERIFY(!r.err.contains("realign") && !r.out.contains("realign"));
    QVERIFY2(!r.out.contains("1. Exposure"), qPrintable(r.out));  // before the devices
    QVERIFY(Files(dir).isEmpty());
  }

  void calibratesFromTheSmallestSize_data() {
    QTest::addColumn<QString>("size");
    QTest::addColumn<QString>("seed");
    QTest::newRow("28x28, the smallest") << "28x28"
                                         << "1";
    // Tiles of unequal sides (10, 10, 11 rays): failed the symmetry check at 5.9% with this seed
    // before the blocks left out their near twins and the views shared one map.
    QTest::newRow("31x31, seed 2") << "31x31"
                                   << "2";
  }
  void calibratesFromTheSmallestSize() {
    QFETCH(QString, size);
    QFETCH(QString, seed);
    const QString dir = FreshDir("smallest");
    const Run r = Cli({"calibrate", "--size", size, "--seed", seed, "--out", dir + "/cal.json"});
    QVERIFY2(r.code == 0, qPrintable(r.out + r.err));
    QVERIFY2(r.out.contains("7. Symmetry check: pass"), qPrintable(r.out));
    QVERIFY(r.out.contains("8. Projector response: pass"));
    // The virtual camera's 2.5 e/DN, measured.
    const QRegularExpressionMatch noise =
        QRegularExpression(QStringLiteral("2\\. Camera noise \\(photon transfer\\): pass: gain [0-9.]+ DN/e \\(([0-9.]+) e/DN\\)"))
            .match(r.out);
    QVERIFY2(noise.hasMatch(), qPrintable(r.out));
    QVERIFY(std::abs(noise.captured(1).toDouble() / 2.5 - 1) <= 0.05);
    QCOMPARE(Files(dir),
             (QStringList{"cal.camera.exr", "cal.json", "cal.noise.png", "cal.projector.exr"}));
    // The curve is an image of the plot's size.
    const QImage plot(dir + "/cal.noise.png");
    QCOMPARE(plot.width(), 960);
  }

  void misalignmentIsMeasuredAsTheGuideSays_data() {
    QTest::addColumn<QStringList>("size");
    QTest::newRow("the guide's command (48x48)") << QStringList{};
    // Read as 0.13 px (spread 4.72 px) when a dot was matched to its neighbour, and passed.
    QTest::newRow("36x36") << QStringList{"--size", "36x36"};
    QTest::newRow("28x28") << QStringList{"--size", "28x28"};
  }
  void misalignmentIsMeasuredAsTheGuideSays() {
    QFETCH(QStringList, size);
    const QString dir = FreshDir("misaligned");
    const Run r = Cli(QStringList{"calibrate"} + size +
                      QStringList{"--misalignment-x", "6", "--out", dir + "/rig.json"});
    QVERIFY(r.code != 0);
    const double offset = AlignmentOffset(r.out);
    qInfo("measured %.2f px", offset);
    QVERIFY2(std::abs(offset - 6) <= 0.3, qPrintable(r.out));  // 5.97, 5.99, 6.27 px measured
    QVERIFY2(r.out.contains("3. Coaxial alignment: FAIL") &&
                 r.out.contains("misaligned by more than 2.0 px: adjust the camera"),
             qPrintable(r.out));
    QVERIFY(!r.out.contains("4. Projector-camera correspondence"));
    QVERIFY2(r.err.contains("calibration step 3 (Coaxial alignment) failed; nothing was written"),
             qPrintable(r.err));
    QVERIFY(Files(dir).isEmpty());
    // The user guide says what happens: about 6 px measured, and the step fails.
    QFile guide(qEnvironmentVariable("SP_SOURCE_DIR") + "/docs/USER_GUIDE.md");
    QVERIFY(guide.open(QIODevice::ReadOnly));
    const QString text = QString::fromUtf8(guide.readAll()).simplified();
    QVERIFY2(
        text.contains("`--misalignment-x 6` the alignment step measures an offset of about 6 px "
                      "(5.97 px at the default 48x48) and fails"),
        "the user guide's misalignment example has changed");
  }

  void anotherSizeIsRefusedInRays_data() {
    QTest::addColumn<QStringList>("options");
    QTest::addColumn<QStringList>("words");
    QTest::newRow("--size 36x36")
        << QStringList{"--size", "36x36"}
        << QStringList{"--size 36x36: ", "was made for 28x28 rays",
                       "a 75x75 projector and a 94x94 camera at 28x28, 90x90 and 113x113 at 36x36",
                       "Leave out --size to measure at 28x28",
                       "or calibrate at 36x36 first (symphoto-cli calibrate --size 36x36"};
    QTest::newRow("--size 24x24, below the smallest")
        << QStringList{"--size", "24x24"}
        << QStringList{"--size 24x24: ", "Leave out --size to measure at 28x28",
                       "the virtual lab calibrates at 28x28 rays or more"};
    QTest::newRow("--width 30") << QStringList{"--width", "30"}
                                << QStringList{"--width/--height 30x28: ",
                                               "Leave out --width/--height"};
    QTest::newRow("--channels 1") << QStringList{"--channels", "1"}
                                  << QStringList{"--channels 1: ", "3-channel camera",
                                                 "leave out --channels"};
  }
  void anotherSizeIsRefusedInRays() {
    QFETCH(QStringList, options);
    QFETCH(QStringList, words);
    const QString calib = Calibration28();
    const QString dir = FreshDir("other_size");
    const Run r = Cli(QStringList{"acquire", "--scene", "lightfield-3x3", "--calibration", calib,
                                  "--json", dir + "/report.json", "--quiet"} +
                      options);
    QVERIFY(r.code != 0);
    for (const QString& w : words) QVERIFY2(r.err.contains(w), qPrintable(w + " not in: " + r.err));
    QVERIFY2(!r.err.contains("made for the camera"), qPrintable(r.err));
    QVERIFY(Files(dir).isEmpty());
    // Its own size is measured.
    if (options.first() == "--size" && options.last() == "36x36") {
      const Run same =
          Cli({"acquire", "--scene", "lightfield-3x3", "--calibration", calib, "--size", "28x28",
               "--max-patterns", "4", "--validate", "0", "--quiet"});
      QVERIFY2(same.code == 0, qPrintable(same.err));
    }
  }

  void optionsAreNamed_data() {
    QTest::addColumn<QStringList>("options");
    QTest::addColumn<QString>("words");
    QTest::newRow("--views 3") << QStringList{"--views", "3"}
                               << "--views '3' is not of the form WxH: give 3x3 for a mirror "
                                  "array, 1x1 for a plain coaxial rig";
    QTest::newRow("--views 2x2") << QStringList{"--views", "2x2"}
                                 << "--views 2x2: the virtual lab's mirror array has 3x3 views";
    QTest::newRow("--size 3") << QStringList{"--size", "3"} << "--size '3' is not of the form WxH";
    QTest::newRow("--misalignment-x 60")
        << QStringList{"--misalignment-x", "60"}
        << "--misalignment-x 60: the simulated camera moves at most 50 camera pixels either way";
    QTest::newRow("a rig's --size 6x6")
        << QStringList{"--camera", "virtual:plane", "--views", "3x3", "--size", "6x6"}
        << "--size 6x6: 3x3 views need at least 3x3 rays each (the symmetry check's blocks are a "
           "third of a view); the smallest size that works is --size 9x9";
  }
  void optionsAreNamed() {
    QFETCH(QStringList, options);
    QFETCH(QString, words);
    const QString dir = FreshDir("options");
    const Run r = Cli(QStringList{"calibrate", "--out", dir + "/cal.json"} + options);
    QVERIFY(r.code != 0);
    QVERIFY2(r.err.contains(words), qPrintable(r.err));
    if (options.first() == "--views") QVERIFY2(!r.err.contains("--size"), qPrintable(r.err));
    QVERIFY(Files(dir).isEmpty());
  }

  // A calibration whose camera noise is 100 times off in gain (the variance it claims 100 times
  // too large): the validation's noise check finds it, and the tensor is marked suspect in the
  // output, the JSON and the tensor file, which relight warns of.
  void wrongNoiseMarksTheTensorSuspect() {
    const QString dir = Dir() + "/wrong-noise";
    QDir().mkpath(dir);
    QFile in(Calibration28());
    QVERIFY(in.open(QIODevice::ReadOnly));
    QJsonObject cal = QJsonDocument::fromJson(in.readAll()).object();
    QJsonObject noise = cal["camera_noise"].toObject();
    QVERIFY(noise["measured"].toBool());
    noise["gain_dn_per_e"] = noise["gain_dn_per_e"].toDouble() * 100;
    cal["camera_noise"] = noise;
    const QString wrong = dir + "/cal.json";
    for (const QString& map : QDir(QFileInfo(in.fileName()).path()).entryList({"*.exr"}, QDir::Files)) {
      QFile::remove(dir + "/" + map);
      QVERIFY(QFile::copy(QFileInfo(in.fileName()).path() + "/" + map, dir + "/" + map));
    }
    QFile out(wrong);
    QVERIFY(out.open(QIODevice::WriteOnly | QIODevice::Truncate));
    out.write(QJsonDocument(cal).toJson());
    out.close();
    const QString tensor = dir + "/t.h5", json = dir + "/r.json", png = dir + "/p.png";
    const Run a = Cli({"acquire", "--scene", "lightfield-3x3", "--calibration", wrong, "--validate", "4",
                       "--quiet", "--tensor", tensor, "--json", json});
    QVERIFY2(a.code == 0, qPrintable(a.out + a.err));
    QVERIFY2(a.out.contains("SUSPECT TENSOR:"), qPrintable(a.out));
    QFile report(json);
    QVERIFY(report.open(QIODevice::ReadOnly));
    const QJsonObject r = QJsonDocument::fromJson(report.readAll()).object();
    QVERIFY(r["suspect"].toBool());
    QVERIFY2(r["suspect_reason"].toString().contains("claimed noise"), qPrintable(r["suspect_reason"].toString()));
    QVERIFY(r["guard"].toObject().contains("guarded"));
    QCOMPARE(Cli({"make-pattern", "--kind", "flood", "--size", QString("%1x%2").arg(r["width"].toInt()).arg(r["height"].toInt()),
                  "--out", png}).code, 0);
    const Run relit = Cli({"relight", "--tensor", tensor, "--pattern", png, "--out", dir + "/relit.exr"});
    QVERIFY2(relit.code == 0, qPrintable(relit.err));
    QVERIFY2(relit.err.contains("is a suspect tensor: "), qPrintable(relit.err));
  }

  void renamedCalibrationFindsItsMaps() {
    const QString dir = FreshDir("renamed");
    const Run c = Cli({"calibrate", "--size", "28x28", "--out", dir + "/cal.json"});
    QVERIFY2(c.code == 0, qPrintable(c.err));
    auto acquire = [](const QString& json) {
      return Cli({"acquire", "--scene", "lightfield-3x3", "--calibration", json, "--max-patterns",
                  "4", "--validate", "0", "--quiet"});
    };
    // The JSON renamed alone: its maps keep their names beside it.
    QVERIFY(QFile::rename(dir + "/cal.json", dir + "/lab.json"));
    Run a = acquire(dir + "/lab.json");
    QVERIFY2(a.code == 0, qPrintable(a.err));
    // All three renamed together, and moved to another directory.
    const QString moved = FreshDir("renamed_moved");
    QVERIFY(QFile::rename(dir + "/lab.json", moved + "/rig.json"));
    QVERIFY(QFile::rename(dir + "/cal.projector.exr", moved + "/rig.projector.exr"));
    QVERIFY(QFile::rename(dir + "/cal.camera.exr", moved + "/rig.camera.exr"));
    a = acquire(moved + "/rig.json");
    QVERIFY2(a.code == 0, qPrintable(a.err));
    // A map deleted: named, with where it was looked for and what to do.
    QVERIFY(QFile::remove(moved + "/rig.camera.exr"));
    const QString report = moved + "/report.json";
    const Run r = Cli({"acquire", "--scene", "lightfield-3x3", "--calibration", moved + "/rig.json",
                       "--json", report, "--quiet"});
    QVERIFY(r.code != 0);
    QVERIFY2(r.err.contains(moved +
                            "/rig.json: cannot read its map: its camera map is missing "
                            "(looked in '" +
                            moved +
                            "' for 'cal.camera.exr', the name it "
                            "was written with, and for 'rig.camera.exr', the name that "
                            "goes with rig.json); keep the two .exr maps in the directory "
                            "of the JSON"),
             qPrintable(r.err));
    QVERIFY(r.err.contains("or calibrate again"));
    QVERIFY(!QFile::exists(report));
  }

  void virtualCameraIsOneDeviceWhateverTheScene() {
    // The hardware layer's virtual camera calibrated in front of one scene measures another:
    // the scene is not part of the camera's identity.
    const QString dir = FreshDir("virtual_camera");
    const QString calib = dir + "/rig.json";
    const Run c = Cli({"calibrate", "--camera", "virtual:subsurface", "--views", "1x1", "--size",
                       "32x32", "--out", calib});
    QVERIFY2(c.code == 0, qPrintable(c.out + c.err));
    const Run a = Cli({"acquire", "--camera", "virtual:plane", "--calibration", calib,
                       "--max-patterns", "4", "--validate", "0", "--quiet"});
    QVERIFY2(a.code == 0, qPrintable(a.err));
    QVERIFY2(a.out.contains("measured in the calibration's 32x32 rays"), qPrintable(a.out));
  }
};

SP_TEST_MAIN(TestCliCalibrate)
#include "test_cli_calibrate.moc"
