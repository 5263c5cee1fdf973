/* Watertight ray/triangle intersection (Woop, Benthin, Wald, JCGT 2013): a ray through
 * a shared edge or vertex hits at least one of the triangles, so closed meshes do not
 * leak. Falls back to double precision when an edge function is exactly zero. */
#ifndef RASTERGI_TRIANGLE_H
#define RASTERGI_TRIANGLE_H

#include "shared_types.h"

#ifdef cl_khr_fp64
#pragma OPENCL EXTENSION cl_khr_fp64 : enable
#endif

/* OpenCL contracts a*b - c*d into fma by default; then the edge function of a shared
 * edge is no longer the exact negative of its neighbour's, and rays within an ulp of
 * the edge miss both triangles. Watertightness needs plain, separately rounded ops. */
#pragma OPENCL FP_CONTRACT OFF

/* Per-ray constants of the watertight test. */
typedef struct {
  float3 org;
  float3 dir;
  float3 inv_dir;
  int kx, ky, kz;
  float sx, sy, sz;
} RayPre;

inline float vget(float3 v, int k) {
  return k == 0 ? v.x : (k == 1 ? v.y : v.z);
}

inline RayPre ray_pre(float3 org, float3 dir) {
  RayPre r;
  r.org = org;
  r.dir = dir;
  float3 a = fabs(dir);
  int kz = (a.x > a.y) ? (a.x > a.z ? 0 : 2) : (a.y > a.z ? 1 : 2);
  int kx = kz == 2 ? 0 : kz + 1;
  int ky = kx == 2 ? 0 : kx + 1;
  if (vget(dir, kz) < 0.0f) { /* keep the winding, so the sign of det means the face */
    int t = kx;
    kx = ky;
    ky = t;
  }
  r.kx = kx;
  r.ky = ky;
  r.kz = kz;
  float dz = vget(dir, kz);
  r.sx = vget(dir, kx) / dz;
  r.sy = vget(dir, ky) / dz;
  r.sz = 1.0f / dz;
  /* A zero component would give inf * 0 = NaN in the slab test; a tiny one is exact
   * enough (the slab then spans the whole line). */
  float3 d = dir;
  d.x = fabs(d.x) < 1e-30f ? copysign(1e-30f, d.x) : d.x;
  d.y = fabs(d.y) < 1e-30f ? copysign(1e-30f, d.y) : d.y;
  d.z = fabs(d.z) < 1e-30f ? copysign(1e-30f, d.z) : d.z;
  r.inv_dir = 1.0f / d;
  return r;
}

/* Returns the hit distance in (tmin, tmax), or -1. u, v: barycentrics of v1, v2. */
inline float intersect_triangle(const RayPre* r, __global const RgTriangle* tri, float tmin,
                                float tmax, float* out_u, float* out_v) {
  float3 A = vload3(0, tri->v0) - r->org;
  float3 B = vload3(0, tri->v1) - r->org;
  float3 C = vload3(0, tri->v2) - r->org;
  float Ax = vget(A, r->kx) - r->sx * vget(A, r->kz);
  float Ay = vget(A, r->ky) - r->sy * vget(A, r->kz);
  float Bx = vget(B, r->kx) - r->sx * vget(B, r->kz);
  float By = vget(B, r->ky) - r->sy * vget(B, r->kz);
  float Cx = vget(C, r->kx) - r->sx * vget(C, r->kz);
  float Cy = vget(C, r->ky) - r->sy * vget(C, r->kz);
  float U = Cx * By - Cy * Bx;
  float V = Ax * Cy - Ay * Cx;
  float W = Bx * Ay - By * Ax;
#ifdef cl_khr_fp64
  if (U == 0.0f || V == 0.0f || W == 0.0f) {
    U = (float)((double)Cx * (double)By - (double)Cy * (double)Bx);
    V = (float)((double)Ax * (double)Cy - (double)Ay * (double)Cx);
    W = (float)((double)Bx * (double)Ay - (double)By * (double)Ax);
  }
#endif
  if ((U < 0.0f || V < 0.0f || W < 0.0f) && (U > 0.0f || V > 0.0f || W > 0.0f)) return -1.0f;
  float det = U + V + W;
  if (det == 0.0f) return -1.0f;
  float Az = r->sz * vget(A, r->kz);
  float Bz = r->sz * vget(B, r->kz);
  float Cz = r->sz * vget(C, r->kz);
  float T = U * Az + V * Bz + W * Cz;
  float inv_det = 1.0f / det;
  float t = T * inv_det;
  if (!(t > tmin && t < tmax)) return -1.0f;
  /* Barycentric of v1 is V/det (edge opposite v1), of v2 is W/det. */
  *out_u = V * inv_det;
  *out_v = W * inv_det;
  return t;
}

#endif
