#version 450
// Final gather, resolve: for every gather point x and direction w with n_x.w > 0, the
// nearest surface beyond x along w among the triangles rasterized into x's texel, and
// its radiance albedo/pi * E (the irradiance lattice) times the weight (4 pi / D) cos.
// One invocation per point, so it updates its own elements without atomics.
//
// Candidates: the triangles rasterized into x's texel and, where those give no exact
// hit (within a texel of a concave edge the texel centre's line can pass outside the
// corner; at a silhouette it can miss the surface the ray meets), those of the three
// texels next to it (the 2x2 block of texel centres around x). See consider().
//
// Modes (push constant `mode`):
//   0 lists: for each direction of the batch, walk x's texel list, keep the nearest
//     candidate, add its radiance (skipped whole when the node buffer overflowed);
//   1 peel merge: fold one peeled layer's triangle at x's texel into x's nearest-so-far
//     state for the direction;
//   2 peel shade: add the radiance of the state's triangle, reset the state.
// Both methods add a direction's contribution to irradiance[i] one direction after the
// other, so their sums are rounded alike and the batching changes nothing. They also add
// it to x's noise sum with the sign of its direction's index (noise_halves.glsl): the
// directions of even and of odd index are each a spherical Fibonacci set of half the
// count, the halves of the estimate (host/render/render_error.h).
//
// With `distances` set, each mode measures instead of shading: irradiance[i].w sums
// 1 / lambda over the directions whose ray met a surface (the harmonic mean distance to
// what x sees, which the irradiance cache spaces its records by, irradiance_cache.h),
// from x's own texel alone and without the lattice. The fallback texels and the shading
// are most of a direction's cost, and a spacing needs neither: only within a texel of an
// edge or silhouette can x's texel miss what the ray meets, or give a plane-only hit
// for it (FinalGather.InverseDistancesMatchCpuRayCastOnCornellBox bounds how often).

#extension GL_GOOGLE_include_directive : require
#include "noise_halves.glsl"
#include "shared_types.glsl"

layout(local_size_x = 64) in;

struct Shade {       // per scene triangle
  vec4 albedo;       // rgb: albedo (0 for mirror and glass)
  uvec4 lattice;     // x: first lattice sample, y: level n (0: no lattice), z: first
                     // sample of the back face's lattice (RG_NO_LATTICE: none), w: the
                     // edges that close a corner (host/stages/gather/closed_edges.h)
};
struct Frame {  // a direction's view, the floats gather_ortho.vert projected with
  vec4 right;
  vec4 up;
  vec4 forward;
  vec4 centre;
};

layout(std430, binding = 0) readonly buffer Points { GatherPoint points[]; };
layout(std430, binding = 1) buffer Irradiance { vec4 irradiance[]; };
// Peel: the nearest so far, (lambda bits, triangle + 1) in x's texel, then in the fallback.
layout(std430, binding = 2) buffer State { uvec4 state[]; };
layout(std430, binding = 3) readonly buffer Triangles { Triangle tris[]; };
layout(std430, binding = 4) readonly buffer Shades { Shade shades[]; };
layout(std430, binding = 5) readonly buffer Lattice { float lattice[]; };  // RGB per sample
layout(std430, binding = 6) readonly buffer Frames { Frame frames[]; };
layout(binding = 7, r32ui) readonly uniform uimage2DArray heads;
layout(binding = 8) uniform usampler2DArray layers;  // peel keys (depth bits, triangle + 1)
layout(std430, binding = 9) readonly buffer Nodes { uvec2 nodes[]; };
layout(std430, binding = 10) buffer Counters { uint counters[]; };  // [0] nodes, [1] longest list
layout(std430, binding = 11) buffer Noise { vec4 noise[]; };  // rgb: noise_halves.glsl's sum

