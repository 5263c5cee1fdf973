// An orthonormal basis around a unit vector (Duff et al. 2017, "Building an orthonormal
// basis, revisited"): continuous everywhere but at n.z = -1 exactly, where it still
// returns a valid frame. In double, for the frames the raster passes render with.
#pragma once

#include <cmath>

namespace rg {

// t and b such that (t, b, n) is a right-handed orthonormal frame.
inline void orthonormal_basis(const double n[3], double t[3], double b[3]) {
  const double sign = std::copysign(1.0, n[2]);
  const double a = -1.0 / (sign + n[2]);
  const double c = n[0] * n[1] * a;
  t[0] = 1.0 + sign * n[0] * n[0] * a;
  t[1] = sign * c;
  t[2] = -sign * n[0];
  b[0] = c;
  b[1] = sign + n[1] * n[1] * a;
  b[2] = -n[1];
}

}  // namespace rg
