// Error metrics of DESIGN.md: RMSE, and relMSE = mean over pixels and channels of
// (x - ref)^2 / (ref^2 + 0.01).
#pragma once

#include "image.h"

namespace rg {

struct ErrorStats {
  double rmse = 0.0;
  double relmse = 0.0;
};

// Throws rg::Error if the sizes differ.
ErrorStats compare_images(const Image& x, const Image& ref);
double relmse(const Image& x, const Image& ref);

}  // namespace rg
