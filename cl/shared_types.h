/* Structs shared by the host (C++) and the OpenCL C kernels. Both sides include this
 * one file so the layouts cannot drift: scalars and 4-wide arrays only (no float3 in
 * buffers), padding spelled out, sizes asserted on the host and reported by a probe
 * kernel on the device (tests/cl_context_test.cpp); the shaders declare the ones they
 * read once, in vk/shaders/shared_types.glsl (tests/vk_device_test.cpp). */
#ifndef RASTERGI_SHARED_TYPES_H
#define RASTERGI_SHARED_TYPES_H

#ifdef __OPENCL_C_VERSION__
typedef uint rg_u32;
typedef int rg_i32;
#else
#include <cstdint>
typedef std::uint32_t rg_u32;
typedef std::int32_t rg_i32;
#endif

/* Material models: only what the scenes need. */
#define RG_MAT_DIFFUSE 0
#define RG_MAT_MIRROR 1
#define RG_MAT_GLASS 2

/* Estimator terms (DESIGN.md), in the order images are stored. */
#define RG_TERM_EMITTED 0
#define RG_TERM_DIRECT 1
#define RG_TERM_CAUSTIC 2
#define RG_TERM_INDIRECT 3
#define RG_NUM_TERMS 4

/* A triangle's three vertices; w holds nothing (kept for 16-byte loads). The front
 * face is the counter-clockwise one: n = (v1 - v0) x (v2 - v0). */
/* On the devices (host/scene/scene_arrays.h, vk/scene_geometry.h) the w components are
 * 1 on emitters, which win depth ties (cl/bvh_traverse.h, vk/shaders/gbuffer.vert), and
 * 0 elsewhere. */
typedef struct RgTriangle {
  float v0[4];
  float v1[4];
  float v2[4];
} RgTriangle;

/* color: Lambertian albedo, mirror reflectance (Ks) or glass transmittance (Tf).
 * emission: radiance leaving the front face (one-sided). */
typedef struct RgMaterial {
  float color[3];
  rg_i32 type;
  float emission[3];
  float ior;
} RgMaterial;

/* A flattened BVH node. Interior (count == 0): the first child is the next node,
 * the second is at `offset`. Leaf (count > 0): triangles [offset, offset+count) of
 * the BVH's triangle order. */
typedef struct RgBvhNode {
  float bmin[3];
  rg_i32 offset;
  float bmax[3];
  rg_i32 count;
} RgBvhNode;

/* An emissive triangle, sampled in proportion to its power. A uniform 32-bit u picks
 * the first light with u <= threshold, so light i is chosen with probability exactly
 * (threshold_i - threshold_{i-1}) / 2^32 (threshold_{-1} = -1), the value the kernels
 * use as its pdf: sampling and MIS can never disagree through rounding. */
typedef struct RgLight {
  rg_i32 triangle;
  float area;
  float power; /* area * pi * mean(emission) */
  rg_u32 threshold;
} RgLight;

/* Pinhole camera: ray through pixel (px, py) is normalize(forward + (2u-1)*right +
 * (1-2v)*up) with u, v in [0,1] across the image; right/up already scaled by tan(fov/2). */
typedef struct RgCamera {
  float eye[4];
  float forward[4];
  float right[4];
  float up[4];
  rg_i32 width;
  rg_i32 height;
  rg_i32 pad0;
  rg_i32 pad1;
} RgCamera;

/* Settings of one path-tracing launch. */
typedef struct RgTraceParams {
  rg_u32 seed;
  rg_u32 first_sample; /* index of this launch's first sample per pixel */
  rg_u32 samples;      /* samples per pixel in this launch */
  rg_u32 max_depth;    /* hard cap on bounces; Russian roulette ends paths first */
  float ray_epsilon;   /* scene-scaled offset for secondary ray origins */
  rg_i32 num_lights;
  rg_i32 pad0;
  rg_i32 pad1;
} RgTraceParams;

/* A ray for the BVH query kernel used by tests and benchmarks. */
typedef struct RgRay {
  float org[4]; /* w: tmin */
  float dir[4]; /* w: tmax */
} RgRay;

typedef struct RgHit {
  float t;         /* distance along dir, or -1 for a miss */
  rg_i32 triangle; /* index in the scene's triangle order, or -1 */
  float u, v;      /* barycentrics of v1 and v2 */
} RgHit;

/* A gather point: a diffuse surface point a pixel sees, directly or through mirrors and
 * glass; the one interface every term of the render works on (DESIGN.md). `weight` is
 * the specular chain's throughput times the pixel sample's share (1 / samples per
 * pixel). The Vulkan shaders declare the same layout in std430 (vk/shaders/). */
