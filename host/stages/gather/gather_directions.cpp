// Spherical Fibonacci directions with a random rotation (Shoemake's uniform random
// quaternion) and per-direction texel jitter.
#include "host/stages/gather/gather_directions.h"

#include <cmath>
#include <glm/glm.hpp>
#include <numbers>
#include <random>

namespace rg {

std::vector<GatherDirection> gather_directions(unsigned count, unsigned seed) {
  std::mt19937_64 rng(0xd1b54a32d192ed03ull ^ seed);
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  const double u1 = u01(rng), u2 = u01(rng), u3 = u01(rng);
  const double two_pi = 2.0 * std::numbers::pi;
  const double qx = std::sqrt(1 - u1) * std::sin(two_pi * u2),
               qy = std::sqrt(1 - u1) * std::cos(two_pi * u2),
               qz = std::sqrt(u1) * std::sin(two_pi * u3),
               qw = std::sqrt(u1) * std::cos(two_pi * u3);
  // The rotation matrix of unit quaternion (qx, qy, qz, qw).
  const double m[3][3] = {
      {1 - 2 * (qy * qy + qz * qz), 2 * (qx * qy - qz * qw), 2 * (qx * qz + qy * qw)},
      {2 * (qx * qy + qz * qw), 1 - 2 * (qx * qx + qz * qz), 2 * (qy * qz - qx * qw)},
      {2 * (qx * qz - qy * qw), 2 * (qy * qz + qx * qw), 1 - 2 * (qx * qx + qy * qy)}};
  const double golden = (1.0 + std::sqrt(5.0)) / 2.0;
  std::vector<GatherDirection> out(count);
  for (unsigned i = 0; i < count; ++i) {
    const double z = 1.0 - (2.0 * i + 1.0) / count;
    const double r = std::sqrt(std::max(0.0, 1.0 - z * z));
    const double phi = two_pi * std::fmod(i / golden, 1.0);
    const double v[3] = {r * std::cos(phi), r * std::sin(phi), z};
    glm::vec3 d;
    for (int a = 0; a < 3; ++a)
      d[a] = static_cast<float>(m[a][0] * v[0] + m[a][1] * v[1] + m[a][2] * v[2]);
    d = glm::normalize(d);
    out[i] = {{d.x, d.y, d.z, 0.0f},
              {static_cast<float>(u01(rng)), static_cast<float>(u01(rng)), 0.0f, 0.0f}};
  }
  return out;
}

}  // namespace rg
