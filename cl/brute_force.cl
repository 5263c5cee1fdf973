/* Brute-force closest hit over every triangle: the oracle the BVH tests compare
 * against. It uses the same watertight triangle test, so any disagreement is the
 * BVH's (build or traversal), not a rounding difference between two tests. Each
 * triangle is first checked against its bounding sphere (centre, radius with margin,
 * from the host), a conservative rejection that keeps the search exhaustive but skips
 * the full test for triangles the ray cannot touch. */
#include "shared_types.h"
#include "triangle.h"

__kernel void brute_closest(__global const RgTriangle* tris, __global const float4* spheres,
                            int num_tris, __global const RgRay* rays, __global RgHit* hits, int n) {
  int i = get_global_id(0);
  if (i >= n) return;
  RayPre r = ray_pre(vload3(0, rays[i].org), vload3(0, rays[i].dir));
  float best = rays[i].dir[3];
  int best_tri = -1;
  float bu = 0.0f, bv = 0.0f;
  const float3 o = vload3(0, rays[i].org), d = vload3(0, rays[i].dir);
  for (int k = 0; k < num_tris; ++k) {
    const float4 sp = spheres[k];
    const float3 m = sp.xyz - o;
    const float b = dot(m, d);
    /* Behind the origin, beyond the best hit, or off the line by more than the radius
     * (with a relative margin for the cancellation in |m|^2 - b^2). */
    if (b < -sp.w || b - sp.w > best) continue;
    if (dot(m, m) - b * b > sp.w * sp.w * 1.001f + 1e-6f * dot(m, m)) continue;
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
