#include "ui/acquisition/error_chart.h"

#include <QtCharts/QChart>
#include <QtCharts/QLegend>
#include <QtCharts/QLegendMarker>
#include <QtCharts/QLineSeries>
#include <QtCharts/QLogValueAxis>
#include <QtCharts/QScatterSeries>
#include <algorithm>
#include <cmath>

#include "core/engine/light_classes.h"
#include "ui/image/palette.h"

namespace sp::ui {

namespace {

// How each curve of a run is drawn: the headline in the run's colour, solid, with a dot per
// level; the classes thinner, dashed and in colours of their own, drawn over it, because the
// headline is the worst class and runs along one of them.
struct CurveStyle {
  const char* suffix;  // the legend's class name
  Qt::PenStyle pen;
  double width;
  QRgb colour;  // 0: the run's
};

const CurveStyle kStyles[ErrorChart::kCurveCount] = {
    {"", Qt::SolidLine, 3.0, 0},
    {"point", Qt::DashLine, 1.8, 0xc2185b},      // magenta
    {"line", Qt::DotLine, 2.2, 0x6d4c41},        // brown
    {"broad", Qt::DashDotLine, 1.8, 0x37474f},   // slate
};

}  // namespace

ErrorChart::ErrorChart(QWidget* parent) : QChartView(parent) {
  auto* chart = new QChart;
  chart->setAnimationOptions(QChart::NoAnimation);
  chart->setTitle(tr("Relit error against acquisition time"));
  QFont title = chart->titleFont();
  title.setPointSizeF(title.pointSizeF() * 1.05);
  title.setBold(true);
  chart->setTitleFont(title);
  chart->legend()->setAlignment(Qt::AlignBottom);
  // Legend markers drawn as a piece of each curve, so that its dash pattern shows; a smaller
  // font, so that the entries of the current run and earlier ones fit in one row.
  chart->legend()->setMarkerShape(QLegend::MarkerShapeFromSeries);
  QFont legend = chart->legend()->font();
  legend.setPointSizeF(legend.pointSizeF() * 0.85);
  chart->legend()->setFont(legend);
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
  setMinimumSize(240, 140);
  setToolTip(tr("Thick: the headline relit error (the worst class of light but floodlit); "
                "dashed: point light (one ray), dotted: line light (one row or column), "
                "dash-dotted: broad light (block mosaics and smooth light). Earlier runs keep "
                "their headline."));
}

void ErrorChart::removeClassCurves(Run& r) {
  for (int c = kPoint; c < kCurveCount; ++c) {
    if (!r.lines[size_t(c)]) continue;
    chart()->removeSeries(r.lines[size_t(c)]);
    delete r.lines[size_t(c)];
    r.lines[size_t(c)] = nullptr;
  }
}

void ErrorChart::beginRun(const QString& name, const QString& short_name) {
  QChart* c = chart();
  if (!runs_.empty()) removeClassCurves(runs_.back());
  if (int(runs_.size()) >= kMaxRuns) {
    Run& old = runs_.front();
    c->removeSeries(old.lines[kHeadline]);
    c->removeSeries(old.dots);
    delete old.lines[kHeadline];
    delete old.dots;
    runs_.erase(runs_.begin());
  }
  Run r;
  r.colour = SeriesColour(colour_++);
  const QString prefix = short_name.isEmpty() ? name : short_name;
  for (int k = 0; k < kCurveCount; ++k) {
    auto* line = new QLineSeries;
    line->setName(k == kHeadline ? name
                                 : tr("%1: %2").arg(prefix, tr(kStyles[k].suffix)));
    QPen pen(kStyles[k].colour ? QColor(kStyles[k].colour) : r.colour);
    pen.setWidthF(kStyles[k].width);
    pen.setStyle(kStyles[k].pen);
    pen.setCapStyle(Qt::FlatCap);
    line->setPen(pen);
    r.lines[size_t(k)] = line;
  }
  r.dots = new QScatterSeries;
  r.dots->setColor(r.colour);
  r.dots->setBorderColor(r.colour.darker(130));
  r.dots->setMarkerSize(7);
  // The headline first, so that its legend entry leads the run's.
  c->addSeries(r.lines[kHeadline]);
  c->addSeries(r.dots);
  for (int k = kPoint; k < kCurveCount; ++k) c->addSeries(r.lines[size_t(k)]);
  for (QAbstractSeries* s : c->series()) {
    if (!s->attachedAxes().isEmpty()) continue;
    s->attachAxis(x_);
    s->attachAxis(y_);
  }
  runs_.push_back(r);
  // One legend entry per curve: the dots go with the headline.
  for (const Run& run : runs_)
    for (QLegendMarker* m : c->legend()->markers(run.dots)) m->setVisible(false);
}

void ErrorChart::add(Curve curve, double time_s, double relative_error) {
  if (runs_.empty()) beginRun(tr("run"));
  if (!(time_s > 0) || !(relative_error > 0) || !std::isfinite(time_s) ||
      !std::isfinite(relative_error))
    return;
  Run& r = runs_.back();
  if (!r.lines[size_t(curve)]) return;
  r.lines[size_t(curve)]->append(time_s, relative_error);
  if (curve == kHeadline) r.dots->append(time_s, relative_error);
}

void ErrorChart::addPoint(double time_s, double relative_error) {
  add(kHeadline, time_s, relative_error);
  updateRanges();
}

void ErrorChart::addLevel(double time_s, const core::LevelStats& level) {
  add(kHeadline, time_s, level.relit_error);
  if (level.error.valid()) {
    add(kPoint, time_s, level.error.of(core::LightClass::kPoint).rms);
    add(kLine, time_s, level.error.of(core::LightClass::kLine).rms);
    add(kBroad, time_s, level.error.broad);
  }
  updateRanges();
}

void ErrorChart::clearRuns() {
  for (Run& r : runs_) {
    for (QLineSeries* s : r.lines) {
      if (!s) continue;
      chart()->removeSeries(s);
      delete s;
    }
    chart()->removeSeries(r.dots);
    delete r.dots;
  }
  runs_.clear();
  colour_ = 0;
  x_->setRange(1, 1000);
  y_->setRange(1e-3, 1);
}

int ErrorChart::pointCount(Curve curve) const {
  if (runs_.empty() || !runs_.back().lines[size_t(curve)]) return 0;
  return int(runs_.back().lines[size_t(curve)]->count());
}

int ErrorChart::totalPoints() const {
  int n = 0;
  for (const Run& r : runs_) n += int(r.lines[kHeadline]->count());
  return n;
}

QList<QPointF> ErrorChart::points(Curve curve) const {
  if (runs_.empty() || !runs_.back().lines[size_t(curve)]) return {};
  return runs_.back().lines[size_t(curve)]->points();
}

QString ErrorChart::curveName(Curve curve) const {
  if (runs_.empty() || !runs_.back().lines[size_t(curve)]) return {};
  return runs_.back().lines[size_t(curve)]->name();
}

int ErrorChart::seriesCount() const {
  int n = 0;
  for (const Run& r : runs_)
    for (const QLineSeries* s : r.lines) n += s ? 1 : 0;
  return n;
}

void ErrorChart::updateRanges() {
  double x0 = HUGE_VAL, x1 = -HUGE_VAL, y0 = HUGE_VAL, y1 = -HUGE_VAL;
  for (const Run& r : runs_)
    for (const QLineSeries* s : r.lines) {
      if (!s) continue;
      for (const QPointF& p : s->points()) {
        x0 = std::min(x0, p.x());
        x1 = std::max(x1, p.x());
        y0 = std::min(y0, p.y());
        y1 = std::max(y1, p.y());
      }
    }
  if (!std::isfinite(x0)) return;
  // Whole decades around the data, so the log axes label cleanly.
  auto lo = [](double v) { return std::pow(10.0, std::floor(std::log10(v))); };
  auto hi = [](double v) { return std::pow(10.0, std::ceil(std::log10(v) + 1e-9)); };
  x_->setRange(lo(x0), std::max(hi(x1), 10 * lo(x0)));
  y_->setRange(lo(y0), std::max(hi(y1), 10 * lo(y0)));
}

}  // namespace sp::ui
