/* k-nearest-neighbour search in the pointerless kd-tree (host/scene/kd_tree.h): a bounded
 * max-heap in private memory, a maximum radius, a normal test that rejects photons on
 * surfaces facing another way, so corners and the far side of a thin wall do not leak,
 * and the query's visibility star (cl/visibility_star.h), so a surface running on past
 * a wall does not either. */
#ifndef RASTERGI_KNN_H
#define RASTERGI_KNN_H

#include "noise_halves.h"
#include "photon_types.h"
#include "visibility_star.h"

#define RG_KD_STACK 64
#define RG_NORMAL_COS 0.9f /* photons whose normal is within ~25 degrees count */
/* ... and that lie within RG_SLAB_FRACTION (photon_types.h) of the maximum search
 * radius of the query's tangent plane. */

inline bool photon_accepted(__global const RgPhoton* p, float3 d, float3 n, float slab,
                            const Star* star) {
  return dot(vload3(0, p->normal), n) >= RG_NORMAL_COS && fabs(dot(d, n)) <= slab &&
         star_contains(star, d);
}

/* Whether a node of the top levels is out of the search's reach: its photons' box is
 * outside the box that holds every photon the tests can accept, or farther from q than
 * sqrt(r2), or none of their normals can pass the normal test (the largest dot with n
 * over their normals' box is below it; a margin covers rounding). The tree's split
 * planes alone cannot tell: a node's cell runs on to infinity past its outermost
 * photons, so a query in empty space (a sealed room beside a lit one, with no photon to
 * find and the ball never shrinking) would walk every cell along the photons' edge
 * nearest it; and on a thin wall's dark side, every photon of its lit side lies in the
 * ball, to be rejected one by one. */
inline bool node_out_of_reach(__global const RgKdBounds* bounds, uint id, float3 q, float3 n,
                              float r2, float3 blo, float3 bhi) {
  if (id == 0u || id >= RG_KD_BOUNDED_NODES) return false;
  __global const RgKdBounds* b = bounds + id;
  const float3 lo = vload3(0, b->lo), hi = vload3(0, b->hi);
  if (lo.x > bhi.x || lo.y > bhi.y || lo.z > bhi.z || hi.x < blo.x || hi.y < blo.y || hi.z < blo.z)
    return true;
  const float3 d = fmax(fmax(lo - q, q - hi), (float3)(0.0f));
  if (dot(d, d) >= r2) return true;
  const float3 best = fmax(vload3(0, b->normal_lo) * n, vload3(0, b->normal_hi) * n);
  return best.x + best.y + best.z < RG_NORMAL_COS - 1e-5f;
}

/* The heap number of a node's child (2 id + side), or 0 past the bounded levels. */
inline uint child_id(uint id, int high_side) {
  return id != 0u && id < RG_KD_BOUNDED_NODES ? 2u * id + (uint)high_side : 0u;
}

/* Whether the far side of a split at `split` on `axis` (q on the low side when delta <
 * 0) reaches into the search box. */
inline bool far_side_in_box(float delta, int axis, float split, float3 lo, float3 hi) {
  float b = delta < 0.0f ? (axis == 0 ? hi.x : (axis == 1 ? hi.y : hi.z))
                         : (axis == 0 ? lo.x : (axis == 1 ? lo.y : lo.z));
  return delta < 0.0f ? b >= split : b <= split;
}

typedef struct {
  float d2[RG_KNN_MAX];
  int idx[RG_KNN_MAX];
  int n;
} KnnHeap;

inline void heap_push(KnnHeap* h, int k, float d2, int idx) {
  if (h->n < k) { /* sift up */
    int i = h->n++;
    while (i > 0) {
      int parent = (i - 1) / 2;
      if (h->d2[parent] >= d2) break;
      h->d2[i] = h->d2[parent];
      h->idx[i] = h->idx[parent];
      i = parent;
    }
    h->d2[i] = d2;
    h->idx[i] = idx;
    return;
  }
  /* Full: replace the farthest (the root) and sift down. */
  int i = 0;
  for (;;) {
    int c = 2 * i + 1;
    if (c >= k) break;
    if (c + 1 < k && h->d2[c + 1] > h->d2[c]) ++c;
    if (h->d2[c] <= d2) break;
    h->d2[i] = h->d2[c];
    h->idx[i] = h->idx[c];
    i = c;
  }
  h->d2[i] = d2;
  h->idx[i] = idx;
}

/* Fills h with the (up to) k nearest photons within max_r2 that photon_accepted takes.
 * Returns the squared search radius that bounds them: the k-th distance when k were
 * found, else max_r2. */
