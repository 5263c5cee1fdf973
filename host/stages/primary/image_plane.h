// The camera's image plane as exact geometry: convex polygons in space projected onto
// it (in pixels from the top-left corner), clipped to each other and cut into the
// pieces each pixel holds. For what must be exact at any size on the image: the
// emitters' images (emitter_images.h) and the mirror and glass faces whose chains the
// chain emission walks (gather_points.h).
#pragma once

#include <algorithm>
#include <cmath>
#include <glm/glm.hpp>
#include <vector>

#include "cl/shared_types.h"

namespace rg {

inline glm::dvec3 to_dvec3(const float* v) {
  return {v[0], v[1], v[2]};
}

inline std::vector<glm::dvec3> corners(const RgTriangle& t) {
  return {to_dvec3(t.v0), to_dvec3(t.v1), to_dvec3(t.v2)};
}

// A convex polygon clipped to the half-space where the affine `side` is >= 0.
template <class P, class Side>
std::vector<P> clip(const std::vector<P>& poly, Side side) {
  std::vector<P> out;
  const std::size_t n = poly.size();
  for (std::size_t i = 0; i < n; ++i) {
    const P& a = poly[i];
    const P& b = poly[(i + 1) % n];
    const double sa = side(a), sb = side(b);
    if (sa >= 0.0) out.push_back(a);
    if ((sa >= 0.0) != (sb >= 0.0)) out.push_back(a + (b - a) * (sa / (sa - sb)));
  }
  return out;
}

double signed_area(const std::vector<glm::dvec2>& p);

// `subject` clipped to the convex polygon `window` (empty if nothing is left).
std::vector<glm::dvec2> intersect(std::vector<glm::dvec2> subject,
                                  const std::vector<glm::dvec2>& window);

// The pinhole camera of RgCamera (the kernels' rays), as a projection onto the image
// plane in pixels from the top-left corner.
struct ImagePlane {
  glm::dvec3 eye, forward, right, up;
  double right2, up2, near, width, height;

  ImagePlane(const RgCamera& c, double near_distance);
  glm::dvec2 project(glm::dvec3 p) const;
  // What a convex polygon in space covers of the image (empty if nothing).
  std::vector<glm::dvec2> image_of(const std::vector<glm::dvec3>& poly) const;
};

// Calls f(piece, pixel) for the part `piece` of the convex image polygon `image` in
// each pixel (y * width + x) it covers.
template <class F>
void for_each_pixel_piece(const std::vector<glm::dvec2>& image, int width, int height, F f) {
  double y0 = image[0].y, y1 = y0;
  for (const glm::dvec2& p : image) y0 = std::min(y0, p.y), y1 = std::max(y1, p.y);
  const int j0 = std::max(0, static_cast<int>(std::floor(y0)));
  const int j1 = std::min(height - 1, static_cast<int>(std::floor(y1)));
  for (int j = j0; j <= j1; ++j) {
    std::vector<glm::dvec2> row = clip(image, [j](const glm::dvec2& p) { return p.y - j; });
    row = clip(row, [j](const glm::dvec2& p) { return j + 1.0 - p.y; });
    if (row.size() < 3) continue;
    double x0 = row[0].x, x1 = x0;
    for (const glm::dvec2& p : row) x0 = std::min(x0, p.x), x1 = std::max(x1, p.x);
    const int i0 = std::max(0, static_cast<int>(std::floor(x0)));
    const int i1 = std::min(width - 1, static_cast<int>(std::floor(x1)));
    for (int i = i0; i <= i1; ++i) {
      std::vector<glm::dvec2> piece = clip(row, [i](const glm::dvec2& p) { return p.x - i; });
      piece = clip(piece, [i](const glm::dvec2& p) { return i + 1.0 - p.x; });
      if (piece.size() >= 3) f(piece, static_cast<rg_u32>(j * width + i));
    }
  }
}

}  // namespace rg
