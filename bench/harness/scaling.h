// `rastergi bench --scaling`: how each stage's time grows with the triangle count,
// the resolution, the photon count, S and D, one at a time, with the exponent of
// each (the slope of a least-squares line through log time against log size).
#pragma once

#include <string>
#include <vector>

#include "host/opencl/cl_context.h"
#include "host/render/render.h"
#include "vk/context.h"

namespace rg {

struct ScalingPoint {
  double size = 0.0;  // triangles, pixels, photons, S or D
  double wall = 0.0;
  std::vector<StageTime> stages;
  double peak_rss_mib = 0.0;  // the process's peak resident memory after this render
};

struct ScalingSeries {
  std::string parameter;  // "triangles", "pixels", "photons", "light samples S", ...
  std::vector<ScalingPoint> points;
};

struct ScalingSettings {
  std::vector<unsigned> sphere_triangles = {1000, 10000, 100000, 1000000};
  std::vector<int> resolutions = {128, 256, 512};
  std::vector<unsigned> photons = {250000, 500000, 1000000, 2000000};
  std::vector<unsigned> light_samples = {16, 32, 64, 128};
  std::vector<unsigned> directions = {64, 128, 256, 512};
  bool progress = false;
};

std::vector<ScalingSeries> run_scaling(vk::Context& vk, const ClContext& cl,
                                       const RenderOptions& base, const ScalingSettings& settings);

// Slope of the least-squares line through (log x, log y); NaN with fewer than two
// distinct x or any value not positive.
double loglog_slope(const std::vector<double>& x, const std::vector<double>& y);

std::string scaling_csv(const std::vector<ScalingSeries>& s);
// Per stage (rows) and parameter (columns): the exponent of the host time.
std::string scaling_table(const std::vector<ScalingSeries>& s);

}  // namespace rg
