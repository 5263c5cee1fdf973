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

/* Aiming the chains' sub-pixel samples at the emitters they can meet.
 *
 * A light seen through glass (or after two reflections) whose image is a small part of
 * a pixel is met by few of the pixel's uniform samples, or none. So a few seed chains
 * per pixel are walked with ray differentials (Igehy 1999: the chain's derivatives by
 * the sample's position in the pixel, exact for flat facets), and at every segment that
 * an emitter triangle faces, within the segment's length, the triangle is mapped back
 * through the linearised chain to the pixel: its preimage, clipped to the pixel, is a
 * region to sample where it is under a quarter of the pixel (the uniform samples meet a
 * larger one 16 times or more). Each region is found again from a seed at its centroid
 * and kept only if it contains that seed: a linearisation is exact at its seed, so the
 * chain from there meets the emitter. Without that check, regions linearised on one
 * facet of a curved surface were sampled where the chain crosses others (nested-glass's
 * emitted relMSE rose from 0.0014 to 0.0017). The pixel's samples then come from a
 * fixed mixture of the whole pixel (half of them) and those regions, weighted by the
 * power heuristic (Veach's multi-sample estimator, exponent 2), so the estimate stays
 * unbiased wherever the linearisation is wrong (a facet edge, a curved map) and only its
 * noise depends on how well the regions fit. (The balance heuristic leaves a region's
 * estimate at the mercy of the few uniform samples that fall in it: 1 in 32 moves it by
 * 3%.) A pixel without regions takes its uniform samples only, as before aiming. */
#define RG_AIM_REGIONS 8      /* emitters' regions; the faces' pieces (RgChainPieces) join them */
#define RG_AIM_VERTS 8        /* a triangle clipped to the pixel's square has at most 7 */
#define RG_AIM_MAX_AREA 0.25f /* of the pixel: the largest region aimed at */
#define RG_AIM_STACK 16
#define RG_AIM_MAX_LIGHTS 256 /* emitter triangles tried per segment */

typedef struct {
  float2 v[RG_AIM_VERTS]; /* counter-clockwise, in the pixel's [0,1]^2 */
  int n;
} Polygon;

typedef struct {
  Polygon f;
  float area;  /* in pixels */
  float power; /* the largest component of its chain's weight */
  int emitter;
  uint path; /* a hash of the branches its chain took (reflected or refracted, per bounce) */
} AimRegion;

typedef struct {
  float3 org, dir, w;
  float3 dox, doy, ddx, ddy; /* d org and d dir by the sample's x and y in the pixel */
  uint path;                 /* as AimRegion's */
  int depth;
  bool imaged;
} DiffBranch;

inline float poly_area(const Polygon* p) {
  float a = 0.0f;
  for (int i = 0; i < p->n; ++i) {
    const float2 u = p->v[i], w = p->v[(i + 1) % p->n];
    a += u.x * w.y - w.x * u.y;
  }
  return 0.5f * a;
}

/* p clipped to the left of the line a -> b (Sutherland-Hodgman); false where the result
 * would not fit. */
inline bool clip_half_plane(const Polygon* p, float2 a, float2 b, Polygon* out) {
  int m = 0;
  for (int i = 0; i < p->n; ++i) {
    const float2 u = p->v[i], w = p->v[(i + 1) % p->n];
    const float du = (b.x - a.x) * (u.y - a.y) - (b.y - a.y) * (u.x - a.x);
    const float dw = (b.x - a.x) * (w.y - a.y) - (b.y - a.y) * (w.x - a.x);
    if (m + 2 > RG_AIM_VERTS) return false;
    if (du >= 0.0f) out->v[m++] = u;
    if ((du >= 0.0f) != (dw >= 0.0f)) out->v[m++] = u + (w - u) * (du / (du - dw));
  }
  out->n = m;
  return true;
}

/* f clipped to the triangle t (either winding), in place; false, with f unchanged,
 * where the clip leaves nothing or does not fit. */
inline bool clip_to_triangle(Polygon* f, const float2 t[3]) {
  const bool ccw =
      (t[1].x - t[0].x) * (t[2].y - t[0].y) - (t[1].y - t[0].y) * (t[2].x - t[0].x) > 0.0f;
  const float2 tt[3] = {t[0], ccw ? t[1] : t[2], ccw ? t[2] : t[1]};
  Polygon a = *f, b;
  for (int i = 0; i < 3; ++i) {
    if (!clip_half_plane(&a, tt[i], tt[(i + 1) % 3], &b)) return false;
    a = b;
    if (a.n < 3) return false;
  }
  if (!(poly_area(&a) > 1e-12f)) return false;
  *f = a;
  return true;
}

