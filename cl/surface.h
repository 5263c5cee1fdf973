/* What every tracing kernel does at a hit: rebuild the surface point from the
 * barycentrics, orient the normal to the incoming ray, scatter off a mirror or glass,
 * and push the next ray's origin off the surface by a scene-scaled epsilon. */
#ifndef RASTERGI_SURFACE_H
#define RASTERGI_SURFACE_H

#include "rng.h"
#include "sampling.h"
#include "shared_types.h"

typedef struct {
  float3 p;     /* on the triangle's plane: better than org + t dir */
  float3 ng;    /* geometric normal of the front (counter-clockwise) face */
  float3 n;     /* ng or -ng, facing the incoming ray */
  float cos_in; /* -dot(dir, ng): > 0 when the ray arrives at the front face */
} Surface;

inline Surface surface_at(__global const RgTriangle* T, float bu, float bv, float3 dir) {
  Surface s;
  float3 v0 = vload3(0, T->v0);
  float3 e1 = vload3(0, T->v1) - v0, e2 = vload3(0, T->v2) - v0;
  s.p = v0 + bu * e1 + bv * e2;
  s.ng = normalize(cross(e1, e2));
  s.cos_in = -dot(dir, s.ng);
  s.n = s.cos_in > 0.0f ? s.ng : -s.ng;
  return s;
}

/* The offset for a ray leaving p: an absolute part that follows the scene's size
 * (host: 1e-5 of its diagonal) plus a few ulps of p's own magnitude. */
inline float ray_eps(float eps, float3 p) {
  float3 a = fabs(p);
  return eps + 4e-6f * fmax(a.x, fmax(a.y, a.z));
}

/* Origin for a ray leaving p along dir, pushed off the surface to dir's side. */
inline float3 offset_origin(float3 p, float3 ng, float3 dir, float eps) {
  return p + (dot(dir, ng) > 0.0f ? ng : -ng) * ray_eps(eps, p);
}

/* Perfect mirror, or perfect glass with a Fresnel-weighted random choice between
 * reflection and refraction (total internal reflection included). Returns the new unit
 * direction and sets the throughput factor. */
inline float3 scatter_specular(__global const RgMaterial* m, const Surface* s, float3 dir, Rng* rng,
                               float3* weight) {
  if (m->type == RG_MAT_MIRROR) {
    *weight = mat_color(m);
    return normalize(dir + 2.0f * s->cos_in * s->ng); /* either side works */
  }
  float ci = fabs(s->cos_in);
  float eta = s->cos_in > 0.0f ? 1.0f / m->ior : m->ior;
  float ct;
  float F = fresnel_dielectric(ci, eta, &ct);
  if (rng_float(rng) < F) {
    *weight = (float3)(1.0f);
    return normalize(dir + 2.0f * ci * s->n);
  }
  *weight = mat_color(m);
  return normalize(eta * dir + (eta * ci - ct) * s->n);
}

/* Both ways light leaves a perfect specular surface, each with its weight: one for a
 * mirror or total internal reflection, reflection (Fresnel F) and refraction (1 - F,
 * times the glass's transmittance) otherwise. For the deterministic specular chains of
 * the render, where the path tracer above picks one at random. Returns the count. */
inline int specular_branches(__global const RgMaterial* m, const Surface* s, float3 dir,
                             float3 dirs[2], float3 weights[2]) {
  if (m->type == RG_MAT_MIRROR) {
    dirs[0] = normalize(dir + 2.0f * s->cos_in * s->ng);
    weights[0] = mat_color(m);
    return 1;
  }
  float ci = fabs(s->cos_in);
  float eta = s->cos_in > 0.0f ? 1.0f / m->ior : m->ior;
  float ct;
  float F = fresnel_dielectric(ci, eta, &ct);
  dirs[0] = normalize(dir + 2.0f * ci * s->n);
  weights[0] = (float3)(F);
  if (F >= 1.0f) return 1;
  dirs[1] = normalize(eta * dir + (eta * ci - ct) * s->n);
  weights[1] = (1.0f - F) * mat_color(m);
  return 2;
}

#endif
