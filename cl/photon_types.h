/* Photon-stage structs shared by the host and the OpenCL kernels (see shared_types.h
 * for the conventions): photons, the per-light photon allotment, the specular
 * objects' bounding spheres the caustic photons aim at, and query points. */
#ifndef RASTERGI_PHOTON_TYPES_H
#define RASTERGI_PHOTON_TYPES_H

#include "shared_types.h"

/* The k-NN accepts photons within this fraction of the maximum search radius of the
 * query's tangent plane (cl/knn.h): the search ball flattened into a disc (Jensen's
 * "disc" region), so a parallel surface close behind a thin wall (a floor 1 cm under
 * another) cannot lend its photons. Curved diffuse surfaces stay inside the slab while
 * their radius of curvature is above ~5 search radii. The host cuts stacked surfaces
 * apart at the same distance (host/stages/photons/stacked_surfaces.h). */
#define RG_SLAB_FRACTION 0.1f

/* What the vertex before a stored photon's hit was. */
#define RG_PREV_LIGHT 0
#define RG_PREV_SPECULAR 1
#define RG_PREV_DIFFUSE 2

/* Stores per photon path at most this many times (the key below packs the bounce). */
#define RG_PHOTON_MAX_STORES 16

/* One stored photon. `dir` points back toward where it came from (unit); `normal` is
 * the surface's geometric normal on the side it arrived from. */
typedef struct RgPhoton {
  float pos[3];
  rg_u32 key; /* photon index * RG_PHOTON_MAX_STORES + store number: a total order */
  float power[3];
  rg_i32 prev; /* RG_PREV_* */
  float dir[3];
  rg_i32 axis; /* kd-tree split axis (0-2), or 3 for a leaf; set by the tree build */
  float normal[3];
  rg_i32 caustic_path; /* 1 if the path had no diffuse vertex before this store */
} RgPhoton;

/* Photons [first, first + count) of a pass leave light `triangle`, each with `power`. */
typedef struct RgPhotonLight {
  rg_i32 triangle; /* BVH order */
  rg_u32 first;
  rg_u32 count;
  float area;
  float power[4]; /* RGB power of one photon; w unused */
} RgPhotonLight;

/* A mirror or glass object's bounding sphere: caustic photons aim at these. */
typedef struct RgSphere {
  float centre[3];
  float radius;
} RgSphere;

typedef struct RgPhotonParams {
  rg_u32 seed;
  rg_u32 num_photons;
  rg_u32 capacity; /* photons the output buffer holds */
  rg_u32 max_depth;
  float ray_epsilon;
  rg_i32 num_lights;
  rg_i32 num_spheres; /* 0: the global pass; > 0: the caustic pass, aimed at them */
  rg_u32 pass;        /* decorrelates the two passes' sequences */
} RgPhotonParams;

/* The bounding boxes of a kd-tree node's photons (the node and both subtrees): of their
 * positions and of their normals, componentwise. Kept for the nodes of the top
 * RG_KD_BOUND_LEVELS levels (host/scene/kd_tree.h), numbered as a heap: the root 1,
 * node i's children 2i (its low side) and 2i + 1; index 0 and the nodes past the tree's
 * end are empty (lo > hi). w unused. */
#define RG_KD_BOUND_LEVELS 16
#define RG_KD_BOUNDED_NODES (1u << RG_KD_BOUND_LEVELS)
typedef struct RgKdBounds {
  float lo[4];
  float hi[4];
  float normal_lo[4];
  float normal_hi[4];
} RgKdBounds;

/* A point where a density estimate is wanted. */
typedef struct RgQuery {
  float pos[3];
  float pad0;
  float normal[3];
  float pad1;
} RgQuery;

typedef struct RgDensityParams {
  rg_u32 num_queries;
  rg_u32 num_photons;
  rg_u32 k;                /* neighbours, at most RG_KNN_MAX */
  rg_i32 cone;             /* 1: cone filter (caustics), 0: box */
  float max_radius;        /* search radius cap */
  float cone_k;            /* cone filter constant (Jensen's k >= 1) */
  rg_u32 range_count;      /* > k: widen to a radius expected to hold this many photons */
  rg_u32 num_surface_tris; /* 0: divide by pi r^2 (no surfaces given) */
  rg_u32 num_occluders;    /* 0: no visibility star (every photon in the ball is seen) */
  float ray_epsilon;       /* the star's rays run this far above the surface */
  float ici_gamma;         /* > 0: the radius chosen per query, up to range_count's (ICI) */
  rg_u32 pad0;
} RgDensityParams;

#define RG_KNN_MAX 128

/* A camera sample's first diffuse surface, reached directly or through mirror/glass:
 * where it is, which scene triangle (-1: none) at which barycentrics, and the weight
 * the specular chain carries to it. */
typedef struct RgSurfaceHit {
  float pos[3];
  rg_i32 triangle;
  float normal[3]; /* geometric, on the side the ray arrived from */
  float b1;
  float weight[3];
  float b2;
} RgSurfaceHit;

#ifndef __OPENCL_C_VERSION__
static_assert(sizeof(RgPhoton) == 64);
static_assert(sizeof(RgPhotonLight) == 32);
static_assert(sizeof(RgSphere) == 16);
static_assert(sizeof(RgPhotonParams) == 32);
static_assert(sizeof(RgQuery) == 32);
static_assert(sizeof(RgDensityParams) == 48);
static_assert(sizeof(RgKdBounds) == 64);
static_assert(sizeof(RgSurfaceHit) == 48);
#endif

#endif /* RASTERGI_PHOTON_TYPES_H */