inline bool polygon_contains(const Polygon* f, float2 x) {
  for (int i = 0; i < f->n; ++i) {
    const float2 p = f->v[i], q = f->v[(i + 1) % f->n];
    if ((q.x - p.x) * (x.y - p.y) - (q.y - p.y) * (x.x - p.x) < 0.0f) return false;
  }
  return true;
}

/* The centroid of polygon f (convex, so strictly inside it). */
inline float2 polygon_centroid(const Polygon* f) {
  float2 c = (float2)(0.0f);
  float a = 0.0f;
  for (int i = 1; i + 1 < f->n; ++i) {
    const float2 p = f->v[0], q = f->v[i], r = f->v[i + 1];
    const float ai = (q.x - p.x) * (r.y - p.y) - (q.y - p.y) * (r.x - p.x);
    c += ai * (p + q + r);
    a += ai;
  }
  return a > 0.0f ? c / (3.0f * a) : f->v[0];
}

/* A point of polygon f (of area `area`), uniform over it, from u in [0,1)^2: u.x
 * picks a triangle of its fan by area and is reused within it, so a well-spread u stays
 * well spread. */
inline float2 polygon_point(const Polygon* f, float area, float2 u) {
  float target = u.x * area;
  for (int i = 1; i + 1 < f->n; ++i) {
    const float2 a = f->v[0], b = f->v[i], c = f->v[i + 1];
    const float ai = 0.5f * ((b.x - a.x) * (c.y - a.y) - (b.y - a.y) * (c.x - a.x));
    if (target <= ai || i + 2 == f->n) {
      const float s = clamp(target / fmax(ai, 1e-30f), 0.0f, 1.0f), su = sqrt(s);
      return a * (1.0f - su) + b * (su * (1.0f - u.y)) + c * (su * u.y);
    }
    target -= ai;
  }
  return f->v[0];
}

/* The triangle v[] on the plane (point y0 on it, normal n) that segment br meets at
 * distance t, mapped back to the pixel through br's linearisation about the seed x0.
 * False where the map is degenerate (the plane edge-on). */
inline bool preimage(const DiffBranch* br, float t, float3 n, const float3 v[3], float2 x0,
                     float2 x[3]) {
  const float denom = dot(br->dir, n);
  float3 yx = br->dox + t * br->ddx, yy = br->doy + t * br->ddy;
  yx -= br->dir * (dot(yx, n) / denom);
  yy -= br->dir * (dot(yy, n) / denom);
  const float3 y0 = br->org + t * br->dir;
  const float a = dot(yx, yx), b = dot(yx, yy), c = dot(yy, yy), det = a * c - b * b;
  if (!(det > 1e-10f * a * c)) return false;
  for (int i = 0; i < 3; ++i) {
    const float3 r = v[i] - y0;
    const float p = dot(yx, r), q = dot(yy, r);
    x[i] = x0 + (float2)((c * p - b * q) / det, (a * q - b * p) / det);
  }
  return true;
}

inline void triangle_vertices(__global const RgTriangle* T, float3 v[3]) {
  v[0] = vload3(0, T->v0);
  v[1] = vload3(0, T->v1);
  v[2] = vload3(0, T->v2);
}

/* The emitters segment `br` (of length tmax) faces, as regions of the pixel. */
inline int aim_segment(const GatherScene* s, __global const RgLight* lights, uint num_lights,
                       const DiffBranch* br, float tmax, float2 x0, AimRegion* reg, int nreg) {
  for (uint l = 0; l < num_lights && nreg < RG_AIM_REGIONS; ++l) {
    float3 v[3];
    triangle_vertices(s->bvh.tris + lights[l].triangle, v);
    const float3 ne = cross(v[1] - v[0], v[2] - v[0]);
    const float denom = dot(br->dir, ne);
    if (!(denom < 0.0f)) continue; /* its back face, or edge-on: it emits from the front */
    const float te = dot(v[0] - br->org, ne) / denom;
    if (!(te > 0.0f) || te > tmax * 1.001f) continue;
    /* One region per emitter and chain: seeds whose chains branch the same way find
     * the same one. (Not one per place: a slab's echo, once round inside, lies almost
     * on the light's main image, 1% smaller.) */
    bool seen = false;
    for (int k = 0; k < nreg && !seen; ++k)
      seen = reg[k].emitter == (int)l && reg[k].path == br->path;
    float2 x[3];
    if (seen || !preimage(br, te, ne, v, x0, x)) continue;
    AimRegion r;
    r.f.n = 4;
    r.f.v[0] = (float2)(0.0f, 0.0f);
    r.f.v[1] = (float2)(1.0f, 0.0f);
    r.f.v[2] = (float2)(1.0f, 1.0f);
    r.f.v[3] = (float2)(0.0f, 1.0f);
    if (!clip_to_triangle(&r.f, x)) continue;
    r.area = poly_area(&r.f);
    if (r.area > RG_AIM_MAX_AREA) continue;
    r.emitter = (int)l;
    r.path = br->path;
    r.power = fmax(br->w.x, fmax(br->w.y, br->w.z));
    reg[nreg++] = r;
  }
  return nreg;
}

