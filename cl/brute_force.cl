/* Brute-force closest hit over every triangle: the oracle the BVH tests compare
 * against. It uses the same watertight triangle test, so any disagreement is the
 * BVH's (build or traversal), not a rounding difference between two tests. */
#include "shared_types.h"
#include "triangle.h"

__kernel void brute_closest(__global const RgTriangle* tris, int num_tris,
                            __global const RgRay* rays, __global RgHit* hits, int n) {
  int i = get_global_id(0);
  if (i >= n) return;
  RayPre r = ray_pre(vload3(0, rays[i].org), vload3(0, rays[i].dir));
  float best = rays[i].dir[3];
  int best_tri = -1;
  float bu = 0.0f, bv = 0.0f;
  for (int k = 0; k < num_tris; ++k) {
    float u, v;
    float t = intersect_triangle(&r, tris + k, rays[i].org[3], best, &u, &v);
    if (t > 0.0f) {
      best = t;
      best_tri = k;
      bu = u;
      bv = v;
    }
  }
  RgHit h;
  h.t = best_tri >= 0 ? best : -1.0f;
  h.triangle = best_tri;
  h.u = bu;
  h.v = bv;
  hits[i] = h;
}
