#include "ui/plots/curve_plot.h"

#include <QApplication>
#include <QBuffer>
#include <QImage>
#include <QPainter>
#include <QPixmap>
#include <QtCharts/QChart>
#include <QtCharts/QChartView>
#include <QtCharts/QLineSeries>
#include <QtCharts/QLogValueAxis>
#include <QtCharts/QValueAxis>
#include <cmath>
#include <memory>
#include <stdexcept>

#include "core/io/atomic_file.h"

namespace sp::ui {

namespace {

// The offscreen platform warns that it cannot propagate size hints, which is harmless for
// rendering charts to images; everything else passes through.
QtMessageHandler g_previous_handler = nullptr;
void FilterOffscreenNoise(QtMsgType type, const QMessageLogContext& context, const QString& message) {
  if (message.contains("propagateSizeHints")) return;
  if (message.startsWith("QStandardPaths: XDG_RUNTIME_DIR not set")) return;  // root, no session
  if (g_previous_handler) g_previous_handler(type, context, message);
}

}  // namespace

void EnsureApplication() {
  if (QCoreApplication::instance()) return;
  g_previous_handler = qInstallMessageHandler(FilterOffscreenNoise);
  if (!qEnvironmentVariableIsSet("QT_QPA_PLATFORM")) qputenv("QT_QPA_PLATFORM", "offscreen");
  static int argc = 1;
  static char name[] = "symphoto";
  static char* argv[] = {name, nullptr};
  static QApplication* app = new QApplication(argc, argv);
  (void)app;
}

namespace {

QAbstractAxis* MakeAxis(bool log, const std::string& label) {
  QAbstractAxis* axis = nullptr;
  if (log) {
    auto* a = new QLogValueAxis;
    a->setBase(10);
    a->setLabelFormat("%g");
    a->setMinorTickCount(8);
    axis = a;
  } else {
    auto* a = new QValueAxis;
    a->setLabelFormat("%g");
    axis = a;
  }
  axis->setTitleText(QString::fromStdString(label));
  return axis;
}

}  // namespace

void WritePlotPng(const std::string& path, const PlotSpec& spec) {
  EnsureApplication();
  auto chart = std::make_unique<QChart>();
  chart->setTitle(QString::fromStdString(spec.title));
  chart->setAnimationOptions(QChart::NoAnimation);
  QAbstractAxis* ax = MakeAxis(spec.log_x, spec.x_label);
  QAbstractAxis* ay = MakeAxis(spec.log_y, spec.y_label);
  chart->addAxis(ax, Qt::AlignBottom);
  chart->addAxis(ay, Qt::AlignLeft);
  double xmin = HUGE_VAL, xmax = -HUGE_VAL, ymin = HUGE_VAL, ymax = -HUGE_VAL;
  for (const PlotSeries& s : spec.series) {
    auto* line = new QLineSeries;
    int dropped = 0;
    for (size_t i = 0; i < s.x.size() && i < s.y.size(); ++i) {
      const double x = s.x[i], y = s.y[i];
      if (!std::isfinite(x) || !std::isfinite(y) || (spec.log_x && x <= 0) || (spec.log_y && y <= 0)) {
        ++dropped;
        continue;
      }
      line->append(x, y);
      xmin = std::min(xmin, x);
      xmax = std::max(xmax, x);
      ymin = std::min(ymin, y);
      ymax = std::max(ymax, y);
    }
    QString name = QString::fromStdString(s.name);
    if (dropped) name += QString(" (%1 points off scale)").arg(dropped);
    line->setName(name);
    line->setPointsVisible(true);
    chart->addSeries(line);
    line->attachAxis(ax);
    line->attachAxis(ay);
  }
  if (std::isfinite(xmin)) {
    const double xpad = spec.log_x ? 1.0 : 0.02 * (xmax - xmin);
    const double ypad = spec.log_y ? 1.0 : 0.05 * (ymax - ymin);
    if (spec.log_x) ax->setRange(xmin / 1.5, xmax * 1.5);
    else ax->setRange(xmin - xpad, xmax + xpad + (xmax == xmin ? 1 : 0));
    if (spec.log_y) ay->setRange(ymin / 2, ymax * 2);
    else ay->setRange(ymin - ypad, ymax + ypad + (ymax == ymin ? 1 : 0));
  }
  QChartView view(chart.release());
  view.setRenderHint(QPainter::Antialiasing);
  view.resize(spec.width_px, spec.height_px);
  // Lay the chart out at its final size without showing a window anywhere.
  view.setAttribute(Qt::WA_DontShowOnScreen);
  view.show();
  QCoreApplication::sendPostedEvents();
  view.chart()->resize(QSizeF(spec.width_px, spec.height_px));
  QCoreApplication::sendPostedEvents();
  const QImage image = view.grab().toImage();
  view.hide();
  QByteArray bytes;
  QBuffer buffer(&bytes);
  buffer.open(QIODevice::WriteOnly);
  if (!image.save(&buffer, "PNG")) throw std::runtime_error(path + ": could not encode the plot as PNG");
  core::WriteFileAtomically(path, bytes.constData(), size_t(bytes.size()));
}

}  // namespace sp::ui