inline float3 reflect_diff(float3 dd, float3 ng) {
  return dd - 2.0f * dot(dd, ng) * ng;
}

/* d(refracted direction) for d' = eta d + (eta ci - ct) n, n facing the ray. */
inline float3 refract_diff(float3 dd, float3 n, float eta, float ci, float ct) {
  const float dci = -dot(dd, n);
  const float dct = eta * eta * ci * dci / fmax(ct, 1e-6f);
  return eta * dd + (eta * dci - dct) * n;
}

/* Walks the chains of the camera ray through x0 (in the pixel) as walk_texel does, with
 * differentials, adding to reg the regions of the emitters its segments beyond the
 * emitters' images face. Returns the region count. */
inline int aim_chains(const GatherScene* s, __constant const RgCamera* cam,
                      __constant const RgGatherParams* prm, __global const RgLight* lights,
                      uint num_lights, int pixel, float2 x0, AimRegion* reg, int nreg) {
  const int px = pixel % cam->width, py = pixel / cam->width;
  const float fu = ((float)px + x0.x) / (float)cam->width;
  const float fv = ((float)py + x0.y) / (float)cam->height;
  const float3 right = vload3(0, cam->right), up = vload3(0, cam->up);
  const float3 D = vload3(0, cam->forward) + (2.0f * fu - 1.0f) * right + (1.0f - 2.0f * fv) * up;
  const float len = length(D);
  DiffBranch stack[RG_AIM_STACK];
  DiffBranch b0;
  b0.org = vload3(0, cam->eye);
  b0.dir = D / len;
  b0.w = (float3)(1.0f);
  const float3 dDx = right * (2.0f / (float)cam->width), dDy = up * (-2.0f / (float)cam->height);
  b0.ddx = (dDx - b0.dir * dot(b0.dir, dDx)) / len;
  b0.ddy = (dDy - b0.dir * dot(b0.dir, dDy)) / len;
  b0.dox = b0.doy = (float3)(0.0f);
  b0.path = 0u;
  b0.depth = 0;
  b0.imaged = true;
  stack[0] = b0;
  int sp = 1;
  while (sp > 0 && nreg < RG_AIM_REGIONS) {
    const DiffBranch br = stack[--sp];
    RayPre ray = ray_pre(br.org, br.dir);
    int tri;
    float u, v;
    const float t = bvh_closest(s->bvh, &ray, 0.0f, INFINITY, &tri, &u, &v);
    if (!br.imaged)
      nreg = aim_segment(s, lights, num_lights, &br, t < 0.0f ? INFINITY : t, x0, reg, nreg);
    if (t < 0.0f || br.depth >= (int)prm->max_depth) continue;
    __global const RgMaterial* m = s->materials + s->tri_material[tri];
    if (m->type == RG_MAT_DIFFUSE) continue;
    const Surface sf = surface_at(s->bvh.tris + tri, u, v, br.dir);
    /* Transfer to the facet's plane. */
    const float dn = dot(br.dir, sf.ng);
    float3 dpx = br.dox + t * br.ddx, dpy = br.doy + t * br.ddy;
    dpx -= br.dir * (dot(dpx, sf.ng) / dn);
    dpy -= br.dir * (dot(dpy, sf.ng) / dn);
    float3 dirs[2], ws[2];
    const int nb = specular_branches(m, &sf, br.dir, dirs, ws);
    const float ci = fabs(sf.cos_in);
    const float eta = sf.cos_in > 0.0f ? 1.0f / m->ior : m->ior;
    const float ct = sqrt(fmax(0.0f, 1.0f - eta * eta * (1.0f - ci * ci)));
    for (int b = nb - 1; b >= 0; --b) {
      const float3 wb = br.w * ws[b];
      if (fmax(wb.x, fmax(wb.y, wb.z)) < prm->min_weight || sp == RG_AIM_STACK) continue;
      DiffBranch nbr;
      nbr.org = offset_origin(sf.p, sf.ng, dirs[b], prm->ray_epsilon);
      nbr.dir = dirs[b];
      nbr.w = wb;
      nbr.dox = dpx;
      nbr.doy = dpy;
      nbr.ddx = b == 0 ? reflect_diff(br.ddx, sf.ng) : refract_diff(br.ddx, sf.n, eta, ci, ct);
      nbr.ddy = b == 0 ? reflect_diff(br.ddy, sf.ng) : refract_diff(br.ddy, sf.n, eta, ci, ct);
      nbr.path = (br.path ^ (uint)(b + 1)) * 0x9e3779b1u;
      nbr.depth = br.depth + 1;
      nbr.imaged = br.depth == 0 && b == 0;
      stack[sp++] = nbr;
    }
  }
  return nreg;
}

