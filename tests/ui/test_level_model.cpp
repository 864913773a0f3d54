// The Levels dock's parts: the per-level table model (rows appended live, formatted and raw
// values, the errors by class of light, model invariants) and the error chart (a curve per
// class for the current run, headlines only for earlier ones).

#include <QAbstractItemModelTester>
#include <QSignalSpy>
#include <QtCharts/QChart>
#include <QtCharts/QLegend>
#include <QtCharts/QLegendMarker>
#include <QtCharts/QLineSeries>
#include <QSet>

#include "tests/ui/ui_test_main.h"
#include "ui/acquisition/error_chart.h"
#include "ui/acquisition/level_table_model.h"

using sp::core::LevelStats;
using sp::core::LightClass;
using sp::ui::ErrorChart;
using sp::ui::LevelTableModel;

namespace {

// A level whose errors by class are set (level > 0) or absent (level 0, no ground truth yet).
LevelStats Level(int l) {
  LevelStats s;
  s.level = l;
  s.patterns = 1 << (2 * l);
  s.rank1 = 10 * l;
  s.engine_s = 0.002 * l;
  s.storage_bytes = 1500 * l;
  s.missing_light = 0.001 * l;
  s.saturated = l == 0 ? 1234 : 0;
  s.clique_bound = 3 * l;
  if (l == 0) return s;
  s.error.classes[size_t(LightClass::kPoint)].rms = 0.4 / l;
  s.error.classes[size_t(LightClass::kLine)].rms = 0.25 / l;
  s.error.classes[size_t(LightClass::kSmooth)].rms = 0.01 / l;
  s.error.headline = 0.4 / l;
  s.error.broad = 0.03 / l;
  s.relit_error = s.error.headline;
  return s;
}

}  // namespace

class TestLevelModel : public QObject {
  Q_OBJECT

 private slots:
  void rowsAppendOneLevelAtATime() {
    LevelTableModel model;
    QAbstractItemModelTester tester(&model, QAbstractItemModelTester::FailureReportingMode::QtTest);
    QSignalSpy inserted(&model, &QAbstractItemModel::rowsInserted);
    for (int l = 0; l < 4; ++l) {
      model.appendLevel(Level(l));
      QCOMPARE(model.rowCount(), l + 1);
      QCOMPARE(inserted.count(), l + 1);
      QCOMPARE(inserted.last().at(1).toInt(), l);
      QCOMPARE(inserted.last().at(2).toInt(), l);
    }
    QCOMPARE(model.columnCount(), int(LevelTableModel::kColumnCount));
    QCOMPARE(model.totalPatterns(), int64_t(1 + 4 + 16 + 64));
    QCOMPARE(model.data(model.index(3, LevelTableModel::kPatterns), Qt::UserRole).toDouble(), 64.0);
    QCOMPARE(model.data(model.index(2, LevelTableModel::kRank1)).toString(), QStringLiteral("20"));
    QCOMPARE(model.data(model.index(1, LevelTableModel::kEngineSeconds)).toString(),
             QStringLiteral("2.0 ms"));
    QCOMPARE(model.data(model.index(2, LevelTableModel::kStorage)).toString(),
             QStringLiteral("2.9 KB"));
    // Missing light is measured without ground truth: level 0 has it too.
    QCOMPARE(model.data(model.index(2, LevelTableModel::kMissingLight)).toString(), QStringLiteral("0.200 %"));
    QCOMPARE(model.data(model.index(0, LevelTableModel::kMissingLight)).toString(), QStringLiteral("0.000 %"));
    QCOMPARE(model.data(model.index(3, LevelTableModel::kMissingLight), Qt::UserRole).toDouble(), 0.003);
    QCOMPARE(model.data(model.index(0, LevelTableModel::kSaturated)).toString(), QLocale().toString(1234));
    QCOMPARE(model.data(model.index(1, LevelTableModel::kSaturated)).toString(), QStringLiteral("0"));
    QCOMPARE(model.data(model.index(3, LevelTableModel::kCliqueBound), Qt::UserRole).toDouble(), 9.0);
    QVERIFY(!model.headerData(LevelTableModel::kRank1, Qt::Horizontal, Qt::ToolTipRole)
                 .toString()
                 .isEmpty());
    QVERIFY(!model.data(model.index(4, 0)).isValid());
    model.clear();
    QCOMPARE(model.rowCount(), 0);
  }

