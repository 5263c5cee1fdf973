/* Gather points from the G-buffer. A texel that sees a diffuse surface is a gather
 * point as it is; one that sees a mirror or glass follows the specular chain by ray
 * tracing, branching deterministically at glass (reflection and refraction, each with
 * its Fresnel weight; total internal reflection) and cutting branches by weight and
 * depth, so specular pixels carry no sampling noise.
 *
 * The emitted term is not summed here: the emitters' images
 * (host/stages/primary/emitter_images.h) count emitters on the first surface and those
 * reached by reflecting off it exactly, and chain_emission below walks the same chains
 * at many sub-pixel samples for the rest (refraction, two or more reflections).
 *
 * Two launches over the same texels: gather_count counts each texel's points, the host
 * turns the counts into offsets, and gather_write writes them there, so the output's
 * order (and every sum over it) is the same on every run. */
#include "bvh_traverse.h"
#include "rng.h"
#include "sampling.h"
#include "shared_types.h"
#include "surface.h"

#define RG_CHAIN_STACK 32

typedef struct {
  float3 org, dir, w;
  int depth;
  bool imaged; /* its emission is in the emitters' images */
} Branch;

typedef struct {
  Bvh bvh;
  __global const int* prim_index;   /* BVH order -> scene order */
  __global const int* scene_to_bvh; /* scene order -> BVH order */
  __global const int* tri_material; /* BVH order */
  __global const RgMaterial* materials;
} GatherScene;

/* The gather point for diffuse surface `sf` on BVH triangle `tri`. */
inline void emit_point(const GatherScene* s, int tri, float b1, float b2, const Surface* sf,
                       float3 w, int pixel, __global const RgMaterial* m,
                       __global RgGatherPoint* out) {
  RgGatherPoint g;
  vstore3(sf->p, 0, g.pos);
  g.pixel = pixel;
  vstore3(sf->n, 0, g.normal);
  g.triangle = s->prim_index[tri];
  vstore3(w, 0, g.weight);
  g.b1 = b1;
  vstore3(mat_color(m), 0, g.albedo);
  g.b2 = b2;
  *out = g;
}

/* Walks one texel's chain. With out == 0 it only counts; else it writes its points to
 * out[0..]. Returns the count; adds the emission seen to *emitted. */
/* The camera ray through a sample (the RgCamera convention). */
inline float3 camera_dir(__constant const RgCamera* cam, RgCameraSample cs) {
  const int px = cs.pixel % cam->width, py = cs.pixel / cam->width;
  const float fu = ((float)px + cs.jx) / (float)cam->width;
  const float fv = ((float)py + cs.jy) / (float)cam->height;
  return normalize(vload3(0, cam->forward) + (2.0f * fu - 1.0f) * vload3(0, cam->right) +
                   (1.0f - 2.0f * fv) * vload3(0, cam->up));
}

inline uint walk_texel(const GatherScene* s, __constant const RgCamera* cam,
                       __constant const RgGatherParams* prm, RgPrimaryHit hit, RgCameraSample cs,
                       __global RgGatherPoint* out, float3* emitted) {
  *emitted = (float3)(0.0f);
  if (hit.triangle == RG_NO_TRIANGLE) return 0;
  const int pixel = cs.pixel;
  float3 dir = camera_dir(cam, cs);
  const float inv_spp = cs.weight; /* the sample's share of its pixel */
  Branch stack[RG_CHAIN_STACK];
  int sp = 0;
  uint count = 0;
  /* The first surface comes from the G-buffer; later ones from the BVH. */
  int tri = s->scene_to_bvh[hit.triangle];
  float b1 = hit.b1, b2 = hit.b2;
  float3 w = (float3)(inv_spp);
  int depth = 0;
  bool imaged = true;
  for (;;) {
    __global const RgTriangle* T = s->bvh.tris + tri;
    const Surface sf = surface_at(T, b1, b2, dir);
    __global const RgMaterial* m = s->materials + s->tri_material[tri];
    if (sf.cos_in > 0.0f && !imaged) *emitted += w * mat_emission(m);
    if (m->type == RG_MAT_DIFFUSE) {
      if (out) emit_point(s, tri, b1, b2, &sf, w, pixel, m, out + count);
      ++count;
    } else if (depth < (int)prm->max_depth) {
      float3 dirs[2], ws[2];
      const int nb = specular_branches(m, &sf, dir, dirs, ws);
      for (int b = nb - 1; b >= 0; --b) {
        const float3 wb = w * ws[b];
        if (fmax(wb.x, fmax(wb.y, wb.z)) < prm->min_weight * inv_spp) continue;
        if (sp == RG_CHAIN_STACK) continue; /* unreachable for max_depth < 32 */
        stack[sp].org = offset_origin(sf.p, sf.ng, dirs[b], prm->ray_epsilon);
        stack[sp].dir = dirs[b];
        stack[sp].w = wb;
        stack[sp].depth = depth + 1;
        stack[sp].imaged = depth == 0 && b == 0; /* b == 0: the reflected branch */
        ++sp;
      }
    }
    /* Next branch: trace it to its surface. */
    bool found = false;
    while (sp > 0 && !found) {
      --sp;
      const Branch br = stack[sp];
      RayPre r = ray_pre(br.org, br.dir);
      int t;
      float u, v;
      if (bvh_closest(s->bvh, &r, 0.0f, INFINITY, &t, &u, &v) < 0.0f) continue;
      tri = t;
      b1 = u;
      b2 = v;
      dir = br.dir;
      w = br.w;
      depth = br.depth;
      imaged = br.imaged;
      found = true;
    }
    if (!found) break;
  }
  return count;
}

