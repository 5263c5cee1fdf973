/* Reference path tracer: unbiased, brute force, the ground truth every stage is
 * measured against. Next-event estimation with power-heuristic MIS at diffuse
 * vertices, Fresnel choice and total internal reflection at glass, Russian roulette
 * after three bounces. Each sample's radiance is split into the estimator's four
 * terms (DESIGN.md) at the first diffuse vertex x seen from the camera, by what the
 * path's next vertex after x is: the light (direct), a mirror or glass surface
 * (caustic) or a diffuse surface (indirect); emission seen before x is "emitted".
 *
 * One work-item per pixel; each launch adds `samples` samples and writes their sums
 * (per term, the total, and the total's squares) for the host to accumulate in double. */
#include "bvh_traverse.h"
#include "rng.h"
#include "sampling.h"
#include "shared_types.h"
#include "surface.h"

#define RG_OUT_PER_PIXEL 6 /* 4 terms, total, total squared */

typedef struct {
  Bvh bvh;
  __global const int* tri_material; /* BVH order */
  /* BVH order: the light-sampling pdf per unit area, 0 for a triangle that is no light */
  __global const float* tri_light_pdf;
  __global const RgMaterial* materials;
  __global const RgLight* lights;
} SceneView;

/* The power heuristic for the sampler with pdf a against the one with pdf b, written
 * so that neither huge nor zero pdfs give NaN. */
inline float power_heuristic(float a, float b) {
  if (!(b > 0.0f)) return 1.0f;
  float r = a / b;
  return isinf(r) ? 1.0f : r * r / (r * r + 1.0f);
}

/* Direct light at a diffuse point from one light sample, MIS-weighted against the
 * cosine sampling that can also find it, unless `alone` (the path ends here, so the
 * cosine-sampled ray that would carry the rest of the weight is never traced).
 * Returns the radiance (without the path's throughput). */
inline float3 next_event(const SceneView* s, __constant const RgTraceParams* prm, float3 p,
                         float3 n, float3 albedo, bool alone, Rng* rng) {
  uint ul = rng_next(rng);
  float u1 = rng_float(rng), u2 = rng_float(rng);
  int li = pick_light(s->lights, prm->num_lights, ul);
  __global const RgLight* light = s->lights + li;
  __global const RgTriangle* lt = s->bvh.tris + light->triangle;
  float3 y = triangle_point(lt, u1, u2);
  float3 d = y - p;
  float dist2 = dot(d, d);
  float dist = sqrt(dist2);
  float3 wi = d / dist;
  float cos_x = dot(wi, n);
  float3 nl = triangle_normal(lt);
  float cos_l = -dot(wi, nl);
  if (!(cos_x > 0.0f) || !(cos_l > 0.0f)) return (float3)(0.0f);
  /* Both ends pushed off their surfaces toward each other: the segment then cannot
   * cross the light's own plane, however grazing (a shadow ray aimed at y itself
   * would hit the light, or its neighbour in the quad, at steep angles). */
  float3 org = offset_origin(p, n, wi, prm->ray_epsilon);
  float3 target = y + nl * ray_eps(prm->ray_epsilon, y);
  float3 seg = target - org;
  float seg_len = length(seg);
  if (!(seg_len > 0.0f)) return (float3)(0.0f);
  RayPre r = ray_pre(org, seg / seg_len);
  if (bvh_occluded(s->bvh, &r, 0.0f, seg_len * (1.0f - 1e-6f))) return (float3)(0.0f);
  float pdf_area = s->tri_light_pdf[light->triangle];
  float pdf_light = pdf_area * dist2 / cos_l;
  float pdf_bsdf = cos_x / RG_PI;
  float w = alone ? 1.0f : power_heuristic(pdf_light, pdf_bsdf);
  float3 le = mat_emission(s->materials + s->tri_material[light->triangle]);
  return albedo / RG_PI * le * (cos_x * w / pdf_light);
}

