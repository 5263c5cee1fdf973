/* The part of a density estimate's search disc that its query point sees along the
 * surface: a star polygon from RG_STAR_RAYS rays cast in the query's tangent plane, just
 * above it, each stopped by the first triangle that does not continue the surface.
 * Photons outside the star and the surface area outside it are left out of the
 * estimate alike, so it stays a consistent density on the visible part. Without it, a
 * floor or ceiling running past a 1 mm wall lends the lit side's photons to the dark
 * side (the normal and slab tests of cl/knn.h pass them: same plane, same facing).
 * This fixes the estimates; a lattice sub-triangle that itself spans such a wall (one
 * floor triangle under both rooms) still interpolates across it. */
#ifndef RASTERGI_VISIBILITY_STAR_H
#define RASTERGI_VISIBILITY_STAR_H

#include "bvh_traverse.h"
#include "disc_area.h"
#include "shared_types.h"
#include "triangle.h"

#define RG_STAR_RAYS 8 /* star_contains finds the octant by comparisons */
#define RG_STAR_PI 3.14159265358979323846f
#define RG_STAR_COS_HALF 0.92387953f /* cos and sin of half a sector, pi / RG_STAR_RAYS */
#define RG_STAR_SIN_HALF 0.38268343f
/* Hits on triangles facing within this of the query normal continue its surface (a
 * concave curve, a shallow ramp) and do not stop a ray: the same test as the photons'. */
#define RG_STAR_CONTINUE_COS 0.9f
/* |cos| between a ray and a triangle's normal below which the ray runs along it. */
#define RG_STAR_GRAZING 1e-3f
/* Continuations skipped per ray before the rest of it is taken as clear. */
#define RG_STAR_MAX_SKIPS 4

typedef struct {
  float3 u, w;            /* tangent frame: (u, w, n) right-handed */
  float2 h[RG_STAR_RAYS]; /* the star's vertices in (u, w), counter-clockwise */
  float far;              /* a clear ray's length: R / cos(pi / M) */
  int blocked;            /* bit i: ray i was stopped; 0: the star is the whole disc */
} Star;

/* True when a triangle crosses the plane the rays run in (height eps over the query's
 * tangent plane) within distance R of o: only such a triangle can stop a ray. False
 * past RG_STAR_MAX_LOOKS triangles looked at: like the area's cap (cl/surface_area.h),
 * a ball over that many triangles lies on a finely tessellated surface, smooth at its
 * scale, where the walk (thousands of triangles) and the rays that graze it would cost
 * the 1M-triangle lattice 7x (24 s -> 170 s); there the star is the whole disc. */
#define RG_STAR_MAX_LOOKS 64
inline bool star_needs_rays(Bvh bvh, float3 o, float3 n, float R) {
  int stack[RG_BVH_STACK];
  int sp = 0, looked = 0;
  stack[sp++] = 0;
  const float R2 = R * R;
  while (sp > 0) {
    const int node = stack[--sp];
    __global const RgBvhNode* nd = bvh.nodes + node;
    float3 dd = o - clamp(o, vload3(0, nd->bmin), vload3(0, nd->bmax));
    if (dot(dd, dd) > R2) continue;
    if (nd->count > 0) {
      for (int i = 0; i < nd->count; ++i) {
        if (++looked > RG_STAR_MAX_LOOKS) return false;
        __global const RgTriangle* t = bvh.tris + nd->offset + i;
        float3 v0 = vload3(0, t->v0), v1 = vload3(0, t->v1), v2 = vload3(0, t->v2);
        float h0 = dot(v0 - o, n), h1 = dot(v1 - o, n), h2 = dot(v2 - o, n);
        if (fmin(h0, fmin(h1, h2)) > 0.0f || fmax(h0, fmax(h1, h2)) < 0.0f) continue;
        float3 lo = fmin(v0, fmin(v1, v2)), hi = fmax(v0, fmax(v1, v2));
        float3 td = o - clamp(o, lo, hi);
        if (dot(td, td) <= R2) return true;
      }
    } else if (sp + 2 <= RG_BVH_STACK) {
      stack[sp++] = nd->offset;
      stack[sp++] = node + 1;
    }
  }
  return false;
}

/* Vertex i of the clear polygon, before any ray was stopped. */
inline float2 star_open_vertex(const Star* s, int i) {
  float th = 2.0f * RG_STAR_PI * (float)i / (float)RG_STAR_RAYS;
  return (float2)(s->far * cos(th), s->far * sin(th));
}

