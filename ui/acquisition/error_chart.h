#pragma once

#include <QString>
#include <QtCharts/QChartView>
#include <vector>

QT_BEGIN_NAMESPACE
class QLineSeries;
class QScatterSeries;
class QLogValueAxis;
QT_END_NAMESPACE

namespace sp::ui {

// The relit error against acquisition time, live: one curve per run (so a symmetric and a dual
// run can be compared side by side), a point after every level, both axes logarithmic. Time is
// the rig's (capture plus engine seconds), as in the paper's tables.
//
//   ErrorChart chart;
//   chart.beginRun("symmetric");
//   chart.addPoint(12.5, 0.031);
//
// GUI thread only.
class ErrorChart : public QChartView {
  Q_OBJECT

 public:
  explicit ErrorChart(QWidget* parent = nullptr);

  // Starts a new curve named `name`; later points go to it. At most kMaxRuns curves are kept.
  void beginRun(const QString& name);
  // Adds a point to the current curve; errors <= 0 or non-finite are left out (log axis).
  void addPoint(double time_s, double relative_error);
  void clearRuns();
  // Points on the current curve, and on all curves.
  int pointCount() const;
  int totalPoints() const;
  int runCount() const { return static_cast<int>(runs_.size()); }

  static constexpr int kMaxRuns = 6;

 private:
  struct Run {
    QLineSeries* line = nullptr;
    QScatterSeries* dots = nullptr;
  };
  void updateRanges();

  QLogValueAxis* x_ = nullptr;
  QLogValueAxis* y_ = nullptr;
  std::vector<Run> runs_;
  int colour_ = 0;
};

}  // namespace sp::ui
