#pragma once

#include <QtCharts/QChartView>
#include <vector>

#include "ui/hierarchy/hierarchy_analysis.h"

QT_BEGIN_NAMESPACE
class QBarSet;
QT_END_NAMESPACE

namespace sp::ui {

// The paper's Fig. 9: one stacked bar per hierarchy level, split into the nodes that became
// rank-1 leaves, empty leaves, pixel leaves, were subdivided, or are still unresolved; as
// percentages of the level's nodes (the figure) or as counts.
//
//   LevelBars bars;
//   bars.setCounts(CountNodesByLevel(tensor));
//
// GUI thread only.
class LevelBars : public QChartView {
  Q_OBJECT

 public:
  enum Kind { kRank1, kEmpty, kPixel, kSubdivided, kUnresolved, kKindCount };

  explicit LevelBars(QWidget* parent = nullptr);
  void setCounts(const std::vector<LevelCounts>& counts);
  void setPercent(bool percent);
  bool percent() const { return percent_; }
  const std::vector<LevelCounts>& counts() const { return counts_; }
  // The value the chart shows for (level, kind): the count, whatever the display mode.
  double barValue(int level, Kind kind) const;
  int levelCount() const { return static_cast<int>(counts_.size()); }

 private:
  void rebuild();
  std::vector<LevelCounts> counts_;
  std::vector<QBarSet*> sets_;
  bool percent_ = true;
};

}  // namespace sp::ui
