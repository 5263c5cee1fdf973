/* For each camera sample, the first diffuse surface it reaches, following mirror
 * reflections and glass (a Fresnel-weighted random choice, total internal reflection)
 * up to max_depth. `rastergi photons` shades these points from the photon maps alone. */
#include "bvh_traverse.h"
#include "photon_types.h"
#include "rng.h"
#include "sampling.h"
#include "surface.h"

__kernel void first_diffuse(__global const RgTriangle* tris, __global const RgBvhNode* nodes,
                            __global const int* prim_index, __global const int* tri_material,
                            __global const RgMaterial* materials, __constant const RgCamera* cam,
                            __constant const RgTraceParams* prm, __global RgSurfaceHit* out) {
  const uint id = get_global_id(0);
  const uint pixels = (uint)(cam->width * cam->height);
  if (id >= pixels * prm->samples) return;
  const uint pixel = id / prm->samples, s = id % prm->samples;
  Bvh bvh;
  bvh.nodes = nodes;
  bvh.tris = tris;
  Rng rng = rng_make(prm->seed, pixel, prm->first_sample + s);
  const int px = (int)(pixel % (uint)cam->width), py = (int)(pixel / (uint)cam->width);
  float fu = ((float)px + rng_float(&rng)) / (float)cam->width;
  float fv = ((float)py + rng_float(&rng)) / (float)cam->height;
  float3 org = vload3(0, cam->eye);
  float3 dir = normalize(vload3(0, cam->forward) + (2.0f * fu - 1.0f) * vload3(0, cam->right) +
                         (1.0f - 2.0f * fv) * vload3(0, cam->up));
  float3 w = (float3)(1.0f);
  RgSurfaceHit h;
  h.triangle = -1;
  for (uint depth = 0; depth < prm->max_depth; ++depth) {
    RayPre r = ray_pre(org, dir);
    int tri;
    float bu, bv;
    float t = bvh_closest(bvh, &r, 0.0f, INFINITY, &tri, &bu, &bv);
    if (t < 0.0f) break;
    const Surface sf = surface_at(tris + tri, bu, bv, dir);
    __global const RgMaterial* m = materials + tri_material[tri];
    if (m->type == RG_MAT_DIFFUSE) {
      vstore3(sf.p, 0, h.pos);
      vstore3(sf.n, 0, h.normal);
      h.triangle = prim_index[tri];
      h.b1 = bu;
      h.b2 = bv;
      break;
    }
    float3 f;
    dir = scatter_specular(m, &sf, dir, &rng, &f);
    w *= f;
    org = offset_origin(sf.p, sf.ng, dir, prm->ray_epsilon);
  }
  vstore3(w, 0, h.weight);
  out[id] = h;
}
