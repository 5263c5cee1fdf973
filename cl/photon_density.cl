/* Density estimates at query points from a photon map: irradiance E (W/m^2 in scene
 * units) from the k nearest photons, with a box filter (the global map's irradiance on
 * the model) or Jensen's cone filter (caustics). Also the raw neighbour lists, so the
 * tests can compare them with brute force. */
#include "knn.h"
#include "photon_types.h"

#define RG_PI 3.14159265358979323846f

__kernel void density_estimate(__global const RgPhoton* photons, __global const RgQuery* queries,
                               __constant const RgDensityParams* prm, __global float4* out) {
  uint i = get_global_id(0);
  if (i >= prm->num_queries) return;
  float3 q = vload3(0, queries[i].pos), n = vload3(0, queries[i].normal);
  KnnHeap h;
  int k = (int)min(prm->k, (uint)RG_KNN_MAX);
  float r2 = knn_search(photons, prm->num_photons, q, n, k, prm->max_radius * prm->max_radius, &h);
  float3 sum = (float3)(0.0f);
  /* When the k-th photon sets the radius it lies on the disc's edge; counting it would
   * overestimate by k/(k-1) (for a Poisson process, (k-1)/(pi r_k^2) is the unbiased
   * density). It is the heap's root, slot 0. */
  const int first = h.n == k ? 1 : 0;
  if (prm->cone) {
    float r = sqrt(r2);
    for (int j = first; j < h.n; ++j) {
      float w = 1.0f - sqrt(h.d2[j]) / (prm->cone_k * r);
      sum += w * vload3(0, photons[h.idx[j]].power);
    }
    sum /= (1.0f - 2.0f / (3.0f * prm->cone_k));
  } else {
    for (int j = first; j < h.n; ++j) sum += vload3(0, photons[h.idx[j]].power);
  }
  float3 e = r2 > 0.0f ? sum / (RG_PI * r2) : (float3)(0.0f);
  out[i] = (float4)(e, (float)h.n);
}

/* The neighbour indices (tree order) of each query, unordered, -1 padded. */
__kernel void knn_indices(__global const RgPhoton* photons, __global const RgQuery* queries,
                          __constant const RgDensityParams* prm, __global int* out) {
  uint i = get_global_id(0);
  if (i >= prm->num_queries) return;
  KnnHeap h;
  int k = (int)min(prm->k, (uint)RG_KNN_MAX);
  knn_search(photons, prm->num_photons, vload3(0, queries[i].pos), vload3(0, queries[i].normal), k,
             prm->max_radius * prm->max_radius, &h);
  for (int j = 0; j < k; ++j) out[(size_t)i * k + j] = j < h.n ? h.idx[j] : -1;
}