layout(push_constant) uniform Push {
  uint mode;
  uint first_dir;   // in frames[]
  uint count;       // directions of the batch (mode 0); heads layer k is first_dir + k
  uint num_points;  // of this chunk
  uint layer;       // peel: the layer of `layers` to merge
  uint capacity;    // lists: node capacity
  uint res;
  float weight;     // 4 / D: (4 pi / D) * (1 / pi) of albedo / pi
  float offset;     // a plane met from behind nearer than this is passed, world units
  float texel;      // a texel's width, world units
  uint distances;   // 1: sum 1 / lambda of x's own texel into w, no shading
} pc;

const uint kModeLists = 0u;
const uint kModePeelMerge = 1u;
const uint kModePeelShade = 2u;
const uint kInfBits = 0x7f800000u;  // +infinity: no candidate yet

// x's texel in the direction's grid and the three texels next to it on the side of x's
// position in it (the 2x2 block of texel centres around x): the fallback. Texels
// outside the grid are (-1, -1).
ivec2 inside(ivec2 t) {
  return t.x >= 0 && t.y >= 0 && t.x < int(pc.res) && t.y < int(pc.res) ? t : ivec2(-1);
}
void texels_of(Frame f, vec3 p, out ivec2 t[4]) {
  vec3 q = p - f.centre.xyz;
  vec2 uv = vec2(dot(f.right.xyz, q) * f.centre.w + f.right.w,
                 dot(f.up.xyz, q) * f.centre.w + f.up.w);
  vec2 cell = floor(uv);
  ivec2 t0 = ivec2(cell);
  ivec2 side = ivec2(uv.x - cell.x < 0.5 ? -1 : 1, uv.y - cell.y < 0.5 ? -1 : 1);
  t[0] = inside(t0);
  t[1] = inside(t0 + ivec2(side.x, 0));
  t[2] = inside(t0 + ivec2(0, side.y));
  t[3] = inside(t0 + side);
}

// Folds triangle t into the nearest-so-far (best, best_t = triangle + 1, bit 31 set when
// the ray meets t's plane outside t, bit 30 when only within the tolerance below, bit 29
// when it meets t from behind). The
// ray meets t's plane at lambda along w; the hit is "inside" when the ray passes within
// half a texel of t, across the ray (so shared edges belong to both triangles). An
// inside hit beats any plane-only one, then the smaller lambda (see beats()), then the
// smaller triangle: the same result in any order of candidates. With the edges of
// triangles two texels or longer rasterized as lines too (final_gather.cpp), such a
// triangle is among the candidates of x's texel or of the three next to it also when
// it is seen edge-on; a smaller one seen edge-on may be missing, and the tolerance
// across the ray lets its neighbours stand in for it.
const uint kPlaneOnly = 0x80000000u;
const uint kNear = 0x40000000u;
const uint kBack = 0x20000000u;
const uint kFlags = kPlaneOnly | kNear | kBack;

// Whether inside hit (la, ka) beats inside hit (lb, kb). Coplanar surfaces meet the ray
// at the same lambda to rounding; there a hit truly inside its triangle beats one only
// within the tolerance, so a ceiling running on past a thin wall (the same plane, a
// millimetre away) does not lend its light to the other side. Then a front face beats a
// back face there: a surface modelled two-sided as two triangles wound opposite ways
// (degenerate's fin) shows its front, not the back that has no light, whichever
// triangle comes first. Otherwise the nearer.
bool beats(float la, uint ka, float lb, uint kb) {
  bool near_a = (ka & kNear) != 0u, near_b = (kb & kNear) != 0u;
  bool tie = abs(la - lb) <= 1e-5 * max(la, lb);
  if (near_a != near_b && tie) return near_b;
  bool back_a = (ka & kBack) != 0u, back_b = (kb & kBack) != 0u;
  if (back_a != back_b && tie) return back_b;
  return la < lb || (la == lb && (ka & ~kFlags) < (kb & ~kFlags));
}

