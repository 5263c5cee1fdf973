// Error metrics of DESIGN.md: RMSE, and relMSE = mean over pixels and channels of
// (x - ref)^2 / (ref^2 + 0.01).
#pragma once

#include "host/base/image.h"

namespace rg {

struct ErrorStats {
  double rmse = 0.0;
  double relmse = 0.0;
};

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
