/* Sampling and scattering helpers of the kernels: cosine hemisphere, light choice by
 * power, triangle points, Fresnel for a perfect dielectric. */
#ifndef RASTERGI_SAMPLING_H
#define RASTERGI_SAMPLING_H

#include "rng.h"
#include "shared_types.h"

#define RG_PI 3.14159265358979323846f

/* An orthonormal basis around n (Duff et al. 2017). */
inline void onb(float3 n, float3* t, float3* b) {
  float s = n.z >= 0.0f ? 1.0f : -1.0f;
  float a = -1.0f / (s + n.z);
  float c = n.x * n.y * a;
  *t = (float3)(1.0f + s * n.x * n.x * a, s * c, -s * n.x);
  *b = (float3)(c, s + n.y * n.y * a, -n.y);
}

inline float3 cosine_hemisphere(float3 n, float u1, float u2) {
  float r = sqrt(u1);
  float phi = 2.0f * RG_PI * u2;
  float3 t, b;
  onb(n, &t, &b);
  float z = sqrt(fmax(0.0f, 1.0f - u1));
  return normalize(r * cos(phi) * t + r * sin(phi) * b + z * n);
}

/* The first light whose threshold is >= u (see RgLight). */
inline int pick_light(__global const RgLight* lights, int n, uint u) {
  int lo = 0, hi = n - 1;
  while (lo < hi) {
    int mid = (lo + hi) / 2;
    if (u <= lights[mid].threshold)
      hi = mid;
    else
      lo = mid + 1;
  }
  return lo;
}

inline float3 triangle_point(__global const RgTriangle* t, float u1, float u2) {
  float su = sqrt(u1);
  float b0 = 1.0f - su, b1 = u2 * su;
  float3 v0 = vload3(0, t->v0), v1 = vload3(0, t->v1), v2 = vload3(0, t->v2);
  return b0 * v0 + b1 * v1 + (1.0f - b0 - b1) * v2;
}

inline float3 triangle_normal(__global const RgTriangle* t) {
  float3 v0 = vload3(0, t->v0);
  return normalize(cross(vload3(0, t->v1) - v0, vload3(0, t->v2) - v0));
}

/* Unpolarised Fresnel reflectance at a dielectric boundary; eta = n_incident /
 * n_transmitted, cos_i > 0. Returns 1 for total internal reflection. */
inline float fresnel_dielectric(float cos_i, float eta, float* cos_t) {
  float sin2_t = eta * eta * fmax(0.0f, 1.0f - cos_i * cos_i);
  if (sin2_t >= 1.0f) {
    *cos_t = 0.0f;
    return 1.0f;
  }
  float ct = sqrt(1.0f - sin2_t);
  *cos_t = ct;
  float rs = (eta * cos_i - ct) / (eta * cos_i + ct);
  float rp = (cos_i - eta * ct) / (cos_i + eta * ct);
  return 0.5f * (rs * rs + rp * rp);
}

inline float3 mat_color(__global const RgMaterial* m) {
  return vload3(0, m->color);
}
inline float3 mat_emission(__global const RgMaterial* m) {
  return vload3(0, m->emission);
}

#endif