// Whether the point of t's plane at barycentrics (b1, b2) lies beyond an edge of t that
// closes no corner on x's side (closed_edges.h: bit k for the edge opposite vertex k,
// the front side's three bits, then the back's). A plane met there is no stand-in for
// anything: the ray left through an opening or passed a convex edge.
bool beyond_open_edge(uint t, float b1, float b2, bool front) {
  uint closed = (shades[t].lattice.w >> (front ? 0u : 3u)) & 7u;
  return (1.0 - b1 - b2 < 0.0 && (closed & 1u) == 0u) || (b1 < 0.0 && (closed & 2u) == 0u) ||
         (b2 < 0.0 && (closed & 4u) == 0u);
}

// Whether t lies wholly behind or in the plane through p of normal nx, within
// consider()'s tolerance for "in x's plane".
bool behind_plane(uint t, vec3 p, vec3 nx, float mag) {
  float tol = 1e-4 * pc.texel + 4e-7 * mag;
  return dot(nx, tris[t].v0.xyz - p) <= tol && dot(nx, tris[t].v1.xyz - p) <= tol &&
         dot(nx, tris[t].v2.xyz - p) <= tol;
}

void consider(uint t, vec3 p, vec3 nx, vec3 w, inout float best, inout uint best_t) {
  vec4 v0w = tris[t].v0;  // w: 1 on emitters (RgTriangle)
  vec3 v0 = v0w.xyz;
  vec3 e1 = tris[t].v1.xyz - v0, e2 = tris[t].v2.xyz - v0;
  vec3 n = cross(e1, e2);
  float dn = dot(n, w);
  if (dn == 0.0) return;  // parallel or degenerate: never met
  // x itself lies in t's plane (its own triangle, a coplanar neighbour): never met.
  // Within 1e-4 texel, or about 3 float steps of x's coordinates in a scene far from the
  // origin, where x is rounded by more than that: off a face the camera sees from behind
  // (x's normal against t's winding), its own plane would be met in front, close by.
  // Only a plane parallel to x's: x as near a wall across a concave edge (a point of a
  // box's back wall 1e-6 from its side wall) sees that wall, and passed it, the rays
  // leaked out of a sealed box.
  float side = dot(n, p - v0), ln = length(n);
  float mag = max(max(abs(p.x), abs(p.y)), abs(p.z));
  if (abs(side) <= (1e-4 * pc.texel + 4e-7 * mag) * ln && abs(dot(n, nx)) >= (1.0 - 1e-5) * ln)
    return;
  // An emitter is met 2e-6 of lambda nearer than its plane, so that it wins the tie with
  // a surface in its plane (a light laid on a ceiling: their lambdas differ by rounding,
  // about 1e-7), as in the G-buffer and the BVH's closest hits; well within beats()'s
  // 1e-5, so the thin-wall rule there keeps its priority.
  float lambda = -side / dn * (v0w.w != 0.0 ? 1.0 - 2e-6 : 1.0);
  if (!(lambda > 0.0)) return;
  // Met from behind within the offset: the plane of a neighbour past a convex edge next
  // to x, rising over x (final_gather.cpp's kNormalOffsetTexels).
  if (dn > 0.0 && lambda < pc.offset) return;
  // Farther than an inside hit found already: it cannot win (beats() ties within 1e-5),
  // and a fine mesh's texel lists are long.
  bool best_inside = best_t != 0u && (best_t & kPlaneOnly) == 0u;
  if (best_inside && lambda > best * 1.00002) return;
  vec3 h = p + lambda * w - v0;
  float d00 = dot(e1, e1), d01 = dot(e1, e2), d11 = dot(e2, e2);
  float d20 = dot(h, e1), d21 = dot(h, e2);
  float den = d00 * d11 - d01 * d01;
  float b1 = (d11 * d20 - d01 * d21) / den, b2 = (d00 * d21 - d01 * d20) / den;
  // "Inside": the ray passes within half a texel of a small t (no edge of two texels,
  // so not drawn as lines: final_gather.cpp) or within 1/64 texel of a larger one (the
  // barycentrics clamped to t give a nearby point of it), so the coplanar neighbour of
  // the triangle the ray meets, seen through a texel centre across their shared edge or
  // vertex, counts as met too. The distance is taken across the ray, in the raster's
  // own plane, not along t's plane: near a curved mesh's outline its triangles are seen
  // edge-on, the one the ray meets covers no texel centre, and its neighbours' planes
  // are met a texel away across the ray but many texels away along their planes.
  // Measured along the plane, such a ray passed through the glass and mirror spheres to
  // the wall behind them, and cornell-caustics' indirect mean read +1.4%. A larger
  // triangle is a candidate wherever the ray passes it (its edges are drawn as lines),
  // and half a texel across the ray reaches many texels along its plane for a grazing
  // ray, past its coplanar neighbour too: tir-slab's glass slab hid the room behind it,
  // whose indirect mean read -1.1% (-0.7% with 1/64 texel); 1/64 texel is for rounding
  // at shared edges.
  float c1 = max(b1, 0.0), c2 = max(b2, 0.0);
  float cs = c1 + c2;
  if (cs > 1.0) {
    c1 /= cs;
    c2 /= cs;
  }
  vec3 off = (b1 - c1) * e1 + (b2 - c2) * e2;
  bool exact = dot(off, off) == 0.0;  // the plane's hit is in t (kNear unset)
  float along = dot(off, w);
  off -= along * w;  // across the ray (w is a unit vector)
  float off2 = dot(off, off);
  // The nearby point must lie in front of x (lambda - along is its distance along the
  // ray): past a convex edge next to x the neighbour's plane is met ahead, a texel or
  // less across the ray from the edge behind x.
  float e3 = dot(e2 - e1, e2 - e1);
  bool small_t = max(d00, max(d11, e3)) < 4.0 * pc.texel * pc.texel;
  float tol = small_t ? 0.5 : 1.0 / 64.0;
  bool inside_t = off2 <= tol * tol * pc.texel * pc.texel && lambda - along > 0.0;
  if (!inside_t && best_inside) return;  // a plane-only hit never beats an inside one
  // Nor beyond an edge of a plane met from behind, a texel or less from x: the corner
  // behind it is the inside of the solid whose face x is on (x by a convex edge).
  if (!exact && dn > 0.0 && -side < pc.offset * ln) return;
  if (!exact && beyond_open_edge(t, b1, b2, side > 0.0)) return;
  // Nor off a triangle wholly behind x's plane: x's rays meet its plane only in front,
  // where it stands in for nothing x sees (degenerate's fin of three quads on one edge:
  // from a point of one quad by the edge, the plane of the quad behind it read as a wall
  // across the room's open front, and the points there 2.6..3.6 times their irradiance).
  if (!exact && behind_plane(t, p, nx, mag)) return;
  // A spacing needs only what x sees: a plane met from behind outside its triangle is
  // a stand-in only at a concave corner of back faces (a wall wound the wrong way).
  if (pc.distances != 0u && !inside_t && dn > 0.0) return;
  uint key = (t + 1u) | (inside_t ? (exact ? 0u : kNear) : kPlaneOnly) | (dn > 0.0 ? kBack : 0u);
  bool better;
  if (best_t == 0u)
    better = true;
  else if (inside_t != best_inside)
    better = inside_t;
  else if (inside_t)
    better = beats(lambda, key, best, best_t);
  else
    better = lambda < best || (lambda == best && (key & ~kFlags) < (best_t & ~kFlags));
  if (better) {
    best = lambda;
    best_t = key;
  }
}

