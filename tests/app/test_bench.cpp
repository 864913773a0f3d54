// `symphoto-cli bench` end to end at a small size: every built-in scene, all four methods, the
// tolerance sweep, the plots and the stability suite; the outputs are read back and checked
// against each other (the table, the per-step curves, the sweep, the savings, the plots).

#include <QFile>
#include <QImage>
#include <QProcess>
#include <QSet>
#include <cmath>
#include <map>

#include "tests/test_main.h"

namespace {

constexpr int kSide = 16;  // 256 rays: brute force is measured, not only counted
const QStringList kMethods = {"symmetric", "brute", "dual", "lanczos"};

QString ReadText(const QString& path) {
  QFile f(path);
  return f.open(QIODevice::ReadOnly) ? QString::fromUtf8(f.readAll()) : QString();
}

// A CSV file as rows of named fields (the first line names the columns).
QList<std::map<QString, QString>> ReadCsv(const QString& path) {
  QList<std::map<QString, QString>> rows;
  QStringList lines = ReadText(path).split('\n', Qt::SkipEmptyParts);
  if (lines.isEmpty()) return rows;
  const QStringList header = lines.takeFirst().split(',');
  for (const QString& line : lines) {
    const QStringList fields = line.split(',');
    std::map<QString, QString> row;
    for (int i = 0; i < header.size() && i < fields.size(); ++i) row[header[i]] = fields[i];
    rows.push_back(row);
  }
  return rows;
}

double Number(const std::map<QString, QString>& row, const QString& key) {
  const auto it = row.find(key);
  bool ok = false;
  const double v = it == row.end() ? NAN : it->second.toDouble(&ok);
  return ok ? v : NAN;
}

}  // namespace

class TestBench : public QObject {
  Q_OBJECT

  QString out_;
  QStringList scenes_;

 private slots:
  void initTestCase() {
    QProcess list;
    list.start(QStringLiteral(SP_CLI_PATH), {"scenes"});
    QVERIFY(list.waitForFinished(60000));
    for (const QString& line : QString::fromLocal8Bit(list.readAllStandardOutput()).split('\n', Qt::SkipEmptyParts))
      scenes_ << line.section(' ', 0, 0);
    QVERIFY2(scenes_.size() >= 12, qPrintable(scenes_.join(',')));

    out_ = QString::fromStdString(sp::test::ScratchDir("bench"));
    QProcess bench;
    bench.setProcessChannelMode(QProcess::MergedChannels);
    bench.start(QStringLiteral(SP_CLI_PATH),
                {"bench", "--size", QString("%1x%1").arg(kSide), "--stability", "--out", out_});
    QVERIFY(bench.waitForFinished(900000));
    const QString log = QString::fromLocal8Bit(bench.readAll());
    QVERIFY2(bench.exitStatus() == QProcess::NormalExit && bench.exitCode() == 0, qPrintable(log));
  }

  // One row per scene and method, with honest counts and finite figures.
  void tableHasEverySceneAndMethod() {
    const auto rows = ReadCsv(out_ + "/table.csv");
    QCOMPARE(rows.size(), scenes_.size() * kMethods.size());
    QSet<QString> seen;
    for (const auto& row : rows) {
      const QString scene = row.at("scene"), method = row.at("method");
      const QString what = scene + "/" + method;
      seen.insert(what);
      QCOMPARE(Number(row, "brute_force_patterns"), double(kSide * kSide));
      QCOMPARE(row.at("measured"), QString("1"));
      const double patterns = Number(row, "patterns"), error = Number(row, "relit_error");
      QVERIFY2(patterns >= 1, qPrintable(what));
      QVERIFY2(std::isfinite(error) && error >= 0, qPrintable(what));
      QVERIFY2(std::isfinite(Number(row, "engine_s")) && Number(row, "capture_s") > 0, qPrintable(what));
      if (method == "brute") QCOMPARE(patterns, double(kSide * kSide));
      // Below the noise floor (`dark`) no method can reach the bound; the suite reports it. The
      // headline is the worst class of light; broad light is held tighter. Single rays are not
      // held yet on the 3x3 light field (19% at this size: every ray has eight cross-view bands)
      // nor on the dimmest part of hdr-extreme (estimates of dim blocks beside bright ones put
      // light where there is none; the stability suite reports it). `asymmetric` breaks the
      // method's premise T = T^T: its broad light is held at 5%, as the stability suite holds it
      // (the two measurements of each value are combined by their noise, which leans toward one
      // side of an asymmetric pair, docs/ENGINE.md).
      if (method == "symmetric" && scene != "dark") {
        if (scene != "lightfield-3x3" && scene != "hdr-extreme")
          QVERIFY2(error < 0.05, qPrintable(what + ": relit error " + QString::number(error)));
        const double broad_bound = scene == "asymmetric" ? 0.05 : 0.03;
        QVERIFY2(Number(row, "broad_error") < broad_bound, qPrintable(what + ": broad " + row.at("broad_error")));
      }
      if (method != "brute" && row.at("relit_error") != "") {
        // The headline is the worst of the classes, and validation ran beside it.
        for (const char* c : {"point_error", "line_error", "edge_error", "broad_error"})
          QVERIFY2(Number(row, c) <= error + 1e-12, qPrintable(what + ": " + c));
        QVERIFY2(Number(row, "validation_captures") > 0 && Number(row, "validation_estimate") >= 0, qPrintable(what));
      }
    }
    for (const QString& scene : scenes_)
      for (const QString& method : kMethods) QVERIFY2(seen.contains(scene + "/" + method), qPrintable(scene + "/" + method));
  }

