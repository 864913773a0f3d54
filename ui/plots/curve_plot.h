#pragma once

#include <string>
#include <vector>

namespace sp::ui {

// One line of a plot.
struct PlotSeries {
  std::string name;
  std::vector<double> x;
  std::vector<double> y;
};

// A line chart: title, axis labels and scales, series. Points with a non-positive value on a
// logarithmic axis are left out (and the omission is counted in the legend's name).
struct PlotSpec {
  std::string title;
  std::string x_label;
  std::string y_label;
  bool log_x = false;
  bool log_y = false;
  int width_px = 960;
  int height_px = 600;
  std::vector<PlotSeries> series;
};

// Renders the chart with Qt Charts into a PNG file (written atomically). Needs a
// QApplication; EnsureApplication() makes an offscreen one when the process has none.
// Throws std::runtime_error naming the file when it cannot be written. GUI thread only.
void WritePlotPng(const std::string& path, const PlotSpec& spec);

// Creates a QApplication on the offscreen platform (unless QT_QPA_PLATFORM says otherwise)
// when none exists yet, for headless rendering from command-line tools.
void EnsureApplication();

}  // namespace sp::ui