/* The emission beyond the emitters' images along the chains of the camera ray through
 * (jx, jy) in `pixel`, at full weight. */
inline float3 chain_sample(const GatherScene* s, __constant const RgCamera* cam,
                           __constant const RgGatherParams* prm, uint pixel, float jx, float jy) {
  RgCameraSample cs;
  cs.pixel = (int)pixel;
  cs.jx = jx;
  cs.jy = jy;
  cs.weight = 1.0f;
  RayPre r = ray_pre(vload3(0, cam->eye), camera_dir(cam, cs));
  int tri;
  float u, v;
  const float t = bvh_closest(s->bvh, &r, 0.0f, INFINITY, &tri, &u, &v);
  if (t < 0.0f) return (float3)(0.0f);
  RgPrimaryHit h;
  h.triangle = (uint)s->prim_index[tri];
  h.b1 = u;
  h.b2 = v;
  h.t = t;
  float3 e;
  walk_texel(s, cam, prm, h, cs, 0, &e);
  return e;
}

/* One work-item per listed pixel: the emission its specular chains meet beyond what the
 * emitters' images count, from `spp` sub-pixel chains. Without regions (above: the
 * emitters' and, in pieces[id], those of the mirror and glass faces where they cover
 * little of the pixel) they are the host's jitter, shifted per pixel, and the estimate
 * is their mean; with them, half the pixel's samples are those and the rest sample the
 * regions, each sample weighted by the power heuristic. No gather point is written, so a chain
 * costs its rays only. out[2 id]: the estimate; out[2 id + 1]: its noise, half the difference of
 * the estimates from the samples of even and of odd index within each component (each
 * a run of one Kronecker sequence, with the same counts; host/render/render_error.h),
 * 0 for one sample. */
