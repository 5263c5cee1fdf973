// Scenes and helpers the tests share: the analytic furnace boxes, a checked render,
// the repository's paths, and the double-precision CPU oracles.
#pragma once

#include <array>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "host/render/render.h"
#include "host/scene/scene.h"
#include "tests/memory_files.h"

namespace rg::test {

// An inward-facing box [-1,1]^3 whose walls have albedo 0.5 and emission 0.5 (radiance
// 1 everywhere, analytically), optionally with a small octahedron of `inner` material
// ("mirror" or "glass") at the centre. Camera inside, `res` x `res`.
MemoryFiles furnace_scene(const std::string& inner, int res, int spp);

// The furnace box at 16x16 with `mtl` for its walls' material library.
Scene furnace_box(const std::string& mtl);

// A render with validation on that also checks what every render must hold: no
// validation message, no NaN, Inf or negative value in any term (gtest failures).
RenderResult render_checked(const Scene& s, const RenderOptions& o);

// An image's relMSE against the stored reference in `scene_dir`/reference (its `name`:
// a term or "total"), less the reference's own noise (its reference.json); an image
// smaller by an integer factor is compared with the reference box-filtered to its size.
struct TrueError {
  double truth = 0.0, measured = 0.0, reference_noise = 0.0;
};
TrueError true_error(const Image& img, const std::string& scene_dir, const std::string& name);

// The render's own error estimate (render_error.h) against its true relMSE, per term and
// in total: the relMSE against the stored reference in `scene_dir`/reference less the
// reference's own noise (its reference.json). Each must be within a factor of 2, or both
// under 1e-5 (a tenth of the smallest error goal, 1e-4); a term whose reference's
// noise is more than half the relMSE measured against it is not judged (the reference
// cannot tell the render's error there), and is printed as such. With `terms` false only
// the total is held to it (the terms are printed). A render smaller than the reference
// by an integer factor is compared with the reference box-filtered to its size. `factor`
// replaces the 2 where a case documents that the estimate is known to be further off.
void expect_error_estimate_matches(const RenderResult& r, const std::string& scene_dir,
                                   const std::string& label, bool terms = true,
                                   double factor = 2.0);

// The repository's scene folder, e.g. source_path("scenes/cornell-box").
std::string source_path(const std::string& rel);

// An empty folder of that name under the system's temporary directory (emptied if it
// was there), for a test's outputs.
std::string fresh_dir(const std::string& name);

// Double-precision vectors for the CPU oracles the device tests compare against.
using D3 = std::array<double, 3>;
inline D3 sub(D3 a, D3 b) {
  return {a[0] - b[0], a[1] - b[1], a[2] - b[2]};
}
inline D3 cross(D3 a, D3 b) {
  return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
}
inline double dot(D3 a, D3 b) {
  return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}
inline D3 d3(const float* v) {
  return {v[0], v[1], v[2]};
}

struct CpuHit {
  int triangle = -1;  // index into the triangles, or -1 for a miss
  double t = -1.0, b1 = 0.0, b2 = 0.0;
};

// Moller-Trumbore in double, both faces, edges inclusive: the ray o + t d meets `tri`
// at t with barycentrics (b1, b2) of v1 and v2; t may be any sign. Empty: parallel or
// outside.
std::optional<CpuHit> ray_triangle(const RgTriangle& tri, D3 o, D3 d);

// Closest hit over all triangles, both faces, t > 0, Moller-Trumbore in double: with
// float vertices the double arithmetic decides each edge far more finely than a
// rasterizer or a float kernel, so it serves as the truth.
CpuHit cpu_cast(const std::vector<RgTriangle>& tris, D3 o, D3 d);

// Le times the image-plane area, in pixels of an image `height` pixels high (any width:
// pixels are square), of every emissive
// triangle whose front faces the camera, as if nothing hid it and all of it were in
// the image: the integral over each triangle of Le cos(theta_e) / (r^2 cos^3(theta_c))
// times H^2 / (4 tan^2(fov_y / 2)) (pixels per solid angle), by the midpoint rule on
// 64 x 64 cells of the triangle; no clipping, so it checks the emitters' images.
std::array<double, 3> unhidden_emitter_flux(const Scene& s, int height);

// Validation messages, one a line, for a failure message.
std::string joined(const std::vector<std::string>& lines);

}  // namespace rg::test