// The surface the ray meets, from the best of x's own texel (own) and of the three
// next to it (fb): the better inside hit of the two; else a plane-only hit of x's own
// texel, else of the others (within a texel of a concave edge x's texel centre's line
// passes outside the corner; consider() keeps none beyond an edge closing no corner).
// Returns triangle + 1 (0: none) and sets lambda.
uint pick(float own, uint own_t, float fb, uint fb_t, out float lambda) {
  bool own_in = own_t != 0u && (own_t & kPlaneOnly) == 0u;
  bool fb_in = fb_t != 0u && (fb_t & kPlaneOnly) == 0u;
  bool use_own = own_in ? !(fb_in && beats(fb, fb_t, own, own_t)) : (!fb_in && own_t != 0u);
  lambda = use_own ? own : fb;
  return (use_own ? own_t : fb_t) & ~kFlags;
}

// IrradianceLattice::at (host/stages/photons/irradiance_lattice.cpp), the same steps in float.
vec3 lattice_sample(uint first, uint n, uint i, uint j) {
  uint k = first + i * (n + 1u) - (i * (i - 1u)) / 2u + j;
  return vec3(lattice[3u * k], lattice[3u * k + 1u], lattice[3u * k + 2u]);
}
vec3 lattice_at(uint first, uint n, float b1, float b2) {
  float fn = float(n);
  float x = clamp(b1, 0.0, 1.0) * fn, y = clamp(b2, 0.0, 1.0) * fn;
  uint i = min(uint(x), n - 1u);
  uint j = min(uint(y), n - 1u - i);
  float fx = x - float(i), fy = y - float(j);
  // On the last row fx + fy can pass 1 by rounding: a negative weight, and a negative
  // irradiance where (i, j) is the brightest sample.
  if (fx + fy <= 1.0 || i + j + 1u >= n)
    return max(1.0 - fx - fy, 0.0) * lattice_sample(first, n, i, j) +
           fx * lattice_sample(first, n, i + 1u, j) + fy * lattice_sample(first, n, i, j + 1u);
  return (fx + fy - 1.0) * lattice_sample(first, n, i + 1u, j + 1u) +
         (1.0 - fx) * lattice_sample(first, n, i, j + 1u) +
         (1.0 - fy) * lattice_sample(first, n, i + 1u, j);
}


