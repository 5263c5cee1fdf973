/* Density estimates at query points from a photon map: irradiance E (W/m^2 in scene
 * units) from the k nearest photons, with a box filter (the global map's irradiance on
 * the model) or Jensen's cone filter (caustics). The box estimate divides by the area of
 * the surface inside the search ball (cl/surface_area.h), not pi r^2, so edges and
 * corners are not darkened, and can widen to a fixed radius holding many more photons
 * than the heap does. Each estimate comes with its noise: the signed sum of
 * noise_halves.h over its photons by path (photon_path, knn.h), half the difference of
 * the estimates of the map's two halves at the same radius and area. Also the raw neighbour lists,
 * so the tests can compare them with brute force. */
#include "knn.h"
#include "photon_types.h"
#include "surface_area.h"

#define RG_PI 3.14159265358979323846f

/* The query's visibility star, or one that sees everything when no occluders are given. */
inline Star query_star(__global const RgTriangle* occ_tris, __global const RgBvhNode* occ_nodes,
                       __constant const RgDensityParams* prm, float3 q, float3 n) {
  if (prm->num_occluders == 0) return star_open(n, prm->max_radius);
  Bvh occ;
  occ.nodes = occ_nodes;
  occ.tris = occ_tris;
  return star_build(occ, q, n, prm->max_radius, prm->ray_epsilon);
}