__kernel void pathtrace(__global const RgTriangle* tris, __global const RgBvhNode* nodes,
                        __global const int* tri_material, __global const float* tri_light_pdf,
                        __global const RgMaterial* materials, __global const RgLight* lights,
                        __constant const RgCamera* cam, __constant const RgTraceParams* prm,
                        __global float4* out) {
  const int pixel = get_global_id(0);
  if (pixel >= cam->width * cam->height) return;
  SceneView s;
  s.bvh.nodes = nodes;
  s.bvh.tris = tris;
  s.tri_material = tri_material;
  s.tri_light_pdf = tri_light_pdf;
  s.materials = materials;
  s.lights = lights;
  const int px = pixel % cam->width, py = pixel / cam->width;
  const float3 eye = vload3(0, cam->eye), fwd = vload3(0, cam->forward);
  const float3 right = vload3(0, cam->right), up = vload3(0, cam->up);

  float3 acc[RG_NUM_TERMS];
  for (int k = 0; k < RG_NUM_TERMS; ++k) acc[k] = (float3)(0.0f);
  float3 acc_total = (float3)(0.0f), acc_sq = (float3)(0.0f);

  for (uint si = 0; si < prm->samples; ++si) {
    Rng rng = rng_make(prm->seed, (uint)pixel, prm->first_sample + si);
    float3 sample[RG_NUM_TERMS];
    for (int k = 0; k < RG_NUM_TERMS; ++k) sample[k] = (float3)(0.0f);
    float3 total = (float3)(0.0f);

    float fu = ((float)px + rng_float(&rng)) / (float)cam->width;
    float fv = ((float)py + rng_float(&rng)) / (float)cam->height;
    float3 org = eye;
    float3 dir = normalize(fwd + (2.0f * fu - 1.0f) * right + (1.0f - 2.0f * fv) * up);
    float3 beta = (float3)(1.0f);
    /* stage 0: before x; 1: at x, the next hit decides the term; 2: decided. */
    int stage = 0;
    int emit_term = RG_TERM_EMITTED, later_term = RG_TERM_INDIRECT;
    bool prev_diffuse = false;
    float prev_pdf_bsdf = 0.0f;
    float3 prev_p = org; /* the last diffuse vertex, for the MIS light pdf */

    for (uint depth = 0; depth < prm->max_depth; ++depth) {
      RayPre r = ray_pre(org, dir);
      int tri;
      float bu, bv;
      float t = bvh_closest(s.bvh, &r, 0.0f, INFINITY, &tri, &bu, &bv);
      if (t < 0.0f) break;
      const Surface sf = surface_at(tris + tri, bu, bv, dir);
      const float3 p = sf.p, n = sf.n;
      const float cos_in = sf.cos_in;
      __global const RgMaterial* m = materials + tri_material[tri];

      float3 le = mat_emission(m);
      if (cos_in > 0.0f && (le.x > 0.0f || le.y > 0.0f || le.z > 0.0f)) {
        float w = 1.0f;
        if (prev_diffuse) {
          /* The distance from the vertex itself, as next_event measures it, not from
           * the offset ray origin: the two weights must sum to one. */
          float3 d = p - prev_p;
          float pdf_light = tri_light_pdf[tri] * dot(d, d) / cos_in;
          w = power_heuristic(prev_pdf_bsdf, pdf_light);
        }
        float3 c = beta * le * w;
        sample[emit_term] += c;
        total += c;
      }
      if (stage == 1) {
        later_term = m->type == RG_MAT_DIFFUSE ? RG_TERM_INDIRECT : RG_TERM_CAUSTIC;
        emit_term = later_term;
        stage = 2;
      }

      if (m->type == RG_MAT_DIFFUSE) {
        int nee_term = later_term;
        if (stage == 0) {
          stage = 1;
          nee_term = RG_TERM_DIRECT;
          emit_term = RG_TERM_DIRECT;
        }
        float3 albedo = mat_color(m);
        if (prm->num_lights > 0) {
          const bool last = depth + 1 >= prm->max_depth;
          float3 c = beta * next_event(&s, prm, p, n, albedo, last, &rng);
          sample[nee_term] += c;
          total += c;
        }
        dir = cosine_hemisphere(n, rng_float(&rng), rng_float(&rng));
        prev_pdf_bsdf = fmax(dot(dir, n), 0.0f) / RG_PI;
        prev_diffuse = true;
        prev_p = p;
        beta *= albedo;
        if (prev_pdf_bsdf <= 0.0f) break;
      } else {
        float3 w;
        dir = scatter_specular(m, &sf, dir, &rng, &w);
        beta *= w;
        prev_diffuse = false;
      }
      org = offset_origin(p, sf.ng, dir, prm->ray_epsilon);

      if (depth >= 3) {
        float q = fmin(fmax(beta.x, fmax(beta.y, beta.z)), 0.95f);
        if (rng_float(&rng) >= q) break;
        beta /= q;
      }
    }
    for (int k = 0; k < RG_NUM_TERMS; ++k) acc[k] += sample[k];
    acc_total += total;
    acc_sq += total * total;
  }
  __global float4* o = out + (size_t)pixel * RG_OUT_PER_PIXEL;
  for (int k = 0; k < RG_NUM_TERMS; ++k) o[k] = (float4)(acc[k], 0.0f);
  o[4] = (float4)(acc_total, 0.0f);
  o[5] = (float4)(acc_sq, 0.0f);
}