  void errorColumnsShowEachClassOfLight() {
    LevelTableModel model;
    for (int l = 0; l < 4; ++l) model.appendLevel(Level(l));
    auto text = [&](int row, int column) { return model.data(model.index(row, column)).toString(); };
    auto raw = [&](int row, int column) {
      return model.data(model.index(row, column), Qt::UserRole).toDouble();
    };
    // The class columns follow the headline, in this order.
    QCOMPARE(int(LevelTableModel::kPointError), LevelTableModel::kRelitError + 1);
    QCOMPARE(int(LevelTableModel::kLineError), LevelTableModel::kRelitError + 2);
    QCOMPARE(int(LevelTableModel::kBroadError), LevelTableModel::kRelitError + 3);
    // Level 0 has no ground truth yet: a dash, and -1 underneath.
    for (int c : {LevelTableModel::kRelitError, LevelTableModel::kPointError,
                  LevelTableModel::kLineError, LevelTableModel::kBroadError}) {
      QCOMPARE(text(0, c), QStringLiteral("\u2013"));
      QCOMPARE(raw(0, c), -1.0);
    }
    // Level 2: headline 20 %, point 20 %, line 12.5 %, broad 1.5 %.
    QCOMPARE(text(2, LevelTableModel::kRelitError), QStringLiteral("20.00 %"));
    QCOMPARE(text(2, LevelTableModel::kPointError), QStringLiteral("20.00 %"));
    QCOMPARE(text(2, LevelTableModel::kLineError), QStringLiteral("12.50 %"));
    QCOMPARE(text(2, LevelTableModel::kBroadError), QStringLiteral("1.50 %"));
    QCOMPARE(text(3, LevelTableModel::kBroadError), QStringLiteral("1.00 %"));
    QCOMPARE(raw(2, LevelTableModel::kRelitError), 0.2);
    QCOMPARE(raw(2, LevelTableModel::kPointError), 0.2);
    QCOMPARE(raw(3, LevelTableModel::kLineError), 0.25 / 3);
    QCOMPARE(raw(1, LevelTableModel::kBroadError), 0.03);
    // The headline's header says what it is; every error column explains itself.
    const QString headline =
        model.headerData(LevelTableModel::kRelitError, Qt::Horizontal).toString();
    QVERIFY2(headline.contains(QStringLiteral("worst")), qPrintable(headline));
    QVERIFY(model.headerData(LevelTableModel::kRelitError, Qt::Horizontal, Qt::ToolTipRole)
                .toString()
                .contains(QStringLiteral("floodlit")));
    QVERIFY(model.headerData(LevelTableModel::kPointError, Qt::Horizontal)
                .toString()
                .contains(QStringLiteral("Point")));
    QVERIFY(model.headerData(LevelTableModel::kLineError, Qt::Horizontal)
                .toString()
                .contains(QStringLiteral("Line")));
    QVERIFY(model.headerData(LevelTableModel::kBroadError, Qt::Horizontal, Qt::ToolTipRole)
                .toString()
                .contains(QStringLiteral("mosaic")));
    QCOMPARE(model.data(model.index(2, LevelTableModel::kLineError), Qt::ToolTipRole).toString(),
             model.headerData(LevelTableModel::kLineError, Qt::Horizontal, Qt::ToolTipRole)
                 .toString());
  }

