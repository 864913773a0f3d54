#include "ui/hierarchy/level_bars.h"

#include <QtCharts/QBarCategoryAxis>
#include <QtCharts/QBarSet>
#include <QtCharts/QChart>
#include <QtCharts/QLegend>
#include <QtCharts/QPercentBarSeries>
#include <QtCharts/QStackedBarSeries>
#include <QtCharts/QValueAxis>
#include <algorithm>

#include "ui/image/palette.h"

namespace sp::ui {

namespace {

const char* const kNames[LevelBars::kKindCount] = {"rank-1", "empty", "pixel", "subdivided",
                                                   "unresolved"};
const core::NodeKind kKinds[LevelBars::kKindCount] = {
    core::NodeKind::kRank1, core::NodeKind::kEmpty, core::NodeKind::kPixel,
    core::NodeKind::kSubdivided, core::NodeKind::kUnresolved};

int64_t Count(const LevelCounts& c, int k) {
  switch (k) {
    case LevelBars::kRank1:
      return c.rank1;
    case LevelBars::kEmpty:
      return c.empty;
    case LevelBars::kPixel:
      return c.pixel;
    case LevelBars::kSubdivided:
      return c.subdivided;
    default:
      return c.unresolved;
  }
}

}  // namespace

LevelBars::LevelBars(QWidget* parent) : QChartView(parent) {
  auto* chart = new QChart;
  chart->setAnimationOptions(QChart::NoAnimation);
  chart->legend()->setAlignment(Qt::AlignBottom);
  chart->setMargins(QMargins(4, 4, 4, 4));
  chart->setBackgroundRoundness(0);
  QFont title = chart->titleFont();
  title.setBold(true);
  chart->setTitleFont(title);
  setChart(chart);
  setRenderHint(QPainter::Antialiasing);
  setMinimumSize(300, 220);
  rebuild();
}

void LevelBars::setCounts(const std::vector<LevelCounts>& counts) {
  counts_ = counts;
  rebuild();
}

void LevelBars::setPercent(bool percent) {
  percent_ = percent;
  rebuild();
}

double LevelBars::barValue(int level, Kind kind) const {
  if (level < 0 || level >= levelCount() || kind < 0 || kind >= kKindCount) return 0;
  return sets_.empty() ? 0 : sets_[size_t(kind)]->at(level);
}

void LevelBars::rebuild() {
  QChart* c = chart();
  c->removeAllSeries();
  for (QAbstractAxis* a : c->axes()) {
    c->removeAxis(a);
    delete a;
  }
  sets_.clear();
  c->setTitle(percent_ ? tr("Nodes per level (share of the level, Fig. 9)")
                       : tr("Nodes per level"));
  QAbstractBarSeries* series = percent_ ? static_cast<QAbstractBarSeries*>(new QPercentBarSeries)
                                        : static_cast<QAbstractBarSeries*>(new QStackedBarSeries);
  series->setBarWidth(0.8);
  for (int k = 0; k < kKindCount; ++k) {
    auto* set = new QBarSet(tr(kNames[k]));
    const QColor col = NodeKindColour(kKinds[k]);
    set->setColor(col);
    set->setBorderColor(k == kSubdivided ? QColor(0x9a, 0x9e, 0xa6) : col.darker(115));
    for (const LevelCounts& lc : counts_) set->append(double(Count(lc, k)));
    sets_.push_back(set);
    series->append(set);
  }
  c->addSeries(series);
  auto* x = new QBarCategoryAxis;
  QStringList levels;
  for (const LevelCounts& lc : counts_) levels << QString::number(lc.level);
  x->append(levels);
  x->setTitleText(tr("level"));
  auto* y = new QValueAxis;
  y->setLabelFormat(percent_ ? "%.0f%%" : "%.0f");
  int64_t peak = 1;
  for (const LevelCounts& lc : counts_) peak = std::max(peak, lc.total());
  y->setRange(0, percent_ ? 100 : double(peak));
  y->setTitleText(percent_ ? tr("share") : tr("nodes"));
  c->addAxis(x, Qt::AlignBottom);
  c->addAxis(y, Qt::AlignLeft);
  series->attachAxis(x);
  series->attachAxis(y);
}

}  // namespace sp::ui