/* The star that sees the whole disc of radius R around q (normal n): every ray clear,
 * ending at R / cos(pi / M) so that the polygon holds the disc. The rays are cast that
 * far too: then a straight wall anywhere in the disc (at distance d < R) stops the ray
 * nearest its normal, within pi / M of it, at d / cos(pi / M) < R / cos(pi / M); and
 * the polygon's edge from that stop to a neighbour that ran clear joins two points seen
 * from q, so it stays on q's side of the wall. */
inline Star star_open(float3 n, float R) {
  Star s;
  float3 a = fabs(n.x) > 0.9f ? (float3)(0.0f, 1.0f, 0.0f) : (float3)(1.0f, 0.0f, 0.0f);
  float3 u0 = normalize(cross(a, n)), w0 = cross(n, u0);
  /* Turned half a sector off the axes: on an axis-aligned model no ray then runs along
   * an edge line, in the plane of the surface meeting the query's there, where which
   * of the faces sharing the edge it meets is a matter of rounding. */
  s.u = RG_STAR_COS_HALF * u0 + RG_STAR_SIN_HALF * w0;
  s.w = cross(n, s.u);
  s.blocked = 0;
  s.far = R / RG_STAR_COS_HALF;
  for (int i = 0; i < RG_STAR_RAYS; ++i) s.h[i] = star_open_vertex(&s, i);
  return s;
}

/* The star of radius R around q on the surface with normal n: rays from eps above q.
 * A ray starting on a wall through q itself may or may not meet it at t = 0; the
 * irradiance lattice keeps its samples off their triangles' edges for that reason
 * (LatticeSettings::inset), so that a wall the surface ends at lies ahead of them. */
inline Star star_build(Bvh occ, float3 q, float3 n, float R, float eps) {
  Star s = star_open(n, R);
  const float3 o = q + eps * n;
  if (!star_needs_rays(occ, o, n, s.far)) return s;
  for (int i = 0; i < RG_STAR_RAYS; ++i) {
    const float2 h = s.h[i];
    const float far = length(h);
    float3 dir = (h.x * s.u + h.y * s.w) / far;
    RayPre r = ray_pre(o, dir);
    float tmin = 0.0f;
    for (int k = 0; k < RG_STAR_MAX_SKIPS; ++k) {
      int tri = -1;
      float bu, bv;
      float t = bvh_closest(occ, &r, tmin, far, &tri, &bu, &bv);
      if (t < 0.0f) break;
      __global const RgTriangle* tr = occ.tris + tri;
      float3 v0 = vload3(0, tr->v0);
      float3 ng = cross(vload3(0, tr->v1) - v0, vload3(0, tr->v2) - v0);
      if (dot(ng, dir) > 0.0f) ng = -ng; /* the side the ray meets */
      float len = length(ng);
      /* A ray sliding along a wall (in its plane) does not cross it: not a stop. */
      if (!(len > 0.0f) || dot(ng, n) >= RG_STAR_CONTINUE_COS * len ||
          -dot(ng, dir) < RG_STAR_GRAZING * len) {
        tmin = t;
        continue;
      }
      s.h[i] = h * (t / far);
      s.blocked |= 1 << i;
      break;
    }
  }
  return s;
}

/* The box holding every point a search may accept: the star, thickened by the slab
 * along n. A kd-tree search skips the subtrees and nodes beyond it, so a query beside a
 * wall does not walk the photons behind it one by one. For an axis-aligned normal the
 * open star's box touches the search disc, so it grows by a few float roundings of its
 * size and position: a photon a rounding inside the radius is never pruned. */
inline void star_box(const Star* s, float3 q, float3 n, float slab, float3* lo, float3* hi) {
  float3 a = q, b = q;
  for (int i = 0; i < RG_STAR_RAYS; ++i) {
    float3 p = q + s->h[i].x * s->u + s->h[i].y * s->w;
    a = fmin(a, p);
    b = fmax(b, p);
  }
  const float3 e = b - a, m = fabs(q);
  const float pad = 1e-5f * (fmax(fmax(e.x, e.y), e.z) + fmax(fmax(m.x, m.y), m.z));
  const float3 t = slab * fabs(n) + pad;
  *lo = a - t;
  *hi = b + t;
}

inline float star_cross(float2 a, float2 b) {
  return a.x * b.y - a.y * b.x;
}

/* Sector i's two vertices: where its rays stopped, or their ends. */
inline void star_sector(const Star* s, int i, float2* a, float2* b) {
  *a = s->h[i];
  *b = s->h[(i + 1) % RG_STAR_RAYS];
}

