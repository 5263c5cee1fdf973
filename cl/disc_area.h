/* The area of a disc clipped to a triangle, in the disc's plane: what a photon density
 * estimate divides by when its search disc runs over the edge of a surface (the
 * boundary bias of plain k-NN, which darkens every corner by up to a factor of 4).
 * Plain scalar C so the host tests and the kernels compile the same code. */
#ifndef RASTERGI_DISC_AREA_H
#define RASTERGI_DISC_AREA_H

#ifdef __OPENCL_C_VERSION__
#define RG_DA_SQRT sqrt
#define RG_DA_ATAN2 atan2
#define RG_DA_INLINE inline
#else
#include <cmath>
#define RG_DA_SQRT std::sqrt
#define RG_DA_ATAN2 std::atan2
#define RG_DA_INLINE inline
#endif

/* Signed area of disc(0, r) intersected with triangle (0, a, b), positive when (0, a, b)
 * is counter-clockwise. The edge a->b is cut where it crosses the circle; each piece
 * inside the circle adds its triangle with the origin, each piece outside adds the
 * circular sector it subtends. Every piece is bounded by r^2, so the sum over a large
 * triangle's three edges does not cancel catastrophically. */
RG_DA_INLINE float rg_disc_wedge_area(float ax, float ay, float bx, float by, float r) {
  const float dx = bx - ax, dy = by - ay;
  const float A = dx * dx + dy * dy;
  const float r2 = r * r;
  float ts[4];
  int nt = 0;
  ts[nt++] = 0.0f;
  if (A > 0.0f) {
    const float B = ax * dx + ay * dy, C = ax * ax + ay * ay - r2;
    const float disc = B * B - A * C;
    if (disc > 0.0f) {
      const float s = RG_DA_SQRT(disc);
      const float t1 = (-B - s) / A, t2 = (-B + s) / A;
      if (t1 > 0.0f && t1 < 1.0f) ts[nt++] = t1;
      if (t2 > 0.0f && t2 < 1.0f) ts[nt++] = t2;
    }
  }
  ts[nt++] = 1.0f;
  float area = 0.0f;
  for (int i = 0; i + 1 < nt; ++i) {
    const float px = ax + ts[i] * dx, py = ay + ts[i] * dy;
    const float qx = ax + ts[i + 1] * dx, qy = ay + ts[i + 1] * dy;
    const float cr = px * qy - py * qx;
    const float tm = 0.5f * (ts[i] + ts[i + 1]);
    const float mx = ax + tm * dx, my = ay + tm * dy;
    if (mx * mx + my * my <= r2)
      area += 0.5f * cr;
    else
      area += 0.5f * r2 * RG_DA_ATAN2(cr, px * qx + py * qy);
  }
  return area;
}

/* Area of disc(c, r) intersected with triangle (p0, p1, p2), any orientation. */
RG_DA_INLINE float rg_disc_triangle_area(float cx, float cy, float r, float x0, float y0, float x1,
                                         float y1, float x2, float y2) {
  x0 -= cx, y0 -= cy, x1 -= cx, y1 -= cy, x2 -= cx, y2 -= cy;
  const float s = rg_disc_wedge_area(x0, y0, x1, y1, r) + rg_disc_wedge_area(x1, y1, x2, y2, r) +
                  rg_disc_wedge_area(x2, y2, x0, y0, r);
  return s < 0.0f ? -s : s;
}

#endif