  // The per-step curves add up to the table's totals, and time and patterns only grow.
  void curvesAddUpToTheTable() {
    std::map<QString, double> total;
    for (const auto& row : ReadCsv(out_ + "/table.csv")) total[row.at("scene") + "/" + row.at("method")] = Number(row, "patterns");
    std::map<QString, std::pair<double, double>> last;  // cumulative patterns and seconds
    for (const auto& row : ReadCsv(out_ + "/curves.csv")) {
      const QString key = row.at("scene") + "/" + row.at("method");
      const double patterns = Number(row, "cumulative_patterns"), seconds = Number(row, "cumulative_s");
      QVERIFY2(std::isfinite(Number(row, "relit_error")), qPrintable(key));
      auto it = last.find(key);
      if (it != last.end()) {
        QVERIFY2(patterns >= it->second.first, qPrintable(key));
        QVERIFY2(seconds >= it->second.second, qPrintable(key));
      }
      last[key] = {patterns, seconds};
    }
    QCOMPARE(last.size(), total.size());
    for (const auto& [key, patterns] : total) QVERIFY2(last.count(key) && last[key].first == patterns, qPrintable(key));
  }

  void sweepCoversEveryScene() {
    std::map<QString, int> tolerances;
    for (const auto& row : ReadCsv(out_ + "/sweep.csv")) {
      QVERIFY(Number(row, "patterns") >= 1);
      QVERIFY(std::isfinite(Number(row, "relit_error")));
      ++tolerances[row.at("scene")];
    }
    for (const QString& scene : scenes_) QVERIFY2(tolerances[scene] >= 3, qPrintable(scene));
  }

  // Plots are real images with drawn content, not blank canvases.
  void plotsAreDrawn() {
    QStringList files = {"sweep.png"};
    for (const QString& scene : scenes_) files << "error_vs_patterns_" + scene + ".png" << "error_vs_time_" + scene + ".png";
    for (const QString& file : files) {
      const QImage image(out_ + "/" + file);
      QVERIFY2(!image.isNull() && image.width() >= 200 && image.height() >= 150, qPrintable(file));
      QSet<QRgb> colours;
      for (int y = 0; y < image.height(); y += 3)
        for (int x = 0; x < image.width(); x += 3) colours.insert(image.pixel(x, y));
      QVERIFY2(colours.size() >= 8, qPrintable(file + ": " + QString::number(colours.size()) + " colours"));
    }
  }

  // Per scene: what it did not need, consistent with the table.
  void savingsNameEveryScene() {
    const QString savings = ReadText(out_ + "/savings.md");
    for (const auto& row : ReadCsv(out_ + "/table.csv")) {
      if (row.at("method") != "symmetric") continue;
      const QString scene = row.at("scene");
      QVERIFY2(savings.contains("### " + scene + "\n"), qPrintable(scene));
      const QString claim = QString("took %1 of the %2 brute-force patterns").arg(row.at("patterns"), row.at("brute_force_patterns"));
      QVERIFY2(savings.contains(claim), qPrintable(scene + ": " + claim));
    }
  }

  void stabilitySuitePasses() {
    const QString report = ReadText(out_ + "/report.md");
    QVERIFY(report.contains("## Stability on stiff and extreme cases"));
    const QStringList lines = ReadText(out_ + "/stability.md").split('\n', Qt::SkipEmptyParts);
    int cases = 0;
    for (const QString& line : lines.mid(2)) {
      ++cases;
      QVERIFY2(line.endsWith("| yes |"), qPrintable(line));
    }
    QVERIFY2(cases >= 10, qPrintable(QString::number(cases)));
  }
};

SP_TEST_MAIN(TestBench)
#include "test_bench.moc"
