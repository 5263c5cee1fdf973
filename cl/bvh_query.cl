/* Closest-hit and any-hit queries for a batch of rays: the BVH tests compare these
 * against brute force, and the benchmarks time them. */
#include "bvh_traverse.h"
#include "shared_types.h"

__kernel void closest_hit(__global const RgTriangle* tris, __global const RgBvhNode* nodes,
                          __global const int* prim_index, __global const RgRay* rays,
                          __global RgHit* hits, int n) {
  int i = get_global_id(0);
  if (i >= n) return;
  Bvh bvh;
  bvh.nodes = nodes;
  bvh.tris = tris;
  RayPre r = ray_pre(vload3(0, rays[i].org), vload3(0, rays[i].dir));
  int tri = -1;
  float u = 0.0f, v = 0.0f;
  float t = bvh_closest(bvh, &r, rays[i].org[3], rays[i].dir[3], &tri, &u, &v);
  RgHit h;
  h.t = t;
  h.triangle = t >= 0.0f ? prim_index[tri] : -1;
  h.u = u;
  h.v = v;
  hits[i] = h;
}

__kernel void any_hit(__global const RgTriangle* tris, __global const RgBvhNode* nodes,
                      __global const RgRay* rays, __global int* occluded, int n) {
  int i = get_global_id(0);
  if (i >= n) return;
  Bvh bvh;
  bvh.nodes = nodes;
  bvh.tris = tris;
  RayPre r = ray_pre(vload3(0, rays[i].org), vload3(0, rays[i].dir));
  occluded[i] = bvh_occluded(bvh, &r, rays[i].org[3], rays[i].dir[3]) ? 1 : 0;
}
