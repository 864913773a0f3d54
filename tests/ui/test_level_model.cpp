// The per-level table model: rows appended live, formatted and raw values, model invariants.

#include <QAbstractItemModelTester>
#include <QSignalSpy>

#include "tests/ui/ui_test_main.h"
#include "ui/acquisition/level_table_model.h"

using sp::core::LevelStats;
using sp::ui::LevelTableModel;

class TestLevelModel : public QObject {
  Q_OBJECT

 private slots:
  void rowsAppendOneLevelAtATime() {
    LevelTableModel model;
    QAbstractItemModelTester tester(&model, QAbstractItemModelTester::FailureReportingMode::QtTest);
    QSignalSpy inserted(&model, &QAbstractItemModel::rowsInserted);
    for (int l = 0; l < 4; ++l) {
      LevelStats s;
      s.level = l;
      s.patterns = 1 << (2 * l);
      s.rank1 = 10 * l;
      s.relit_error = l == 0 ? -1 : 0.1 / l;
      s.engine_s = 0.002 * l;
      s.storage_bytes = 1500 * l;
      model.appendLevel(s);
      QCOMPARE(model.rowCount(), l + 1);
      QCOMPARE(inserted.count(), l + 1);
      QCOMPARE(inserted.last().at(1).toInt(), l);
      QCOMPARE(inserted.last().at(2).toInt(), l);
    }
    QCOMPARE(model.columnCount(), int(LevelTableModel::kColumnCount));
    QCOMPARE(model.totalPatterns(), int64_t(1 + 4 + 16 + 64));
    QCOMPARE(model.data(model.index(3, LevelTableModel::kPatterns), Qt::UserRole).toDouble(), 64.0);
    QCOMPARE(model.data(model.index(2, LevelTableModel::kRank1)).toString(), QStringLiteral("20"));
    QCOMPARE(model.data(model.index(0, LevelTableModel::kRelitError)).toString(),
             QStringLiteral("\u2013"));
    QCOMPARE(model.data(model.index(2, LevelTableModel::kRelitError)).toString(),
             QStringLiteral("5.00 %"));
    QCOMPARE(model.data(model.index(1, LevelTableModel::kEngineSeconds)).toString(),
             QStringLiteral("2.0 ms"));
    QCOMPARE(model.data(model.index(2, LevelTableModel::kStorage)).toString(),
             QStringLiteral("2.9 KB"));
    QVERIFY(!model.headerData(LevelTableModel::kRank1, Qt::Horizontal, Qt::ToolTipRole)
                 .toString()
                 .isEmpty());
    QVERIFY(!model.data(model.index(4, 0)).isValid());
    model.clear();
    QCOMPARE(model.rowCount(), 0);
  }
};

SP_UI_TEST_MAIN(TestLevelModel)
#include "test_level_model.moc"