// albedo * E at p + lambda w on triangle t, from the lattice of the face the ray meets
// (a back face without one, which no photon reached, occludes but gives nothing). The
// barycentrics are clamped to the triangle: the hit is on t's plane, within a texel of t.
vec3 radiance(uint t, vec3 p, vec3 w, float lambda) {
  uint n = shades[t].lattice.y;
  if (n == 0u) return vec3(0.0);
  vec3 v0 = tris[t].v0.xyz;
  vec3 e1 = tris[t].v1.xyz - v0, e2 = tris[t].v2.xyz - v0;
  uint first = shades[t].lattice.x;
  if (dot(cross(e1, e2), w) >= 0.0) {
    first = shades[t].lattice.z;
    if (first == RG_NO_LATTICE) return vec3(0.0);
  }
  vec3 h = p + lambda * w - v0;
  float d00 = dot(e1, e1), d01 = dot(e1, e2), d11 = dot(e2, e2);
  float d20 = dot(h, e1), d21 = dot(h, e2);
  float den = d00 * d11 - d01 * d01;
  float b1 = max((d11 * d20 - d01 * d21) / den, 0.0);
  float b2 = max((d00 * d21 - d01 * d20) / den, 0.0);
  float sum = b1 + b2;
  if (sum > 1.0) {
    b1 /= sum;
    b2 /= sum;
  }
  return shades[t].albedo.rgb * lattice_at(first, n, b1, b2);
}

// The nearest candidate in one texel's list, and the list's length.
uint walk(ivec2 t, uint k, vec3 p, vec3 nx, vec3 w, inout float best, inout uint best_t) {
  if (t.x < 0) return 0u;
  uint node = imageLoad(heads, ivec3(t, int(k))).r;
  uint len = 0u;
  while (node != 0u) {
    uvec2 nd = nodes[node - 1u];
    consider(nd.x, p, nx, w, best, best_t);
    node = nd.y;
    ++len;
  }
  return len;
}

