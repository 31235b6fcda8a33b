// A small log-log scatter plot (PNG) for the trade-off sweep: one panel per series, decade grid
// lines labelled with a 3x5 pixel font. No plotting library needed.
#pragma once

#include <string>
#include <vector>

namespace glcave::vlf {

struct PlotPoint {
  double x = 0.0, y = 0.0;
  bool alternate = false;  // drawn in blue instead of red (e.g. the exact-direct-light points)
};
struct PlotSeries {
  std::string title;  // printed above the panel (upper case letters, digits, few symbols)
  std::vector<PlotPoint> points;
};

bool writeLogLogPlot(const std::string& path, const std::vector<PlotSeries>& panels,
                     std::string* error);

}  // namespace glcave::vlf
