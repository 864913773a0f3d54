#include "ui/calibration/photon_transfer_chart.h"

#include <QCoreApplication>
#include <QtCharts/QChart>
#include <QtCharts/QLineSeries>
#include <QtCharts/QLogValueAxis>
#include <QtCharts/QScatterSeries>
#include <algorithm>
#include <cmath>

namespace sp::ui {

namespace {

// The chart's words, translated in the context of the step page that shows it.
QString Tr(const char* text) {
  return QCoreApplication::translate("sp::ui::CalibrationStepPage", text);
}

}  // namespace

QChart* PhotonTransferChart(const core::CameraNoiseProfile* profile) {
  auto* chart = new QChart;
  chart->setTitle(Tr("Photon transfer"));
  chart->legend()->setAlignment(Qt::AlignBottom);
  if (profile) {
    const core::CameraNoiseProfile& p = *profile;
    auto* fitted = new QScatterSeries;
    fitted->setName(Tr("fitted"));
    fitted->setMarkerSize(7);
    auto* other = new QScatterSeries;
    other->setName(Tr("not fitted"));
    other->setMarkerSize(7);
    auto* line = new QLineSeries;
    line->setName(Tr("K = %1 DN/e").arg(p.gain_dn_per_e, 0, 'g', 4));
    double lo = 0, hi = 0, ylo = 0, yhi = 0;
    for (const core::PhotonTransferPoint& q : p.points) {
      const double x = q.mean_dn - q.dark_mean_dn, y = q.variance_dn2 - q.dark_variance_dn2;
      if (!(x > 0) || !(y > 0)) continue;  // a log axis holds positive values only
      (q.fitted ? fitted : other)->append(x, y);
      lo = lo > 0 ? std::min(lo, x) : x;
      hi = std::max(hi, x);
      ylo = ylo > 0 ? std::min(ylo, y) : y;
      yhi = std::max(yhi, y);
    }
    if (p.gain_dn_per_e > 0 && hi > lo)
      for (int k = 0; k <= 16; ++k) {
        const double x = lo * std::pow(hi / lo, k / 16.0);
        line->append(x, p.gain_dn_per_e * x);
      }
    QList<QAbstractSeries*> all{fitted, other, line};
    for (QAbstractSeries* s : all) chart->addSeries(s);
    auto* ax = new QLogValueAxis;
    ax->setTitleText(Tr("signal above dark (DN)"));
    ax->setLabelFormat(QStringLiteral("%g"));
    auto* ay = new QLogValueAxis;
    ay->setTitleText(Tr("temporal variance less dark (DN\u00b2)"));
    ay->setLabelFormat(QStringLiteral("%g"));
    chart->addAxis(ax, Qt::AlignBottom);
    chart->addAxis(ay, Qt::AlignLeft);
    for (QAbstractSeries* s : all) {
      s->attachAxis(ax);
      s->attachAxis(ay);
    }
    if (hi > lo && yhi > ylo) {  // every point in view, a little inside the frame
      ax->setRange(lo / 1.5, hi * 1.5);
      ay->setRange(ylo / 1.5, yhi * 1.5);
    }
  }
  return chart;
}

}  // namespace sp::ui
