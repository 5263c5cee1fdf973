// Error metrics of DESIGN.md: RMSE, and relMSE = mean over pixels and channels of
// (x - ref)^2 / (ref^2 + 0.01).
#pragma once

#include <array>
#include <optional>

#include "host/base/image.h"

namespace rg {

struct ErrorStats {
  double rmse = 0.0;
  double relmse = 0.0;
};

// What relMSE does not see: its weight 1 / (ref^2 + 0.01) saturates on bright pixels,
// so a light missing from one pixel costs one pixel's worth. The image means (flux, per
// channel) and the largest absolute pixel error do see it.
struct FluxStats {
  std::array<double, 3> mean{}, ref_mean{};  // per channel
  // Standard deviation of ref_mean from the reference's own noise, when its variance
  // (of each pixel's mean) is known.
  std::optional<std::array<double, 3>> ref_mean_sigma;
  double max_abs_error = 0.0;
  int max_x = 0, max_y = 0;  // where it is

  // mean / ref_mean of channel c; 1 when both are 0, infinite when only ref_mean is.
  double ratio(int c) const;
  // The largest |mean / ref_mean - 1| over the channels whose reference mean is not 0
  // (0 if none), and whether a channel's mean differs from the reference's by more than
  // `tolerance` (relative) plus three of the reference's standard deviations.
  double worst_ratio_error() const;
  bool mean_differs(double tolerance) const;
};

// `variance`: per-pixel variance of the reference's pixel means (the path tracer's
// variance.exr), or null.
FluxStats flux_stats(const Image& x, const Image& ref, const Image* variance = nullptr);

// Throws rg::Error if the sizes differ.
ErrorStats compare_images(const Image& x, const Image& ref);
double relmse(const Image& x, const Image& ref);

// Per pixel, the mean over channels of (x - ref)^2 / (ref^2 + 0.01): the image whose
// mean is relMSE, so one can see where the error is.
Image relative_error(const Image& x, const Image& ref);

// Image, reference and error map side by side, as linear values for write_png at
// exposure 0: the first two scaled by 2^exposure, the third a heat map of log10 of
// the per-pixel relative error from 1e-5 (black) through red and yellow to 1 (white).
Image side_by_side(const Image& x, const Image& ref, float exposure);

}  // namespace rg
