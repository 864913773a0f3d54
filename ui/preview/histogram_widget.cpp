#include "ui/preview/histogram_widget.h"

#include <QPainter>
#include <QPainterPath>
#include <algorithm>
#include <cmath>

#include "ui/image/palette.h"

namespace sp::ui {

std::vector<int> Histogram(const double* values, int64_t count, int64_t stride, double max_value,
                           int bins) {
  std::vector<int> h(size_t(std::max(1, bins)), 0);
  if (!(max_value > 0)) return h;
  for (int64_t i = 0; i < count; ++i) {
    const double v = values[i * stride];
    if (!std::isfinite(v)) continue;
    const int k = std::clamp(static_cast<int>(v / max_value * bins), 0, bins - 1);
    ++h[size_t(k)];
  }
  return h;
}

HistogramWidget::HistogramWidget(QWidget* parent) : QWidget(parent) {
  setSizePolicy(QSizePolicy::Expanding, QSizePolicy::Fixed);
  setFixedHeight(96);
}

void HistogramWidget::setHistogram(std::vector<std::vector<int>> bins, double max_value,
                                   double saturation_value, const QString& note) {
  bins_ = std::move(bins);
  max_value_ = max_value > 0 ? max_value : 1;
  saturation_ = saturation_value;
  note_ = note;
  update();
}

void HistogramWidget::paintEvent(QPaintEvent*) {
  QPainter p(this);
  p.setRenderHint(QPainter::Antialiasing);
  const QRectF area = QRectF(rect()).adjusted(1, 1, -1, -14);
  p.fillRect(rect(), ViewBackground());
  p.setPen(QColor(255, 255, 255, 25));
  for (int k = 1; k < 4; ++k) {
    const double x = area.left() + area.width() * k / 4;
    p.drawLine(QPointF(x, area.top()), QPointF(x, area.bottom()));
  }
  int peak = 1;
  for (const auto& b : bins_)
    for (int v : b) peak = std::max(peak, v);
  const double log_peak = std::log1p(double(peak));
  static const QColor kGrey(220, 220, 225),
      kRgb[3] = {QColor(235, 80, 80), QColor(90, 200, 100), QColor(90, 140, 240)};
  for (size_t c = 0; c < bins_.size(); ++c) {
    const auto& b = bins_[c];
    if (b.empty()) continue;
    QPainterPath path(QPointF(area.left(), area.bottom()));
    for (size_t k = 0; k < b.size(); ++k) {
      const double x0 = area.left() + area.width() * double(k) / double(b.size());
      const double x1 = area.left() + area.width() * double(k + 1) / double(b.size());
      const double y = area.bottom() - area.height() * std::log1p(double(b[k])) / log_peak;
      path.lineTo(x0, y);
      path.lineTo(x1, y);
    }
    path.lineTo(area.right(), area.bottom());
    path.closeSubpath();
    const QColor col = bins_.size() == 3 ? kRgb[c] : kGrey;
    QColor fill = col;
    fill.setAlpha(bins_.size() == 3 ? 70 : 110);
    p.fillPath(path, fill);
    p.setPen(QPen(col, 1));
    p.drawPath(path);
  }
  const double sx = area.left() + area.width() * std::clamp(saturation_ / max_value_, 0.0, 1.0);
  p.setPen(QPen(SaturationColour(), 1, Qt::DashLine));
  p.drawLine(QPointF(sx, area.top()), QPointF(sx, area.bottom()));
  p.setPen(ViewText().darker(120));
  QFont f = font();
  f.setPointSizeF(f.pointSizeF() * 0.85);
  p.setFont(f);
  p.drawText(QRectF(4, height() - 14, width() - 8, 14), Qt::AlignLeft | Qt::AlignVCenter,
             QStringLiteral("0"));
  p.drawText(QRectF(4, height() - 14, width() - 8, 14), Qt::AlignRight | Qt::AlignVCenter,
             QString::number(max_value_, 'g', 5));
  p.drawText(QRectF(4, height() - 14, width() - 8, 14), Qt::AlignHCenter | Qt::AlignVCenter, note_);
}

}  // namespace sp::ui
