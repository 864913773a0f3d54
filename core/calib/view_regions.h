#pragma once

#include <cstdint>
#include <vector>

namespace sp::core {

// The views of a mirror array on the camera: the lit regions (4-connected) of a white image,
// the views_x * views_y largest kept (a region under min_area_share of the median view is
// noise), numbered row by row (by centroid y), left to right.
struct ViewLabels {
  std::vector<int> label;       // per camera pixel: its view, or -1
  std::vector<int64_t> pixels;  // per view
  int regions = 0;              // lit regions found, before keeping the largest
  int found = 0;                // views kept (views_x * views_y when all were found)
};
ViewLabels LabelViews(const std::vector<uint8_t>& lit, int width, int height, int views_x,
                      int views_y, double min_area_share);

}  // namespace sp::core