  void chartDrawsEveryClassOfTheCurrentRun() {
    ErrorChart chart;
    chart.resize(600, 400);
    chart.beginRun(QStringLiteral("symmetric \u00b7 groove-textured 16x16"),
                   QStringLiteral("symmetric"));
    QCOMPARE(chart.seriesCount(), int(ErrorChart::kCurveCount));
    QCOMPARE(chart.curveName(ErrorChart::kHeadline),
             QStringLiteral("symmetric \u00b7 groove-textured 16x16"));
    QCOMPARE(chart.curveName(ErrorChart::kPoint), QStringLiteral("symmetric: point"));
    QCOMPARE(chart.curveName(ErrorChart::kLine), QStringLiteral("symmetric: line"));
    QCOMPARE(chart.curveName(ErrorChart::kBroad), QStringLiteral("symmetric: broad"));
    for (int l = 0; l < 4; ++l) chart.addLevel(0.5 * (l + 1), Level(l));
    // Level 0 has no error: three points per curve, at the levels' times.
    for (int c = 0; c < ErrorChart::kCurveCount; ++c)
      QCOMPARE(chart.pointCount(ErrorChart::Curve(c)), 3);
    const QList<QPointF> point = chart.points(ErrorChart::kPoint);
    const QList<QPointF> line = chart.points(ErrorChart::kLine);
    const QList<QPointF> broad = chart.points(ErrorChart::kBroad);
    const QList<QPointF> headline = chart.points(ErrorChart::kHeadline);
    for (int k = 0; k < 3; ++k) {
      const int l = k + 1;
      QCOMPARE(point[k], QPointF(0.5 * (l + 1), 0.4 / l));
      QCOMPARE(line[k], QPointF(0.5 * (l + 1), 0.25 / l));
      QCOMPARE(broad[k], QPointF(0.5 * (l + 1), 0.03 / l));
      QCOMPARE(headline[k], QPointF(0.5 * (l + 1), 0.4 / l));
    }
    // The pens differ between curves, so the four curves of one colour stay apart; each has its
    // own legend entry (the headline's level dots have none).
    QSet<int> styles;
    for (QAbstractSeries* s : chart.chart()->series())
      if (auto* l = qobject_cast<QLineSeries*>(s)) styles.insert(int(l->pen().style()));
    QCOMPARE(styles.size(), int(ErrorChart::kCurveCount));
    auto visible_markers = [&] {
      QCoreApplication::processEvents();  // the legend redoes its markers when series change
      int n = 0;
      for (QLegendMarker* m : chart.chart()->legend()->markers()) n += m->isVisible() ? 1 : 0;
      return n;
    };
    QCOMPARE(visible_markers(), 4);
    // addPoint still adds to the headline only.
    chart.addPoint(5, 0.05);
    QCOMPARE(chart.pointCount(ErrorChart::kHeadline), 4);
    QCOMPARE(chart.pointCount(ErrorChart::kPoint), 3);
    QCOMPARE(chart.totalPoints(), 4);

    // A second run: the first keeps its headline only, the new one has all four curves.
    chart.beginRun(QStringLiteral("dual \u00b7 groove-textured 16x16"), QStringLiteral("dual"));
    QCOMPARE(chart.runCount(), 2);
    QCOMPARE(chart.seriesCount(), 1 + int(ErrorChart::kCurveCount));
    QCOMPARE(visible_markers(), 5);
    QCOMPARE(chart.curveName(ErrorChart::kLine), QStringLiteral("dual: line"));
    QCOMPARE(chart.pointCount(ErrorChart::kPoint), 0);
    chart.addLevel(1, Level(1));
    QCOMPARE(chart.pointCount(ErrorChart::kLine), 1);
    QCOMPARE(chart.totalPoints(), 5);  // the first run's 4 headline points, the second's 1
    // At most kMaxRuns runs are compared; the oldest go first.
    for (int r = 0; r < ErrorChart::kMaxRuns + 2; ++r) chart.beginRun(QStringLiteral("run"));
    QCOMPARE(chart.runCount(), int(ErrorChart::kMaxRuns));
    QCOMPARE(chart.seriesCount(), ErrorChart::kMaxRuns - 1 + int(ErrorChart::kCurveCount));
    QCOMPARE(chart.totalPoints(), 0);
    // Without a short name the class curves are named after the run.
    QCOMPARE(chart.curveName(ErrorChart::kPoint), QStringLiteral("run: point"));
    chart.clearRuns();
    QCOMPARE(chart.runCount(), 0);
    QCOMPARE(chart.seriesCount(), 0);
    QCOMPARE(chart.pointCount(), 0);
  }
};

SP_UI_TEST_MAIN(TestLevelModel)
#include "test_level_model.moc"
