/* Photon emission and tracing. One work-item per photon. Emission uses a Halton
 * sequence over the photon index (with a seeded Cranley-Patterson rotation), so the
 * maps are smooth for a given count and a seed reproduces them; bounces use the
 * counter-based RNG.
 *
 * Global pass (num_spheres == 0): photons leave the lights cosine-distributed, each
 * with exactly its light's power / its photon count; every diffuse hit is stored.
 * Caustic pass (num_spheres > 0): photons are aimed into the cones of the specular
 * objects' bounding spheres (one chosen uniformly; the pdf sums over every cone that
 * holds the direction), weighted for that aiming; a photon is stored only at its first
 * diffuse hit after at least one specular bounce (L S+ D), then stops.
 *
 * Stores go through an atomic counter; the host sorts by key, so the order does not
 * depend on scheduling. A store past `capacity` is counted, not written: the host
 * then grows the buffer and traces again. */
#include "bvh_traverse.h"
#include "photon_types.h"
#include "rng.h"
#include "sampling.h"
#include "surface.h"

inline float radical_inverse(uint i, uint base) {
  float inv = 1.0f / (float)base, f = inv, r = 0.0f;
  while (i > 0) {
    r += (float)(i % base) * f;
    i /= base;
    f *= inv;
  }
  return fmin(r, 0x1.fffffep-1f);
}

inline float halton(uint i, uint dim, uint seed) {
  const uint primes[6] = {2, 3, 5, 7, 11, 13};
  float shift = (float)(rng_hash(seed * 6u + dim + 0x51ed27u) >> 8) * (1.0f / 16777216.0f);
  float x = radical_inverse(i, primes[dim]) + shift;
  return x >= 1.0f ? x - 1.0f : x;
}

inline float3 uniform_cone(float3 axis, float cos_max, float u1, float u2) {
  float c = 1.0f - u1 * (1.0f - cos_max);
  float s = sqrt(fmax(0.0f, 1.0f - c * c));
  float phi = 2.0f * RG_PI * u2;
  float3 t, b;
  onb(axis, &t, &b);
  return normalize(s * cos(phi) * t + s * sin(phi) * b + c * axis);
}

/* Cosine of the cone from p around sphere s, or -1 when p is inside it (then the
 * "cone" is the whole sphere of directions). */
inline float cone_cos(float3 p, __global const RgSphere* s, float3* axis) {
  float3 d = vload3(0, s->centre) - p;
  float dist2 = dot(d, d);
  float r2 = s->radius * s->radius;
  if (dist2 <= r2) {
    *axis = (float3)(0.0f, 0.0f, 1.0f);
    return -1.0f;
  }
  *axis = d * rsqrt(dist2);
  return sqrt(1.0f - r2 / dist2);
}

inline void store(__global RgPhoton* out, __global volatile uint* counter, uint capacity, float3 p,
                  float3 power, float3 dir, float3 n, int prev, int caustic_path, uint key) {
  uint slot = atomic_inc(counter);
  if (slot >= capacity) return;
  RgPhoton ph;
  vstore3(p, 0, ph.pos);
  ph.key = key;
  vstore3(power, 0, ph.power);
  ph.prev = prev;
  vstore3(dir, 0, ph.dir);
  ph.axis = 3;
  vstore3(n, 0, ph.normal);
  ph.caustic_path = caustic_path;
  out[slot] = ph;
}

