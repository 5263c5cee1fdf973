/* The area of the surface a density estimate's search ball covers: the diffuse
 * triangles (their front sides, facing within the photons' normal test of the query
 * normal) inside the ball and the query's visibility star, found through a BVH over
 * those triangles. Dividing by this
 * instead of pi r^2 removes the boundary bias at edges and corners and stays exact on
 * curved or slanted neighbours, because the photons are gathered from the same ball. */
#ifndef RASTERGI_SURFACE_AREA_H
#define RASTERGI_SURFACE_AREA_H

#include "disc_area.h"
#include "knn.h"
#include "shared_types.h"

#define RG_AREA_STACK 64
/* The most triangles one ball's area is summed over. A ball reaching more lies on a
 * finely tessellated surface (a coarse edge or corner is a few large triangles), where
 * the surface is smooth at the ball's scale and pi r^2 is right; without this cap the
 * cost grows with the tessellation: 13 min for the lattice of a 1M-triangle sphere. */
#define RG_AREA_MAX_TRIS 64

/* Area of ball(q, r) intersected with the triangle's plane region (and the star), or 0
 * when its front does not face n or its plane lies outside the photons' slab
 * (cl/knn.h). */
inline float ball_triangle_area(float3 q, float3 n, float r2, float slab, const Star* star,
                                __global const RgTriangle* t) {
  float3 v0 = vload3(0, t->v0), v1 = vload3(0, t->v1), v2 = vload3(0, t->v2);
  float3 e1 = v1 - v0, e2 = v2 - v0;
  float3 ng = cross(e1, e2);
  float len = length(ng);
  float l1 = length(e1);
  if (!(len > 0.0f) || !(l1 > 0.0f)) return 0.0f;
  ng /= len;
  if (dot(ng, n) < RG_NORMAL_COS) return 0.0f;
  float d = dot(q - v0, ng);
  if (fabs(d) > slab) return 0.0f;
  float rho2 = r2 - d * d;
  if (!(rho2 > 0.0f)) return 0.0f;
  float3 c = q - d * ng;
  float3 u = e1 / l1, w = cross(ng, u);
  float3 a = v0 - c, b = v1 - c, cc = v2 - c;
  const float2 ta = (float2)(dot(a, u), dot(a, w)), tb = (float2)(dot(b, u), dot(b, w)),
               tc = (float2)(dot(cc, u), dot(cc, w));
  const float rho = sqrt(rho2);
  const float full = rg_disc_triangle_area(0.0f, 0.0f, rho, ta.x, ta.y, tb.x, tb.y, tc.x, tc.y);
  return star->blocked && full > 0.0f
             ? star_triangle_disc_area(star, n, ng, d, u, w, ta, tb, tc, rho, full)
             : full;
}

/* The area, or -1 when more than RG_AREA_MAX_TRIS triangles overlap the ball. */
inline float surface_area_in_ball(__global const RgBvhNode* nodes, __global const RgTriangle* tris,
                                  float3 q, float3 n, float r2, float slab, const Star* star) {
  int stack[RG_AREA_STACK];
  int sp = 0, node = 0, counted = 0;
  float area = 0.0f;
  for (;;) {
    __global const RgBvhNode* nd = nodes + node;
    float3 dd = q - clamp(q, vload3(0, nd->bmin), vload3(0, nd->bmax));
    if (dot(dd, dd) <= r2) {
      if (nd->count > 0) {
        for (int i = 0; i < nd->count; ++i) {
          float a = ball_triangle_area(q, n, r2, slab, star, tris + nd->offset + i);
          if (a > 0.0f && ++counted > RG_AREA_MAX_TRIS) return -1.0f;
          area += a;
        }
      } else if (sp < RG_AREA_STACK) { /* depth <= 60 (host/scene/bvh.h): never full */
        stack[sp++] = nd->offset;
        node = node + 1;
        continue;
      }
    }
    if (sp == 0) break;
    node = stack[--sp];
  }
  return area;
}

#endif
