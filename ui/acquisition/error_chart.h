#pragma once

#include <QList>
#include <QPointF>
#include <QString>
#include <QtCharts/QChartView>
#include <array>
#include <vector>

#include "core/engine/acquisition.h"

QT_BEGIN_NAMESPACE
class QLineSeries;
class QScatterSeries;
class QLogValueAxis;
QT_END_NAMESPACE

namespace sp::ui {

// The relit error against acquisition time, live, by class of light: for the current run the
// headline (the worst class, a thick line in the run's colour with a dot per level) and the
// point, line and broad light errors (thinner dashed, dotted and dash-dotted lines, each in a
// colour of its own, drawn over the headline that runs along the worst of them); earlier runs
// keep their headline curve only, so a symmetric and a dual run can be compared side by side.
// Both axes are logarithmic. Time is the rig's (capture plus engine seconds), as in the
// paper's tables.
//
//   ErrorChart chart;
//   chart.beginRun("symmetric · groove-textured 64x64", "symmetric");
//   chart.addLevel(12.5, level_stats);   // headline, point, line and broad errors
//
// GUI thread only.
class ErrorChart : public QChartView {
  Q_OBJECT

 public:
  // The curves of a run. kHeadline is core::ErrorByClass::headline; kBroad its `broad`.
  enum Curve { kHeadline, kPoint, kLine, kBroad, kCurveCount };

  explicit ErrorChart(QWidget* parent = nullptr);

  // Starts a new run: its headline curve is named `name`, its class curves "<short_name>:
  // point" and so on (`name` when short_name is empty). The previous run's class curves are
  // removed (its headline stays); at most kMaxRuns headline curves are kept.
  void beginRun(const QString& name, const QString& short_name = QString());
  // Adds a level of the current run at `time_s`: its headline and, where it has errors by
  // class, the point, line and broad light errors. Errors <= 0 or non-finite are left out
  // (log axis).
  void addLevel(double time_s, const core::LevelStats& level);
  // Adds a point to the current run's headline curve only.
  void addPoint(double time_s, double relative_error);
  void clearRuns();
  // Points on the current run's curve `curve`, and on the headline curves of all runs.
  int pointCount(Curve curve = kHeadline) const;
  int totalPoints() const;
  int runCount() const { return static_cast<int>(runs_.size()); }
  // The current run's curve: its points and its legend name (empty without a run).
  QList<QPointF> points(Curve curve) const;
  QString curveName(Curve curve) const;
  // Curves shown in the chart (every run's headline, and the current run's class curves).
  int seriesCount() const;

  static constexpr int kMaxRuns = 6;

 private:
  struct Run {
    // The class curves are null once the run is no longer the current one.
    std::array<QLineSeries*, kCurveCount> lines{};
    QScatterSeries* dots = nullptr;  // the headline's level markers
    QColor colour;
  };
  void add(Curve curve, double time_s, double relative_error);
  void removeClassCurves(Run& run);
  void updateRanges();

  QLogValueAxis* x_ = nullptr;
  QLogValueAxis* y_ = nullptr;
  std::vector<Run> runs_;
  int colour_ = 0;
};

}  // namespace sp::ui