__kernel void density_estimate(__global const RgPhoton* photons, __global const RgKdBounds* bounds,
                               __global const RgQuery* queries,
                               __constant const RgDensityParams* prm,
                               __global const RgTriangle* surf_tris,
                               __global const RgBvhNode* surf_nodes,
                               __global const RgTriangle* occ_tris,
                               __global const RgBvhNode* occ_nodes, __global float4* out) {
  /* out[4i]: irradiance and photons used; out[4i + 1]: the noise; out[4i + 2]: the blur
   * (the estimate's bias, from two radii; 0 without a choice of radii); out[4i + 3]: the
   * blur's noise. */
  uint i = get_global_id(0);
  if (i >= prm->num_queries) return;
  float3 q = vload3(0, queries[i].pos), n = vload3(0, queries[i].normal);
  const Star star = query_star(occ_tris, occ_nodes, prm, q, n);
  KnnHeap h;
  int k = (int)min(prm->k, (uint)RG_KNN_MAX);
  const float max_r2 = prm->max_radius * prm->max_radius;
  float r2 = knn_search(photons, bounds, prm->num_photons, q, n, k, max_r2, &star, &h);
  float3 sum = (float3)(0.0f);
  float3 noise = (float3)(0.0f), blur = (float3)(0.0f), blur_noise = (float3)(0.0f);
  int used = 0;
  /* When the k-th photon sets the radius it lies on the ball's edge; counting it would
   * overestimate by k/(k-1) (for a Poisson process, (k-1)/A(r_k) is the unbiased
   * density). It is the heap's root, slot 0. */
  const int first = h.n == k ? 1 : 0;
  if (prm->range_count > (uint)k && h.n == k && k > 1) {
    /* Widen the k-NN radius to one expected to hold range_count photons (the count
     * grows as r^2 in a plane, an edge or a corner alike) and sum them all: a fixed
     * radius has no k-th-photon bias, and the noise falls as 1/sqrt(range_count). */
    const float w2 = min(r2 * (float)prm->range_count / (float)(k - 1), max_r2);
    /* With ici_gamma the radius is chosen per query (the intersection of confidence
     * intervals, Katkovnik's ICI rule for kernel estimates) among radii from the k-NN
     * one to the widened one, their discs' areas spaced by about 2x: the largest whose
     * estimate's interval (the estimate +- gamma of its Poisson deviation) meets those of
     * all smaller radii. Where the caustic is flat they agree and the widest is kept;
     * across a sharp edge the widening's blur soon moves the estimate outside the
     * narrower ones' intervals. */
    float radii2[RG_RANGE_RADII];
    int nr = 1;
    if (prm->ici_gamma > 0.0f && w2 > r2)
      nr = clamp((int)round(log2(w2 / r2)) + 1, 2, RG_RANGE_RADII);
    for (int j = 0; j < nr; ++j)
      radii2[j] = j == nr - 1 ? w2 : r2 * pow(w2 / r2, (float)j / (float)(nr - 1));
    float3 sums[RG_RANGE_RADII], noises[RG_RANGE_RADII];
    float vars[RG_RANGE_RADII];
    int counts[RG_RANGE_RADII];
    range_sums(photons, bounds, prm->num_photons, q, n, radii2, nr,
               RG_SLAB_FRACTION * prm->max_radius, &star, prm->cone ? prm->cone_k : 0.0f, sums,
               noises, vars, counts);
    int pick = nr - 1;
    float areas[RG_RANGE_RADII];
    for (int j = 0; j < nr; ++j)
      areas[j] = star.blocked ? star_disc_area(&star, sqrt(radii2[j])) : RG_PI * radii2[j];
    if (nr > 1) {
      float lo = -INFINITY, hi = INFINITY;
      for (int j = 0; j < nr; ++j) {
        const float a = areas[j];
        const float f = (sums[j].x + sums[j].y + sums[j].z) / a, d = sqrt(vars[j]) / a;
        lo = fmax(lo, f - prm->ici_gamma * d);
        hi = fmin(hi, f + prm->ici_gamma * d);
        if (lo > hi) {
          pick = j - 1;
          break;
        }
      }
    }
    r2 = radii2[pick];
    sum = sums[pick];
    noise = noises[pick];
    used = counts[pick];
    /* The blur, from the pair of radii about the pick (the next narrower, or the next
     * wider where the narrowest was picked): where the density is smooth the estimate's
     * mean is the density plus c times its disc's area (the second-order Taylor term),
     * so the pick's bias is c a_pick, c from the pair's difference. Its noise is the
     * same combination of the pair's noises, so that blur^2 - blur_noise^2 is the
     * product of the two halves' blurs, whose mean would be the square of the blur's
     * mean for independent halves (render_error.h). They are not quite: every radius
     * is a multiple of r_k, inside which the halves' counts sum to k, so the product
     * reads low, by about a fifth of the estimate's variance on a flat density
     * (tests/photon_density_test.cpp; the pairs (0, pick) and (1, pick) read lower).
     * In the disc's units: divided by the pick's area below. */
    if (nr > 1) {
      const int a = pick > 0 ? pick - 1 : 0, b = a + 1;
      const float g = areas[pick] / (areas[b] - areas[a]);
      blur = g * (sums[b] * (areas[pick] / areas[b]) - sums[a] * (areas[pick] / areas[a]));
      blur_noise =
          g * (noises[b] * (areas[pick] / areas[b]) - noises[a] * (areas[pick] / areas[a]));
    }
    if (prm->cone) {
      const float norm = 1.0f - 2.0f / (3.0f * prm->cone_k);
      sum /= norm;
      noise /= norm;
      blur /= norm;
      blur_noise /= norm;
    }
  } else if (prm->cone) {
    float r = sqrt(r2);
    for (int j = first; j < h.n; ++j) {
      float w = 1.0f - sqrt(h.d2[j]) / (prm->cone_k * r);
      float3 power = w * vload3(0, photons[h.idx[j]].power);
      sum += power;
      noise += half_sign(photon_path(photons + h.idx[j]), power);
    }
    const float norm = 1.0f - 2.0f / (3.0f * prm->cone_k);
    sum /= norm;
    noise /= norm;
    used = h.n - first;
  } else {
    for (int j = first; j < h.n; ++j) {
      float3 power = vload3(0, photons[h.idx[j]].power);
      sum += power;
      noise += half_sign(photon_path(photons + h.idx[j]), power);
    }
    used = h.n - first;
  }
  /* Without surfaces, past the area cap, or on a back face (its own surface is not
   * among the front faces and no area is found): the disc, cut to the star. */
  float area = star.blocked ? star_disc_area(&star, sqrt(r2)) : RG_PI * r2;
  if (prm->num_surface_tris > 0 && !prm->cone) {
    /* The cone filter's weights would need their integral over the clipped disc; it
     * keeps the full disc (cut to the star). */
    float a = surface_area_in_ball(surf_nodes, surf_tris, q, n, r2,
                                   RG_SLAB_FRACTION * prm->max_radius, &star);
    if (a > 0.0f) area = a;
  }
  /* No area: the query sees none of its surface (a star closed all round). */
  const bool found = r2 > 0.0f && area > 0.0f;
  out[4 * i] = (float4)(found ? sum / area : (float3)(0.0f), (float)used);
  out[4 * i + 1] = (float4)(found ? noise / area : (float3)(0.0f), 0.0f);
  out[4 * i + 2] = (float4)(found ? blur / area : (float3)(0.0f), 0.0f);
  out[4 * i + 3] = (float4)(found ? blur_noise / area : (float3)(0.0f), 0.0f);
}

/* The neighbour indices (tree order) of each query, unordered, -1 padded. */
__kernel void knn_indices(__global const RgPhoton* photons, __global const RgKdBounds* bounds,
                          __global const RgQuery* queries, __constant const RgDensityParams* prm,
                          __global int* out) {
  uint i = get_global_id(0);
  if (i >= prm->num_queries) return;
  KnnHeap h;
  int k = (int)min(prm->k, (uint)RG_KNN_MAX);
  const float3 n = vload3(0, queries[i].normal);
  const Star all = star_open(n, prm->max_radius);
  knn_search(photons, bounds, prm->num_photons, vload3(0, queries[i].pos), n, k,
             prm->max_radius * prm->max_radius, &all, &h);
  for (int j = 0; j < k; ++j) out[(size_t)i * k + j] = j < h.n ? h.idx[j] : -1;
}