#define GATHER_KERNEL_ARGS                                                    \
  __global const RgTriangle *tris, __global const RgBvhNode *nodes,           \
      __global const int *prim_index, __global const int *scene_to_bvh,       \
      __global const int *tri_material, __global const RgMaterial *materials, \
      __constant const RgCamera *cam, __constant const RgGatherParams *prm,   \
      __global const RgPrimaryHit *texels, __global const RgCameraSample *samples

#define GATHER_SCENE_INIT        \
  GatherScene s;                 \
  s.bvh.nodes = nodes;           \
  s.bvh.tris = tris;             \
  s.prim_index = prim_index;     \
  s.scene_to_bvh = scene_to_bvh; \
  s.tri_material = tri_material; \
  s.materials = materials;

/* One work-item per camera sample: texels[id] is where samples[id] first hits. */
__kernel void gather_count(GATHER_KERNEL_ARGS, __global uint* counts) {
  const uint id = get_global_id(0);
  if (id >= prm->num_samples) return;
  GATHER_SCENE_INIT
  float3 e;
  counts[id] = walk_texel(&s, cam, prm, texels[id], samples[id], 0, &e);
}

__kernel void gather_write(GATHER_KERNEL_ARGS, __global const uint* offsets,
                           __global RgGatherPoint* out) {
  const uint id = get_global_id(0);
  if (id >= prm->num_samples) return;
  GATHER_SCENE_INIT
  float3 e;
  walk_texel(&s, cam, prm, texels[id], samples[id], out + offsets[id], &e);
}

/* One work-item per listed pixel: the mean, over `spp` sub-pixel positions (the host's
 * jitter, shifted per pixel), of the emission its specular chains meet beyond what the
 * emitters' images count. No gather point is written, so a chain costs its rays only,
 * and a light seen through glass gets many samples in every pixel that can see it.
 * out[2 id]: the mean; out[2 id + 1]: its noise, half the difference of the means over
 * the positions of even and of odd index (each a run of one Kronecker sequence;
 * host/render/render_error.h), 0 for one position. */
__kernel void chain_emission(__global const RgTriangle* tris, __global const RgBvhNode* nodes,
                             __global const int* prim_index, __global const int* scene_to_bvh,
                             __global const int* tri_material, __global const RgMaterial* materials,
                             __constant const RgCamera* cam, __constant const RgGatherParams* prm,
                             __global const uint* pixels, __global const float* jitter,
                             const uint spp, const uint seed, __global float4* out) {
  const uint id = get_global_id(0);
  if (id >= prm->num_samples) return;
  GATHER_SCENE_INIT
  const uint pixel = pixels[id];
  Rng rng = rng_make(seed, pixel, 0x65u);
  const float sx = rng_float(&rng), sy = rng_float(&rng);
  const float3 eye = vload3(0, cam->eye);
  float3 sum = (float3)(0.0f), sum_odd = (float3)(0.0f);
  for (uint k = 0; k < spp; ++k) {
    RgCameraSample cs;
    cs.pixel = (int)pixel;
    cs.jx = jitter[2 * k] + sx;
    cs.jy = jitter[2 * k + 1] + sy;
    cs.jx -= floor(cs.jx);
    cs.jy -= floor(cs.jy);
    cs.weight = 1.0f / (float)spp;
    RayPre r = ray_pre(eye, camera_dir(cam, cs));
    int tri;
    float u, v;
    const float t = bvh_closest(s.bvh, &r, 0.0f, INFINITY, &tri, &u, &v);
    if (t < 0.0f) continue;
    RgPrimaryHit h;
    h.triangle = (uint)prim_index[tri];
    h.b1 = u;
    h.b2 = v;
    h.t = t;
    float3 e;
    walk_texel(&s, cam, prm, h, cs, 0, &e);
    sum += e;
    if (k & 1u) sum_odd += e;
  }
  /* e is weighted 1 / spp: the halves' means are (sum - sum_odd) spp / n_even and
   * sum_odd spp / n_odd. */
  float3 noise = (float3)(0.0f);
  if (spp > 1u)
    noise = 0.5f * (float)spp *
            ((sum - sum_odd) / (float)((spp + 1u) / 2u) - sum_odd / (float)(spp / 2u));
  out[2 * id] = (float4)(sum, 0.0f);
  out[2 * id + 1] = (float4)(noise, 0.0f);
}

/* The first surface of camera samples the G-buffer did not render (the extra samples
 * of selective anti-aliasing), by ray tracing: the same RgPrimaryHit a texel holds. */
__kernel void primary_hits(__global const RgTriangle* tris, __global const RgBvhNode* nodes,
                           __global const int* prim_index, __constant const RgCamera* cam,
                           __constant const RgGatherParams* prm,
                           __global const RgCameraSample* samples, __global RgPrimaryHit* out) {
  const uint id = get_global_id(0);
  if (id >= prm->num_samples) return;
  Bvh bvh;
  bvh.nodes = nodes;
  bvh.tris = tris;
  const float3 org = vload3(0, cam->eye), dir = camera_dir(cam, samples[id]);
  RayPre r = ray_pre(org, dir);
  int tri;
  float u, v;
  const float t = bvh_closest(bvh, &r, 0.0f, INFINITY, &tri, &u, &v);
  RgPrimaryHit h;
  h.triangle = t < 0.0f ? RG_NO_TRIANGLE : (uint)prim_index[tri];
  h.b1 = u;
  h.b2 = v;
  h.t = t;
  out[id] = h;
}
