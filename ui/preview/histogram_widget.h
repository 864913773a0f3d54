#pragma once

#include <QString>
#include <QWidget>
#include <vector>

namespace sp::ui {

// A histogram of sensor values, one curve per colour channel, on a logarithmic count axis,
// with the saturation level marked.
//
//   HistogramWidget h;
//   h.setHistogram({red, green, blue}, 4095, 4011, "0.4 % saturated");
//
// GUI thread only.
class HistogramWidget : public QWidget {
  Q_OBJECT

 public:
  explicit HistogramWidget(QWidget* parent = nullptr);

  // bins[c][k]: pixels of channel c in bin k (equal bins over [0, max_value]).
  void setHistogram(std::vector<std::vector<int>> bins, double max_value, double saturation_value,
                    const QString& note);
  const std::vector<std::vector<int>>& bins() const { return bins_; }
  QSize sizeHint() const override { return QSize(260, 90); }
  QSize minimumSizeHint() const override { return QSize(120, 60); }

 protected:
  void paintEvent(QPaintEvent* event) override;

 private:
  std::vector<std::vector<int>> bins_;
  double max_value_ = 1;
  double saturation_ = 1;
  QString note_;
};

// Bins `values` (any count) into `bins` equal bins over [0, max_value].
std::vector<int> Histogram(const double* values, int64_t count, int64_t stride, double max_value,
                           int bins);

}  // namespace sp::ui