inline float knn_search(__global const RgPhoton* ph, __global const RgKdBounds* bounds, uint num,
                        float3 q, float3 n, int k, float max_r2, const Star* star, KnnHeap* h) {
  int lo_s[RG_KD_STACK], hi_s[RG_KD_STACK];
  uint id_s[RG_KD_STACK];
  float pd_s[RG_KD_STACK];
  int sp = 0;
  h->n = 0;
  float r2 = max_r2;
  const float slab = RG_SLAB_FRACTION * sqrt(max_r2);
  float3 blo, bhi;
  star_box(star, q, n, slab, &blo, &bhi);
  lo_s[0] = 0;
  hi_s[0] = (int)num;
  id_s[0] = 1u;
  pd_s[0] = 0.0f;
  sp = 1;
  while (sp > 0) {
    --sp;
    int lo = lo_s[sp], hi = hi_s[sp];
    uint id = id_s[sp];
    if (pd_s[sp] >= r2) continue; /* the splitting plane is farther than the k-th */
    while (lo < hi) {
      if (node_out_of_reach(bounds, id, q, n, r2, blo, bhi)) break;
      int mid = lo + (hi - lo) / 2;
      __global const RgPhoton* p = ph + mid;
      float3 pos = vload3(0, p->pos);
      float3 d = pos - q;
      float d2 = dot(d, d);
      if (d2 < r2 && photon_accepted(p, d, n, slab, star)) {
        heap_push(h, k, d2, mid);
        if (h->n == k) r2 = h->d2[0];
      }
      int axis = p->axis;
      if (axis > 2) break;
      float delta = (axis == 0 ? q.x : (axis == 1 ? q.y : q.z)) - p->pos[axis];
      int nlo, nhi, flo, fhi;
      if (delta < 0.0f) {
        nlo = lo, nhi = mid, flo = mid + 1, fhi = hi;
      } else {
        nlo = mid + 1, nhi = hi, flo = lo, fhi = mid;
      }
      float pd = delta * delta;
      if (pd < r2 && flo < fhi && sp < RG_KD_STACK &&
          far_side_in_box(delta, axis, p->pos[axis], blo, bhi)) {
        lo_s[sp] = flo;
        hi_s[sp] = fhi;
        id_s[sp] = child_id(id, delta < 0.0f);
        pd_s[sp] = pd;
        ++sp;
      }
      lo = nlo;
      hi = nhi;
      id = child_id(id, !(delta < 0.0f));
    }
  }
  return h->n == k ? r2 : max_r2;
}

/* The photon's path index: what the map's halves for the noise are taken by
 * (noise_halves.h; photon_trace.cl makes each a well-spread set), not the tree index,
 * since the tree orders photons by position. */
inline uint photon_path(__global const RgPhoton* p) {
  return p->key / RG_PHOTON_MAX_STORES;
}

/* Up to this many radii at once (range_sums). */
#define RG_RANGE_RADII 8

/* For each of the nr radii sqrt(r2[j]) (ascending), the summed power of every photon
 * within it that passes the tests above (slab from the maximum radius, as knn_search),
 * and how many there were: fixed-radius estimates, for counts beyond a private heap, in
 * one walk over the largest ball. cone_k > 0: each photon weighted by Jensen's cone
 * filter, 1 - d / (cone_k r[j]). noise[j]: the sum's signed sum (noise_halves.h);
 * var[j]: the sum of the squares of the photons' weighted powers (R + G + B), the
 * Poisson variance of that sum. */
inline void range_sums(__global const RgPhoton* ph, __global const RgKdBounds* bounds, uint num,
                       float3 q, float3 n, const float* r2, int nr, float slab, const Star* star,
                       float cone_k, float3* sum, float3* noise, float* var, int* count) {
  float cone_r[RG_RANGE_RADII];
  for (int j = 0; j < nr; ++j) {
    cone_r[j] = cone_k > 0.0f ? cone_k * sqrt(r2[j]) : 0.0f;
    sum[j] = noise[j] = (float3)(0.0f);
    var[j] = 0.0f;
    count[j] = 0;
  }
  const float r2_max = r2[nr - 1];
  int lo_s[RG_KD_STACK], hi_s[RG_KD_STACK];
  uint id_s[RG_KD_STACK];
  int sp = 1;
  float3 blo, bhi;
  star_box(star, q, n, slab, &blo, &bhi);
  lo_s[0] = 0;
  hi_s[0] = (int)num;
  id_s[0] = 1u;
  while (sp > 0) {
    --sp;
    int lo = lo_s[sp], hi = hi_s[sp];
    uint id = id_s[sp];
    while (lo < hi) {
      if (node_out_of_reach(bounds, id, q, n, r2_max, blo, bhi)) break;
      int mid = lo + (hi - lo) / 2;
      __global const RgPhoton* p = ph + mid;
      float3 d = vload3(0, p->pos) - q;
      const float d2 = dot(d, d);
      if (d2 < r2_max && photon_accepted(p, d, n, slab, star)) {
        const float3 power = vload3(0, p->power);
        const uint path = photon_path(p);
        const float dist = sqrt(d2);
        for (int j = 0; j < nr; ++j) {
          if (!(d2 < r2[j])) continue;
          const float w = cone_r[j] > 0.0f ? 1.0f - dist / cone_r[j] : 1.0f;
          sum[j] += w * power;
          noise[j] += half_sign(path, w * power);
          const float l = w * (power.x + power.y + power.z);
          var[j] += l * l;
          ++count[j];
        }
      }
      int axis = p->axis;
      if (axis > 2) break;
      float delta = (axis == 0 ? q.x : (axis == 1 ? q.y : q.z)) - p->pos[axis];
      int nlo, nhi, flo, fhi;
      if (delta < 0.0f) {
        nlo = lo, nhi = mid, flo = mid + 1, fhi = hi;
      } else {
        nlo = mid + 1, nhi = hi, flo = lo, fhi = mid;
      }
      if (delta * delta < r2_max && flo < fhi && sp < RG_KD_STACK &&
          far_side_in_box(delta, axis, p->pos[axis], blo, bhi)) {
        lo_s[sp] = flo;
        hi_s[sp] = fhi;
        id_s[sp] = child_id(id, delta < 0.0f);
        ++sp;
      }
      lo = nlo;
      hi = nhi;
      id = child_id(id, !(delta < 0.0f));
    }
  }
}

/* range_sums at one radius. */
inline float3 range_sum(__global const RgPhoton* ph, __global const RgKdBounds* bounds, uint num,
                        float3 q, float3 n, float r2, float slab, const Star* star, float cone_k,
                        int* count, float3* noise) {
  float3 sum;
  float var;
  range_sums(ph, bounds, num, q, n, &r2, 1, slab, star, cone_k, &sum, noise, &var, count);
  return sum;
}

#endif
