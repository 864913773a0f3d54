#include "ui/acquisition/error_chart.h"

#include <QtCharts/QChart>
#include <QtCharts/QLegendMarker>
#include <QtCharts/QLineSeries>
#include <QtCharts/QLogValueAxis>
#include <QtCharts/QScatterSeries>
#include <algorithm>
#include <cmath>

#include "ui/image/palette.h"

namespace sp::ui {

ErrorChart::ErrorChart(QWidget* parent) : QChartView(parent) {
  auto* chart = new QChart;
  chart->setAnimationOptions(QChart::NoAnimation);
  chart->setTitle(tr("Relit error against acquisition time"));
  QFont title = chart->titleFont();
  title.setPointSizeF(title.pointSizeF() * 1.05);
  title.setBold(true);
  chart->setTitleFont(title);
  chart->legend()->setAlignment(Qt::AlignBottom);
  chart->setMargins(QMargins(4, 4, 4, 4));
  chart->setBackgroundRoundness(0);
  x_ = new QLogValueAxis;
  x_->setBase(10);
  x_->setLabelFormat("%g");
  x_->setMinorTickCount(8);
  x_->setTitleText(tr("rig time, capture + engine (s)"));
  y_ = new QLogValueAxis;
  y_->setBase(10);
  y_->setLabelFormat("%g");
  y_->setMinorTickCount(8);
  y_->setTitleText(tr("relit error"));
  chart->addAxis(x_, Qt::AlignBottom);
  chart->addAxis(y_, Qt::AlignLeft);
  x_->setRange(1, 1000);
  y_->setRange(1e-3, 1);
  setChart(chart);
  setRenderHint(QPainter::Antialiasing);
  setMinimumSize(320, 220);
}

void ErrorChart::beginRun(const QString& name) {
  QChart* c = chart();
  c->setTitle(tr("Relit error against acquisition time"));
  if (int(runs_.size()) >= kMaxRuns) {
    c->removeSeries(runs_.front().line);
    c->removeSeries(runs_.front().dots);
    delete runs_.front().line;
    delete runs_.front().dots;
    runs_.erase(runs_.begin());
  }
  const QColor colour = SeriesColour(colour_++);
  Run r;
  r.line = new QLineSeries;
  r.line->setName(name);
  QPen pen(colour);
  pen.setWidthF(2.0);
  r.line->setPen(pen);
  r.dots = new QScatterSeries;
  r.dots->setColor(colour);
  r.dots->setBorderColor(colour.darker(130));
  r.dots->setMarkerSize(7);
  c->addSeries(r.line);
  c->addSeries(r.dots);
  for (QAbstractSeries* s :
       {static_cast<QAbstractSeries*>(r.line), static_cast<QAbstractSeries*>(r.dots)}) {
    s->attachAxis(x_);
    s->attachAxis(y_);
  }
  // One legend entry per run: the line's.
  for (QLegendMarker* m : c->legend()->markers(r.dots)) m->setVisible(false);
  runs_.push_back(r);
}

void ErrorChart::addPoint(double time_s, double relative_error) {
  if (runs_.empty()) beginRun(tr("run"));
  if (!(time_s > 0) || !(relative_error > 0) || !std::isfinite(time_s) ||
      !std::isfinite(relative_error))
    return;
  runs_.back().line->append(time_s, relative_error);
  runs_.back().dots->append(time_s, relative_error);
  updateRanges();
}

void ErrorChart::clearRuns() {
  for (Run& r : runs_) {
    chart()->removeSeries(r.line);
    chart()->removeSeries(r.dots);
    delete r.line;
    delete r.dots;
  }
  runs_.clear();
  colour_ = 0;
  x_->setRange(1, 1000);
  y_->setRange(1e-3, 1);
}

int ErrorChart::pointCount() const { return runs_.empty() ? 0 : int(runs_.back().line->count()); }

int ErrorChart::totalPoints() const {
  int n = 0;
  for (const Run& r : runs_) n += int(r.line->count());
  return n;
}

void ErrorChart::updateRanges() {
  double x0 = INFINITY, x1 = -INFINITY, y0 = INFINITY, y1 = -INFINITY;
  for (const Run& r : runs_)
    for (const QPointF& p : r.line->points()) {
      x0 = std::min(x0, p.x());
      x1 = std::max(x1, p.x());
      y0 = std::min(y0, p.y());
      y1 = std::max(y1, p.y());
    }
  if (!std::isfinite(x0)) return;
  // Whole decades around the data, so the log axes label cleanly.
  auto lo = [](double v) { return std::pow(10.0, std::floor(std::log10(v))); };
  auto hi = [](double v) { return std::pow(10.0, std::ceil(std::log10(v) + 1e-9)); };
  x_->setRange(lo(x0), std::max(hi(x1), 10 * lo(x0)));
  y_->setRange(lo(y0), std::max(hi(y1), 10 * lo(y0)));
}

}  // namespace sp::ui