// Folds one peeled layer's triangle at texel t into (best, best_t).
void merge_layer(ivec2 t, vec3 p, vec3 nx, vec3 w, inout float best, inout uint best_t) {
  if (t.x < 0) return;
  uint id = texelFetch(layers, ivec3(t, int(pc.layer)), 0).y;
  if (id != 0u) consider(id - 1u, p, nx, w, best, best_t);
}

void main() {
  uint i = gl_GlobalInvocationID.x;
  if (i >= pc.num_points) return;
  vec3 nx = normalize(points[i].normal);
  vec3 p = points[i].pos;  // the rays' origin: x itself (consider(), final_gather.cpp)

  if (pc.mode == kModeLists) {
    if (counters[0] > pc.capacity) return;  // overflow: the host reruns this batch
    vec4 e = irradiance[i];
    vec3 d = noise[i].rgb;
    uint longest = 0u;
    for (uint k = 0u; k < pc.count; ++k) {
      Frame f = frames[pc.first_dir + k];
      vec3 w = f.forward.xyz;
      float c = dot(nx, w);
      if (c <= 0.0) continue;
      ivec2 t[4];
      texels_of(f, p, t);
      float best = uintBitsToFloat(kInfBits), fb = uintBitsToFloat(kInfBits);
      uint best_t = 0u, fb_t = 0u;
      longest = max(longest, walk(t[0], k, p, nx, w, best, best_t));
      if (pc.distances == 0u)
        for (int j = 1; j < 4; ++j) walk(t[j], k, p, nx, w, fb, fb_t);
      float lambda;
      uint hit = pick(best, best_t, fb, fb_t, lambda);
      if (hit == 0u) continue;
      if (pc.distances != 0u) {
        e.w += 1.0 / lambda;
      } else {
        vec3 l = (pc.weight * c) * radiance(hit - 1u, p, w, lambda);
        e.rgb += l;
        d += half_sign(pc.first_dir + k, l);
      }
    }
    irradiance[i] = e;
    if (pc.distances == 0u) noise[i].rgb = d;
    if (longest > counters[1]) atomicMax(counters[1], longest);
    return;
  }

  Frame f = frames[pc.first_dir];
  vec3 w = f.forward.xyz;
  float c = dot(nx, w);
  if (c <= 0.0) return;  // neither merged nor shaded: its state stays empty
  uvec4 s = state[i];
  if (pc.mode == kModePeelMerge) {
    ivec2 t[4];
    texels_of(f, p, t);
    float best = uintBitsToFloat(s.x), fallback = uintBitsToFloat(s.z);
    uint best_t = s.y, fallback_t = s.w;
    merge_layer(t[0], p, nx, w, best, best_t);
    if (pc.distances == 0u)
      for (int j = 1; j < 4; ++j) merge_layer(t[j], p, nx, w, fallback, fallback_t);
    uvec4 next = uvec4(floatBitsToUint(best), best_t, floatBitsToUint(fallback), fallback_t);
    if (next != s) state[i] = next;
  } else if (pc.mode == kModePeelShade) {
    if (s.y == 0u && s.w == 0u) return;
    state[i] = uvec4(kInfBits, 0u, kInfBits, 0u);
    float lambda;
    uint hit = pick(uintBitsToFloat(s.x), s.y, uintBitsToFloat(s.z), s.w, lambda);
    if (hit == 0u) return;
    if (pc.distances != 0u) {
      irradiance[i].w += 1.0 / lambda;
    } else {
      vec3 l = (pc.weight * c) * radiance(hit - 1u, p, w, lambda);
      irradiance[i].rgb += l;
      noise[i].rgb += half_sign(pc.first_dir, l);
    }
  }
}