__kernel void chain_emission(__global const RgTriangle* tris, __global const RgBvhNode* nodes,
                             __global const int* prim_index, __global const int* scene_to_bvh,
                             __global const int* tri_material, __global const RgMaterial* materials,
                             __constant const RgCamera* cam, __constant const RgGatherParams* prm,
                             __global const uint* pixels, __global const RgChainPieces* pieces,
                             __global const float* jitter, const uint spp, const uint seed,
                             __global const RgLight* lights, const uint num_lights,
                             __global float4* out) {
  const uint id = get_global_id(0);
  if (id >= prm->num_samples) return;
  GATHER_SCENE_INIT
  const uint pixel = pixels[id];
  Rng rng = rng_make(seed, pixel, 0x65u);
  const float sx = rng_float(&rng), sy = rng_float(&rng);
  /* The faces' pieces, as regions to sample, and their centres as seeds beside the
   * pixel's quarters. */
  AimRegion piece[RG_CHAIN_PIECES];
  int npiece = 0;
  for (int k = 0; k < RG_CHAIN_PIECES; ++k) {
    const int n = pieces[id].n[k];
    if (n < 3) continue;
    AimRegion* r = &piece[npiece];
    r->f.n = n;
    for (int j = 0; j < n; ++j) r->f.v[j] = (float2)(pieces[id].x[k][j], pieces[id].y[k][j]);
    r->area = poly_area(&r->f);
    if (r->area < 0.0f) { /* counter-clockwise, as polygon_contains wants */
      for (int j = 0; j < n / 2; ++j) {
        const float2 t = r->f.v[j];
        r->f.v[j] = r->f.v[n - 1 - j];
        r->f.v[n - 1 - j] = t;
      }
      r->area = -r->area;
    }
    if (!(r->area > 1e-12f)) continue;
    r->emitter = -1;
    r->power = 0.0f;
    r->path = 0u;
    ++npiece;
  }
  AimRegion reg[RG_AIM_REGIONS + RG_CHAIN_PIECES];
  int nreg = 0;
  const uint nl = min(num_lights, (uint)RG_AIM_MAX_LIGHTS);
  if (nl > 0 && spp >= 8 && spp % 2 == 0) {
    for (int k = 0; k < 4 + npiece; ++k) {
      const float2 x0 =
          k < 4 ? (float2)(0.25f + 0.5f * (float)(k & 1), 0.25f + 0.5f * (float)(k >> 1))
                : polygon_centroid(&piece[k - 4].f);
      nreg = aim_chains(&s, cam, prm, lights, nl, (int)pixel, x0, reg, nreg);
    }
  }
  /* Each region again from a seed at its own centre c, so that its chain is linearised
   * where it is sampled. The new region must contain c: a linearisation is exact at its
   * seed, so then the chain from c, branching the same way, meets the emitter. Where
   * it does not (the seed's map does not hold out there: another facet of a curved
   * surface), the region is dropped. */
  for (int r = 0; r < nreg; ++r) {
    AimRegion again[RG_AIM_REGIONS];
    const float2 c = polygon_centroid(&reg[r].f);
    const int n = aim_chains(&s, cam, prm, lights, nl, (int)pixel, c, again, 0);
    bool found = false;
    for (int k = 0; k < n && !found; ++k)
      if (again[k].emitter == reg[r].emitter && again[k].path == reg[r].path &&
          polygon_contains(&again[k].f, c)) {
        reg[r] = again[k];
        found = true;
      }
    if (!found) reg[r].power = 0.0f;
  }
  /* Regions whose chains carry under 5% of the strongest one's weight are left to the
   * pixel's uniform samples (dropping any region leaves the estimate unbiased). */
  float strongest = 0.0f;
  for (int r = 0; r < nreg; ++r) strongest = fmax(strongest, reg[r].power);
  int kept = 0;
  for (int r = 0; r < nreg; ++r)
    if (reg[r].power > 0.0f && reg[r].power >= 0.05f * strongest) reg[kept++] = reg[r];
  nreg = kept;
  if (spp >= 8 && spp % 2 == 0)
    for (int k = 0; k < npiece; ++k) reg[nreg++] = piece[k];
  /* Counts per component: the whole pixel, then each region; all even, so that the
   * even and odd halves hold the same mixture. */
  const uint n_pixel = nreg ? (spp / 2u) & ~1u : spp;
  const uint n_region = nreg ? max(2u, ((spp - n_pixel) / (2u * (uint)nreg)) * 2u) : 0u;
  float3 sum = (float3)(0.0f), sum_odd = (float3)(0.0f);
  for (int c = -1; c < nreg; ++c) {
    const uint count = c < 0 ? n_pixel : n_region;
    for (uint k = 0; k < count; ++k) {
      float2 x;
      if (c < 0) {
        x = (float2)(jitter[2 * k] + sx, jitter[2 * k + 1] + sy);
        x -= floor(x);
      } else {
        float2 u =
            (float2)(sx + 0.7548776662466927f * (float)k, sy + 0.5698402909980532f * (float)k);
        x = polygon_point(&reg[c].f, reg[c].area, u - floor(u));
      }
      /* q: each component's count times its density at x (a sample is in its own
       * region whatever rounding says). */
      const float q_own = c < 0 ? (float)n_pixel : (float)n_region / reg[c].area;
      float q2 = (float)n_pixel * (float)n_pixel;
      for (int r = 0; r < nreg; ++r)
        if (r == c || polygon_contains(&reg[r].f, x)) {
          const float q = (float)n_region / reg[r].area;
          q2 += q * q;
        }
      const float3 e = chain_sample(&s, cam, prm, pixel, x.x, x.y) * (q_own / q2);
      sum += e;
      if (k & 1u) sum_odd += e;
    }
  }
  /* The halves' estimates are 2 (sum - sum_odd) and 2 sum_odd (for odd spp without
   * regions, the means of their unequal counts). */
  float3 noise = (float3)(0.0f);
  const uint n = nreg ? 2u : spp;
  if (n > 1u)
    noise =
        0.5f * (float)n * ((sum - sum_odd) / (float)((n + 1u) / 2u) - sum_odd / (float)(n / 2u));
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
