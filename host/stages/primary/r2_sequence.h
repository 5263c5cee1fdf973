// The R2 sequence (Roberts 2018), the sub-pixel positions of every camera and chain
// sample: the plastic number's powers give the best-spread 2D Kronecker sequence for any
// count, and any run of it is as well spread as its start.
#pragma once

#include <cmath>
#include <vector>

namespace rg {

// `count` of its points from (s1, s2), appended to `out` as (x, y) pairs in [0, 1).
inline void append_r2_run(std::vector<float>& out, double s1, double s2, unsigned count) {
  const double a1 = 0.7548776662466927, a2 = 0.5698402909980532;
  for (unsigned i = 0; i < count; ++i) {
    const double x = s1 + a1 * i, y = s2 + a2 * i;
    out.push_back(static_cast<float>(x - std::floor(x)));
    out.push_back(static_cast<float>(y - std::floor(y)));
  }
}

}  // namespace rg
