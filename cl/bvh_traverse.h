/* Closest-hit and any-hit traversal of the flattened SAH BVH (host/scene/bvh.h). Triangles
 * are stored in BVH order; a hit reports the BVH-order index. */
#ifndef RASTERGI_BVH_TRAVERSE_H
#define RASTERGI_BVH_TRAVERSE_H

#include "shared_types.h"
#include "triangle.h"

#define RG_BVH_STACK 64

typedef struct {
  __global const RgBvhNode* nodes;
  __global const RgTriangle* tris;
} Bvh;

/* Slab test; the far distance is widened by 2 gamma(3) (Ize 2013) so that rounding
 * never culls a box the ray touches. Returns the entry distance or INFINITY. */
inline float box_entry(const RayPre* r, __global const RgBvhNode* n, float tmin, float tmax) {
  float3 lo = (vload3(0, n->bmin) - r->org) * r->inv_dir;
  float3 hi = (vload3(0, n->bmax) - r->org) * r->inv_dir;
  float3 tn = fmin(lo, hi);
  float3 tf = fmax(lo, hi);
  float t0 = fmax(fmax(tn.x, tn.y), fmax(tn.z, tmin));
  float t1 = fmin(fmin(tf.x, tf.y), fmin(tf.z, tmax)) * 1.00000036f;
  return t0 <= t1 ? t0 : INFINITY;
}

/* Ties go to emitters (RgTriangle's v1[3]): an emitter wins over a non-emitter hit
 * up to this fraction of t nearer, so a light laid on a ceiling, in the ceiling's plane,
 * is the light wherever both are hit, in every stage that traces (the path tracer, the
 * chains, the photons), as the emitters' images count it. */
#define RG_EMITTER_TIE 1e-5f

/* Closest hit in (tmin, tmax): returns t (or -1) and the BVH-order triangle. */
inline float bvh_closest(Bvh bvh, const RayPre* r, float tmin, float tmax, int* out_tri,
                         float* out_u, float* out_v) {
  int stack[RG_BVH_STACK];
  int sp = 0;
  int node = 0;
  float best = tmax;
  int best_tri = -1;
  bool best_emits = false;
  /* The farthest a hit may still win: an emitter's, just past the best. */
  float reach = tmax;
  if (box_entry(r, bvh.nodes, tmin, reach) == INFINITY) return -1.0f;
  for (;;) {
    __global const RgBvhNode* n = bvh.nodes + node;
    if (n->count > 0) {
      for (int i = 0; i < n->count; ++i) {
        __global const RgTriangle* T = bvh.tris + n->offset + i;
        const bool emits = T->v1[3] != 0.0f;
        const float lim = best_tri < 0 || emits == best_emits
                              ? best
                              : (emits ? fmin(best * (1.0f + RG_EMITTER_TIE), tmax)
                                       : best * (1.0f - RG_EMITTER_TIE));
        float u, v;
        float t = intersect_triangle(r, T, tmin, lim, &u, &v);
        if (t > 0.0f) {
          best = t;
          best_tri = n->offset + i;
          best_emits = emits;
          reach = emits ? best : fmin(best * (1.0f + RG_EMITTER_TIE), tmax);
          *out_u = u;
          *out_v = v;
        }
      }
    } else {
      int a = node + 1, b = n->offset;
      float ta = box_entry(r, bvh.nodes + a, tmin, reach);
      float tb = box_entry(r, bvh.nodes + b, tmin, reach);
      if (ta > tb) {
        int s = a;
        a = b;
        b = s;
        float st = ta;
        ta = tb;
        tb = st;
      }
      if (ta != INFINITY) {
        if (tb != INFINITY && sp < RG_BVH_STACK) stack[sp++] = b;
        node = a;
        continue;
      }
    }
    /* Pop, skipping boxes that a closer hit has since ruled out. */
    for (;;) {
      if (sp == 0) {
        *out_tri = best_tri;
        return best_tri >= 0 ? best : -1.0f;
      }
      node = stack[--sp];
      if (box_entry(r, bvh.nodes + node, tmin, reach) != INFINITY) break;
    }
  }
}

/* Any hit in (tmin, tmax): for shadow rays. */
inline bool bvh_occluded(Bvh bvh, const RayPre* r, float tmin, float tmax) {
  int stack[RG_BVH_STACK];
  int sp = 0;
  stack[sp++] = 0;
  while (sp > 0) {
    int node = stack[--sp];
    __global const RgBvhNode* n = bvh.nodes + node;
    if (box_entry(r, n, tmin, tmax) == INFINITY) continue;
    if (n->count > 0) {
      for (int i = 0; i < n->count; ++i) {
        float u, v;
        if (intersect_triangle(r, bvh.tris + n->offset + i, tmin, tmax, &u, &v) > 0.0f) return true;
      }
    } else if (sp + 2 <= RG_BVH_STACK) {
      stack[sp++] = n->offset;
      stack[sp++] = node + 1;
    }
  }
  return false;
}

#endif