__kernel void trace_photons(__global const RgTriangle* tris, __global const RgBvhNode* nodes,
                            __global const int* tri_material, __global const RgMaterial* materials,
                            __global const RgPhotonLight* plights, __global const RgSphere* spheres,
                            __constant const RgPhotonParams* prm, __global RgPhoton* out,
                            __global volatile uint* counter, __global volatile int* back_hits) {
  const uint i = get_global_id(0);
  if (i >= prm->num_photons) return;
  Bvh bvh;
  bvh.nodes = nodes;
  bvh.tris = tris;

  /* The light that owns photon i. */
  int lo = 0, hi = prm->num_lights - 1;
  while (lo < hi) {
    int mid = (lo + hi + 1) / 2;
    if (plights[mid].first <= i)
      lo = mid;
    else
      hi = mid - 1;
  }
  __global const RgPhotonLight* L = plights + lo;
  /* Index within the light, so each light's photons are a stratified Halton set. The
   * photons of even and of odd path index are the halves the density estimates' noise
   * is measured by (noise_halves.h), so each must be a well-spread set of its own: the
   * even ones take the first half of the light's Halton points and the odd ones the
   * second, not alternate points, which base 2 would split into the two halves of the
   * light. (By the light's own index m: its first photon's global parity only swaps
   * the halves' names.) */
  const uint m = i - L->first;
  const uint j = (m & 1u) ? (L->count + 1u) / 2u + m / 2u : m / 2u;
  const uint seed = prm->seed * 2654435761u + prm->pass * 97u + (uint)lo * 7919u;
  __global const RgTriangle* lt = tris + L->triangle;
  float3 y = triangle_point(lt, halton(j, 0, seed), halton(j, 1, seed));
  float3 nl = triangle_normal(lt);
  float3 power = vload3(0, L->power);
  float3 dir;
  if (prm->num_spheres == 0) {
    dir = cosine_hemisphere(nl, halton(j, 2, seed), halton(j, 3, seed));
  } else {
    int pick = min((int)(halton(j, 4, seed) * (float)prm->num_spheres), prm->num_spheres - 1);
    float3 axis;
    float cm = cone_cos(y, spheres + pick, &axis);
    dir = uniform_cone(axis, cm, halton(j, 2, seed), halton(j, 3, seed));
    float cos_y = dot(dir, nl);
    if (!(cos_y > 0.0f)) return; /* aimed below the light's face: no power that way */
    float pdf = 0.0f;            /* solid-angle pdf of dir under the mixture of cones */
    for (int s = 0; s < prm->num_spheres; ++s) {
      float3 a;
      float c = cone_cos(y, spheres + s, &a);
      if (dot(dir, a) >= c) pdf += 1.0f / (2.0f * RG_PI * (1.0f - c));
    }
    pdf /= (float)prm->num_spheres;
    /* L->power holds Le * area / count for this pass (set by the host). */
    power *= cos_y / pdf;
  }
  float3 org = offset_origin(y, nl, dir, prm->ray_epsilon);
  Rng rng = rng_make(prm->seed ^ 0x7a3f19u, i, prm->pass);
  int prev = RG_PREV_LIGHT;
  bool diffuse_seen = false;
  uint stores = 0;
  for (uint depth = 0; depth < prm->max_depth; ++depth) {
    RayPre r = ray_pre(org, dir);
    int tri;
    float bu, bv;
    float t = bvh_closest(bvh, &r, 0.0f, INFINITY, &tri, &bu, &bv);
    if (t < 0.0f) return;
    const Surface sf = surface_at(tris + tri, bu, bv, dir);
    const float3 p = sf.p, n = sf.n;
    __global const RgMaterial* m = materials + tri_material[tri];
    if (m->type == RG_MAT_DIFFUSE) {
      /* Light on a diffuse triangle's back: it gets a lattice on that side too. */
      if (!(sf.cos_in > 0.0f)) atomic_or(back_hits + tri, 1);
      if (prm->num_spheres > 0) { /* caustic pass: L S+ D only */
        if (prev == RG_PREV_SPECULAR)
          store(out, counter, prm->capacity, p, power, -dir, n, prev, 1, i * RG_PHOTON_MAX_STORES);
        return;
      }
      store(out, counter, prm->capacity, p, power, -dir, n, prev, diffuse_seen ? 0 : 1,
            i * RG_PHOTON_MAX_STORES + stores);
      if (++stores >= RG_PHOTON_MAX_STORES) return;
      /* Russian roulette by albedo: survivors carry power * albedo / q. */
      float3 albedo = mat_color(m);
      float q = fmin(fmax(albedo.x, fmax(albedo.y, albedo.z)), 1.0f);
      if (!(rng_float(&rng) < q)) return;
      power *= albedo / q;
      dir = cosine_hemisphere(n, rng_float(&rng), rng_float(&rng));
      prev = RG_PREV_DIFFUSE;
      diffuse_seen = true;
    } else {
      float3 w;
      dir = scatter_specular(m, &sf, dir, &rng, &w);
      power *= w;
      prev = RG_PREV_SPECULAR;
    }
    org = offset_origin(p, sf.ng, dir, prm->ray_epsilon);
  }
}
