// The hierarchy visualizer: per-level counts match the tensor's, the scanline slice holds T's
// entries, a click on the block map selects the node that holds the entry and shows its factors.

#include <QSignalSpy>

#include "tests/ui/ui_test_main.h"
#include "ui/hierarchy/hierarchy_analysis.h"
#include "ui/hierarchy/hierarchy_view.h"
#include "ui/hierarchy/level_bars.h"
#include "ui/image/image_view.h"

using namespace sp::ui;
using sp::core::Image;

class TestHierarchy : public QObject {
  Q_OBJECT

 private slots:
  void initTestCase() { tensor_ = sp::test::SmallTensor(); }

  void countsByLevelSumToTheTensorsCounts() {
    const auto levels = CountNodesByLevel(*tensor_);
    const sp::core::TensorCounts c = tensor_->counts();
    LevelCounts sum;
    for (size_t l = 0; l < levels.size(); ++l) {
      QCOMPARE(levels[l].level, int(l));
      sum.rank1 += levels[l].rank1;
      sum.empty += levels[l].empty;
      sum.pixel += levels[l].pixel;
      sum.subdivided += levels[l].subdivided;
      sum.unresolved += levels[l].unresolved;
    }
    QCOMPARE(sum.rank1, c.rank1);
    QCOMPARE(sum.empty, c.empty);
    QCOMPARE(sum.pixel, c.pixel);
    QCOMPARE(sum.subdivided, c.subdivided);
    QCOMPARE(sum.unresolved, c.unresolved);
    QCOMPARE(levels[0].subdivided, int64_t(1));  // the root
    QVERIFY(c.rank1 > 0 && c.empty > 0);
  }

  void sliceHoldsTheEntriesOfT() {
    const int W = tensor_->width(), y = 7;
    const ScanlineSlice s = SliceScanline(*tensor_, y);
    QCOMPARE(s.width, W);
    for (int32_t n : s.node) QVERIFY(n >= 0);
    // Column j of T on the scanline: the rendering of a unit pattern at projector ray (j, y).
    for (int j : {0, 5, 11, 15}) {
      Image e = Image::Zero(tensor_->rays(), 1);
      e(int64_t(y) * W + j, 0) = 1;
      const Image column = tensor_->Render(e);
      for (int i = 0; i < W; ++i)
        for (int c = 0; c < tensor_->channels(); ++c)
          QVERIFY(std::abs(s.value(int64_t(i) * W + j, c) - column(int64_t(y) * W + i, c)) <=
                  1e-6 * std::max(1.0, std::abs(column(int64_t(y) * W + i, c))));
    }
    // Symmetric, as T is.
    for (int i = 0; i < W; ++i)
      for (int j = 0; j < W; ++j)
        QVERIFY(std::abs(s.value(int64_t(i) * W + j, 0) - s.value(int64_t(j) * W + i, 0)) < 1e-5);
  }

  void viewShowsCountsSliceAndFactors() {
    HierarchyView view;
    view.resize(1200, 800);
    view.show();
    QSignalSpy counts(&view, &HierarchyView::countsShown);
    QSignalSpy slices(&view, &HierarchyView::sliceShown);
    QSignalSpy selected(&view, &HierarchyView::nodeSelected);
    view.setTensor(tensor_);
    QTRY_VERIFY(view.countsUpToDate() && view.sliceUpToDate());
    const auto expected = CountNodesByLevel(*tensor_);
    LevelBars* bars = view.levelBars();
    QCOMPARE(bars->levelCount(), int(expected.size()));
    for (int l = 0; l < bars->levelCount(); ++l) {
      QCOMPARE(bars->barValue(l, LevelBars::kRank1), double(expected[size_t(l)].rank1));
      QCOMPARE(bars->barValue(l, LevelBars::kEmpty), double(expected[size_t(l)].empty));
      QCOMPARE(bars->barValue(l, LevelBars::kPixel), double(expected[size_t(l)].pixel));
      QCOMPARE(bars->barValue(l, LevelBars::kSubdivided), double(expected[size_t(l)].subdivided));
    }
    bars->setPercent(false);
    QCOMPARE(bars->barValue(1, LevelBars::kSubdivided), double(expected[1].subdivided));

    view.setScanline(3);
    QTRY_VERIFY(view.sliceUpToDate() && view.slice()->y == 3);
    QVERIFY(slices.count() >= 1);
    // Click the map at (projector x 13, camera x 2): the off-diagonal node holding T[(2,3),(13,3)].
    ImageView* map = view.levelMap();
    QCOMPARE(map->image().width(), tensor_->width());
    const QPoint at = map->imageToWidget().map(QPointF(13.5, 2.5)).toPoint();
    QTest::mouseClick(map, Qt::LeftButton, Qt::NoModifier, at);
    QCOMPARE(selected.count(), 1);
    const int node = selected.first().at(0).toInt();
    QCOMPARE(node, view.slice()->NodeAt(2, 13));
    QCOMPARE(view.selectedNode(), node);
    const sp::core::Node& n = tensor_->node(node);
    const sp::core::Block a = tensor_->tree().block(n.a), b = tensor_->tree().block(n.b);
    QVERIFY((a.contains(2, 3) && b.contains(13, 3)) || (b.contains(2, 3) && a.contains(13, 3)));
    // The c and r images are the node's factors over its blocks.
    if (n.kind == sp::core::NodeKind::kRank1) {
      QCOMPARE(view.factorU()->image().width(), a.w);
      QCOMPARE(view.factorU()->image().height(), a.h);
      QCOMPARE(view.factorV()->image().width(), b.w);
    } else {
      QVERIFY(view.factorU()->image().isNull());
    }
    // A rank-1 node picked on purpose shows both factors.
    for (size_t i = 0; i < tensor_->nodes().size(); ++i)
      if (tensor_->node(int32_t(i)).kind == sp::core::NodeKind::kRank1) {
        view.selectNode(int32_t(i));
        const sp::core::Block ra = tensor_->tree().block(tensor_->node(int32_t(i)).a);
        QCOMPARE(view.factorU()->image().size(), QSize(ra.w, ra.h));
        QVERIFY(!view.factorV()->image().isNull());
        break;
      }
  }

 private:
  std::shared_ptr<const sp::core::HierarchicalTensor> tensor_;
};

SP_UI_TEST_MAIN(TestHierarchy)
#include "test_hierarchy.moc"