typedef struct RgGatherPoint {
  float pos[3];
  rg_i32 pixel;    /* y * width + x */
  float normal[3]; /* geometric, facing the side the pixel sees */
  rg_i32 triangle; /* scene triangle index */
  float weight[3];
  float b1; /* barycentrics of v1 and v2 on `triangle` */
  float albedo[3];
  float b2;
} RgGatherPoint;

/* One point sample of the area lights for the direct term: it adds
 * power * max(0, dot(normal, w)) * max(0, dot(n_x, -w)) / d^2 to the irradiance at a
 * visible point x, where d = |x - pos| and w = (x - pos) / d. `power` is the
 * emitted radiance divided by the sample's area pdf and by the number of samples, so
 * the sum over samples is an unbiased estimate of the direct irradiance. */
typedef struct RgLightSample {
  float pos[4];
  float normal[4]; /* the light's front face */
  float power[4];
} RgLightSample;

/* An irradiance lattice index meaning "none" (a triangle's back face without one;
 * host/stages/photons/irradiance_lattice.h), as the final gather's shader reads it. */
#define RG_NO_LATTICE 0xffffffffu

/* A G-buffer texel: the first surface a camera sample sees (written by the Vulkan
 * G-buffer pass, read by the gather-point kernel). */
#define RG_NO_TRIANGLE 0xffffffffu
typedef struct RgPrimaryHit {
  rg_u32 triangle; /* scene triangle index, or RG_NO_TRIANGLE */
  float b1, b2;    /* barycentrics of v1 and v2 */
  float t;         /* -1 for a miss; else the G-buffer's depth along the view axis, or a
                      traced sample's distance along its ray (no stage reads it) */
} RgPrimaryHit;

/* Where a camera sample is: its pixel, its sub-pixel position and its share of the
 * pixel (1 / the pixel's sample count). One per G-buffer texel and per extra
 * anti-aliasing sample. */
typedef struct RgCameraSample {
  rg_i32 pixel; /* y * width + x */
  float jx, jy; /* in [0, 1) */
  float weight;
} RgCameraSample;

/* Settings of the gather-point kernels (cl/gather_points.cl). */
typedef struct RgGatherParams {
  rg_u32 width, height;
  rg_u32 num_samples; /* camera samples (texels) in this launch */
  rg_u32 max_depth;   /* specular bounces along a chain */
  float min_weight;   /* a branch whose largest weight component falls below this is cut */
  float ray_epsilon;
  rg_u32 pad0, pad1;
} RgGatherParams;

/* One visibility sample of an emitter's image (host/stages/primary/emitter_images.h):
 * a point of the image plane, in pixels from the top-left corner, whose camera ray
 * should reach triangle `emitter` directly (reflector < 0) or after one reflection off
 * the planar mirror or glass triangle `reflector` (both in BVH order). `weight` is its
 * share of the pixel: the piece of the pixel it stands for, over its sample count. */
typedef struct RgEmitterSample {
  float x, y;
  rg_i32 emitter, reflector;
  float weight;
  rg_u32 pixel; /* y * width + x, for the host's sum */
  rg_u32 pad0, pad1;
} RgEmitterSample;

/* The mirror and glass faces a pixel's camera rays can meet first, for the chain
 * emission to sample (host/stages/primary/gather_points.h): up to RG_CHAIN_PIECES
 * convex pieces of the faces' images within the pixel, in the pixel's own [0,1]^2 (x
 * right, y down), n[i] corners each (0: no piece). Listed only where the faces cover
 * under a quarter of the pixel, which its uniform samples would often miss. */
#define RG_CHAIN_PIECES 4
#define RG_PIECE_CORNERS 8
typedef struct RgChainPieces {
  float x[RG_CHAIN_PIECES][RG_PIECE_CORNERS];
  float y[RG_CHAIN_PIECES][RG_PIECE_CORNERS];
  rg_i32 n[RG_CHAIN_PIECES];
} RgChainPieces;

#ifndef __OPENCL_C_VERSION__
static_assert(sizeof(RgChainPieces) == 272);
static_assert(sizeof(RgPrimaryHit) == 16);
static_assert(sizeof(RgCameraSample) == 16);
static_assert(sizeof(RgGatherParams) == 32);
static_assert(sizeof(RgGatherPoint) == 64);
static_assert(sizeof(RgLightSample) == 48);
static_assert(sizeof(RgTriangle) == 48);
static_assert(sizeof(RgMaterial) == 32);
static_assert(sizeof(RgBvhNode) == 32);
static_assert(sizeof(RgLight) == 16);
static_assert(sizeof(RgCamera) == 80);
static_assert(sizeof(RgTraceParams) == 32);
static_assert(sizeof(RgRay) == 32);
static_assert(sizeof(RgHit) == 16);
static_assert(sizeof(RgEmitterSample) == 32);
#endif

#endif /* RASTERGI_SHARED_TYPES_H */
