/* Visibility and weight of the samples of the emitters' images
 * (host/stages/primary/emitter_images.h). The host has found, by exact polygon
 * clipping, which part of each pixel an emitter covers, directly or through one planar
 * reflection; each sample here says whether its camera ray really gets there: not
 * hidden before the reflector, nor between reflector and emitter, nor before the
 * emitter. A tie (a surface in the reflector's or the emitter's plane, as a light laid on
 * a ceiling) goes to the reflector or emitter: an occluder must be a ray epsilon in front
 * of it. A second copy of the same triangle is left out on the host. */
#include "bvh_traverse.h"
#include "sampling.h"
#include "shared_types.h"
#include "surface.h"

/* Distance along unit `dir` from org to triangle T's plane, and T's front normal. */
inline float plane_distance(__global const RgTriangle* T, float3 org, float3 dir, float3* ng) {
  const float3 v0 = vload3(0, T->v0);
  *ng = normalize(cross(vload3(0, T->v1) - v0, vload3(0, T->v2) - v0));
  return dot(v0 - org, *ng) / dot(dir, *ng);
}

/* out[i].xyz: the sample's weight times the radiance its ray brings back from the
 * emitter (0 when anything hides it). */
__kernel void emitter_images(__global const RgTriangle* tris, __global const RgBvhNode* nodes,
                             __global const int* tri_material, __global const RgMaterial* materials,
                             __constant const RgCamera* cam, const float ray_epsilon,
                             __global const RgEmitterSample* samples, const uint n,
                             __global float4* out) {
  const uint id = get_global_id(0);
  if (id >= n) return;
  const RgEmitterSample s = samples[id];
  out[id] = (float4)(0.0f);
  Bvh bvh;
  bvh.nodes = nodes;
  bvh.tris = tris;
  float3 org = vload3(0, cam->eye);
  float3 dir = normalize(vload3(0, cam->forward) +
                         (2.0f * s.x / (float)cam->width - 1.0f) * vload3(0, cam->right) +
                         (1.0f - 2.0f * s.y / (float)cam->height) * vload3(0, cam->up));
  float3 w = (float3)(s.weight);
  if (s.reflector >= 0) {
    __global const RgTriangle* M = tris + s.reflector;
    Surface sf;
    const float t = plane_distance(M, org, dir, &sf.ng);
    if (!(t > 0.0f && t < INFINITY)) return;
    sf.p = org + t * dir;
    sf.cos_in = -dot(dir, sf.ng);
    sf.n = sf.cos_in > 0.0f ? sf.ng : -sf.ng;
    RayPre r = ray_pre(org, dir);
    if (bvh_occluded(bvh, &r, 0.0f, t - ray_eps(ray_epsilon, sf.p))) return;
    /* The reflected branch, with the weight the gather points' chains give it. */
    float3 dirs[2], ws[2];
    specular_branches(materials + tri_material[s.reflector], &sf, dir, dirs, ws);
    org = offset_origin(sf.p, sf.ng, dirs[0], ray_epsilon);
    dir = dirs[0];
    w *= ws[0];
  }
  __global const RgTriangle* E = tris + s.emitter;
  float3 ng;
  const float t = plane_distance(E, org, dir, &ng);
  if (!(t > 0.0f && t < INFINITY) || dot(dir, ng) >= 0.0f) return; /* one-sided */
  const float3 p = org + t * dir;
  RayPre r = ray_pre(org, dir);
  if (bvh_occluded(bvh, &r, 0.0f, t - ray_eps(ray_epsilon, p))) return;
  out[id] = (float4)(w * mat_emission(materials + tri_material[s.emitter]), 0.0f);
}
