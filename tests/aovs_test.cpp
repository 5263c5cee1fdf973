// The AOVs (host/stages/primary/aovs.h) against a CPU ray cast in double. In every pixel
// whose corners and centre all meet the same triangle first (so wherever in the pixel
// the render put its samples), the albedo is that triangle's material colour, the
// normal its normal facing the camera, and the depth between the nearest and farthest
// of those five distances.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "host/render/render.h"
#include "host/scene/scene.h"
#include "tests/test_scenes.h"

namespace rg {
namespace {

using namespace rg::test;

TEST(Aovs, MatchACpuRayCastOnTheCornellBox) {
  const Scene s = load_scene(source_path("scenes/cornell-box"));
  RenderOptions o;
  o.width = 48;
  o.height = 32;  // not square
  o.photons.global_photons = o.photons.caustic_photons = 5000;
  o.light_samples = 4;
  o.directions = 8;
  const RenderResult r = render_checked(s, o);
  const RgCamera cam = make_camera(s.camera, o.width, o.height);
  auto cast = [&](double fx, double fy) {  // fx, fy: image position in pixels
    const double a = 2.0 * fx / o.width - 1.0, b = 1.0 - 2.0 * fy / o.height;
    D3 d;
    for (int c = 0; c < 3; ++c) d[c] = cam.forward[c] + a * cam.right[c] + b * cam.up[c];
    const double len = std::sqrt(dot(d, d));
    for (double& v : d) v /= len;
    return std::make_pair(cpu_cast(s.triangles, d3(cam.eye), d), d);
  };
  std::size_t checked = 0, empty = 0;
  for (int y = 0; y < o.height; ++y)
    for (int x = 0; x < o.width; ++x) {
      const std::size_t p = static_cast<std::size_t>(y) * o.width + x;
      const auto [centre, d] = cast(x + 0.5, y + 0.5);
      double lo = centre.t, hi = centre.t;
      bool one = true;
      for (const auto& [cx, cy] : {std::pair{0.0, 0.0}, {1.0, 0.0}, {0.0, 1.0}, {1.0, 1.0}}) {
        const CpuHit h = cast(x + cx, y + cy).first;
        one = one && h.triangle == centre.triangle;
        lo = std::min(lo, h.t);
        hi = std::max(hi, h.t);
      }
      if (!one) continue;
      const float* albedo = r.aovs.albedo.rgb.data() + 3 * p;
      const float* normal = r.aovs.normal.rgb.data() + 3 * p;
      const float* depth = r.aovs.depth.rgb.data() + 3 * p;
      if (centre.triangle < 0) {
        ++empty;
        for (int c = 0; c < 3; ++c)
          EXPECT_EQ(albedo[c] + normal[c] + depth[c], 0.0f) << x << "," << y;
        continue;
      }
      ++checked;
      const RgTriangle& t = s.triangles[centre.triangle];
      D3 n = cross(sub(d3(t.v1), d3(t.v0)), sub(d3(t.v2), d3(t.v0)));
      const double nl = std::sqrt(dot(n, n));
      for (double& v : n) v /= nl;
      if (dot(n, d) > 0.0)
        for (double& v : n) v = -v;
      const RgMaterial& m = s.materials[s.tri_material[centre.triangle]];
      for (int c = 0; c < 3; ++c) {
        EXPECT_NEAR(albedo[c], m.color[c], 1e-6) << x << "," << y;
        EXPECT_NEAR(normal[c], n[c], 1e-5) << x << "," << y;
        EXPECT_GE(depth[c], lo * (1.0 - 1e-5)) << x << "," << y;
        EXPECT_LE(depth[c], hi * (1.0 + 1e-5)) << x << "," << y;
      }
    }
  std::printf("%zu pixels on one triangle checked, %zu that see nothing\n", checked, empty);
  EXPECT_GT(checked, r.aa_mask.size() / 3);  // at 3:2 the box fills about half the view
}

}  // namespace
}  // namespace rg
