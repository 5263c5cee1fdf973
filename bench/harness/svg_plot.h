// A log-log scatter and line plot written as SVG text: the bench's speed-against-error
// picture, readable in any browser and small enough to commit.
#pragma once

#include <string>
#include <vector>

#include "bench/harness/pareto.h"

namespace rg {

struct PlotSeries {
  std::string label;
  std::string color;  // any SVG colour
  std::vector<CostError> points;
  bool line = true;     // join the points in order
  bool markers = true;  // a dot at each point
};

struct PlotSettings {
  std::string title, x_label, y_label;
  std::vector<double> y_marks;  // dashed horizontal lines (e.g. the error levels)
  int width = 720, height = 480;
};

// Throws rg::Error if a point is not positive (a log axis cannot show it).
std::string loglog_svg(const std::vector<PlotSeries>& series, const PlotSettings& settings);

}  // namespace rg