/* Whether the photon at offset d from the query lies in the star (seen from above). */
inline bool star_contains(const Star* s, float3 d) {
  if (!s->blocked) return true;
  float2 p = (float2)(dot(d, s->u), dot(d, s->w));
  /* The octant holding p, by comparisons (this runs per photon). */
  int i;
  if (p.y >= 0.0f)
    i = p.x > 0.0f ? (p.y < p.x ? 0 : 1) : (p.y > -p.x ? 2 : 3);
  else
    i = p.x < 0.0f ? (-p.y < -p.x ? 4 : 5) : (-p.y > p.x ? 6 : 7);
  float2 a, b;
  star_sector(s, i, &a, &b);
  /* Strictly inside: a sector whose both rays stopped at 0 holds nothing. */
  return star_cross(b - a, p - a) > 0.0f;
}

/* Area of the star intersected with the disc of radius r about the query. */
inline float star_disc_area(const Star* s, float r) {
  float area = 0.0f;
  for (int i = 0; i < RG_STAR_RAYS; ++i) {
    float2 a, b;
    star_sector(s, i, &a, &b);
    area += rg_disc_wedge_area(a.x, a.y, b.x, b.y, r);
  }
  return fmax(area, 0.0f);
}

/* Keeps the part of the convex polygon (n vertices, counter-clockwise) left of the
 * directed line a->b; returns the new count (at most n + 1). */
inline int star_clip(float2* in, int n, float2 a, float2 b, float2* out) {
  int m = 0;
  float2 e = b - a;
  for (int i = 0; i < n; ++i) {
    float2 p = in[i], q = in[(i + 1) % n];
    float sp = star_cross(e, p - a), sq = star_cross(e, q - a);
    if (sp >= 0.0f) out[m++] = p;
    if ((sp >= 0.0f) != (sq >= 0.0f)) out[m++] = p + (sp / (sp - sq)) * (q - p);
  }
  return m;
}

/* Area of disc(0, rho) intersected with the triangle (t0, t1, t2) (counter-clockwise)
 * and the star, in the coordinates (u2, w2) of the triangle's plane (unit normal ng, at
 * signed distance d below the query along it), whose origin is the query's projection;
 * `full` is the area without the star. What lies outside the star is cut from it sector
 * by sector: in a sector with a stopped ray, the quad between the sector's edge (a, b)
 * and the clear polygon's (A, B). The quad is carried into the triangle's plane along
 * the query normal n, as star_contains sees the photons (it faces within ~25 degrees of
 * the query's, so the map keeps the order). Most triangles lie wholly on the query's
 * side of every such edge and cost one test. */
inline float star_triangle_disc_area(const Star* s, float3 n, float3 ng, float d, float3 u2,
                                     float3 w2, float2 t0, float2 t1, float2 t2, float rho,
                                     float full) {
  const float nn = dot(n, ng);
  float area = full;
  for (int i = 0; i < RG_STAR_RAYS; ++i) {
    const int j = (i + 1) % RG_STAR_RAYS;
    if (!(s->blocked & ((1 << i) | (1 << j)))) continue;
    float2 sa, sb;
    star_sector(s, i, &sa, &sb);
    float2 q4[4] = {sa, star_open_vertex(s, i), star_open_vertex(s, j), sb};
    for (int k = 0; k < 4; ++k) {
      float3 p = q4[k].x * s->u + q4[k].y * s->w;
      p -= ((d + dot(p, ng)) / nn) * n; /* down n onto the triangle's plane */
      q4[k] = (float2)(dot(p, u2), dot(p, w2));
    }
    float2 a = q4[0], e = q4[3] - q4[0];
    if (dot(e, e) > 0.0f && star_cross(e, t0 - a) >= 0.0f && star_cross(e, t1 - a) >= 0.0f &&
        star_cross(e, t2 - a) >= 0.0f)
      continue; /* the triangle lies on the query's side of the sector's edge */
    float2 p0[8], p1[8];
    p0[0] = t0, p0[1] = t1, p0[2] = t2;
    int n = 3;
    for (int k = 0; k < 4 && n > 0; ++k) {
      n = star_clip(p0, n, q4[k], q4[(k + 1) % 4], p1);
      for (int m = 0; m < n; ++m) p0[m] = p1[m];
    }
    for (int m = 0; m < n; ++m) {
      float2 p = p0[m], q = p0[(m + 1) % n];
      area -= rg_disc_wedge_area(p.x, p.y, q.x, q.y, rho);
    }
  }
  return fmax(area, 0.0f);
}

#endif
