// RMSE and relMSE.
#include "metrics.h"

#include <cmath>
#include <string>

#include "error.h"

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

double relmse(const Image& x, const Image& ref) {
  return compare_images(x, ref).relmse;
}

}  // namespace rg
