// RMSE and relMSE.
#include "host/base/metrics.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "host/base/error.h"

namespace rg {

ErrorStats compare_images(const Image& x, const Image& ref) {
  if (x.width != ref.width || x.height != ref.height)
    throw Error("cannot compare a " + std::to_string(x.width) + "x" + std::to_string(x.height) +
                " image with a " + std::to_string(ref.width) + "x" + std::to_string(ref.height) +
                " reference");
  double se = 0.0, rel = 0.0;
  for (std::size_t i = 0; i < x.rgb.size(); ++i) {
    double d = static_cast<double>(x.rgb[i]) - ref.rgb[i];
    se += d * d;
    rel += d * d / (static_cast<double>(ref.rgb[i]) * ref.rgb[i] + 0.01);
  }
  const double n = static_cast<double>(x.rgb.size());
  return {std::sqrt(se / n), rel / n};
}

double FluxStats::ratio(int c) const {
  if (ref_mean[c] == 0.0) return mean[c] == 0.0 ? 1.0 : INFINITY;
  return mean[c] / ref_mean[c];
}

double FluxStats::worst_ratio_error() const {
  double worst = 0.0;
  for (int c = 0; c < 3; ++c)
    if (ref_mean[c] != 0.0) worst = std::max(worst, std::abs(ratio(c) - 1.0));
  return worst;
}

bool FluxStats::mean_differs(double tolerance) const {
  for (int c = 0; c < 3; ++c) {
    const double sigma = ref_mean_sigma ? (*ref_mean_sigma)[c] : 0.0;
    if (std::abs(mean[c] - ref_mean[c]) > tolerance * std::abs(ref_mean[c]) + 3.0 * sigma)
      return true;
  }
  return false;
}

FluxStats flux_stats(const Image& x, const Image& ref, const Image* variance) {
  compare_images(x, ref);  // the size check
  if (variance && (variance->width != ref.width || variance->height != ref.height))
    throw Error("the reference's variance image is " + std::to_string(variance->width) + "x" +
                std::to_string(variance->height) + ", the reference " + std::to_string(ref.width) +
                "x" + std::to_string(ref.height));
  FluxStats f;
  std::array<double, 3> var{};
  for (std::size_t p = 0; p < x.pixels(); ++p)
    for (int c = 0; c < 3; ++c) {
      const std::size_t i = 3 * p + c;
      f.mean[c] += x.rgb[i];
      f.ref_mean[c] += ref.rgb[i];
      if (variance) var[c] += variance->rgb[i];
      const double d = std::abs(static_cast<double>(x.rgb[i]) - ref.rgb[i]);
      if (d > f.max_abs_error) {
        f.max_abs_error = d;
        f.max_x = static_cast<int>(p % static_cast<std::size_t>(x.width));
        f.max_y = static_cast<int>(p / static_cast<std::size_t>(x.width));
      }
    }
  const double n = static_cast<double>(x.pixels());
  for (int c = 0; c < 3; ++c) {
    f.mean[c] /= n;
    f.ref_mean[c] /= n;
    var[c] = std::sqrt(var[c]) / n;  // pixels are independent: Var(mean) = sum Var / n^2
  }
  if (variance) f.ref_mean_sigma = var;
  return f;
}

double relmse(const Image& x, const Image& ref) {
  return compare_images(x, ref).relmse;
}

Image relative_error(const Image& x, const Image& ref) {
  compare_images(x, ref);  // the size check
  Image e(x.width, x.height);
  for (std::size_t p = 0; p < x.pixels(); ++p) {
    double sum = 0.0;
    for (int c = 0; c < 3; ++c) {
      const double d = static_cast<double>(x.rgb[3 * p + c]) - ref.rgb[3 * p + c];
      sum += d * d / (static_cast<double>(ref.rgb[3 * p + c]) * ref.rgb[3 * p + c] + 0.01);
    }
    for (int c = 0; c < 3; ++c) e.rgb[3 * p + c] = static_cast<float>(sum / 3.0);
  }
  return e;
}

Image side_by_side(const Image& x, const Image& ref, float exposure) {
  const Image err = relative_error(x, ref);
  const int w = x.width, h = x.height;
  Image out(3 * w, h);
  const float scale = std::exp2(exposure);
  for (int y = 0; y < h; ++y)
    for (int i = 0; i < w; ++i) {
      for (int c = 0; c < 3; ++c) {
        out.at(i, y)[c] = scale * x.at(i, y)[c];
        out.at(w + i, y)[c] = scale * ref.at(i, y)[c];
      }
      // 0..1 over five decades; black -> red -> yellow -> white, each third linear.
      const float e = err.at(i, y)[0];
      const float t = std::clamp((std::log10(std::max(e, 1e-12f)) + 5.0f) / 5.0f, 0.0f, 1.0f);
      const float rgb[3] = {std::clamp(3.0f * t, 0.0f, 1.0f),
                            std::clamp(3.0f * t - 1.0f, 0.0f, 1.0f),
                            std::clamp(3.0f * t - 2.0f, 0.0f, 1.0f)};
      for (int c = 0; c < 3; ++c) out.at(2 * w + i, y)[c] = rgb[c] * rgb[c];  // ~display gamma
    }
  return out;
}

}  // namespace rg
