#version 450
// Direct light, accumulate: for every gather point x and every light sample of this
// batch, look x up in the sample's shadow map and, where visible, add
// power * max(0, n_l.w) * max(0, n_x.-w) / d^2 to x's irradiance (one invocation per
// point, so the read-modify-write of its own element needs no atomics).
//
// With the emitters given (num_emitters > 0), the samples estimate only what share of
// the light is in shadow, and the light itself is exact (Heitz et al. 2018, "Combining
// analytic direct illumination and stochastic shadows"): the pass also sums every
// sample's term unshadowed, U, and the last batch writes E = A * S / U per channel,
// where S is the shadowed sum and A the exact unshadowed irradiance of the emissive
// triangles (Lambert's formula for a polygon, clipped to x's horizon). Where nothing
// hides the light, S = U bit for bit and E = A: no noise and no 1/d^2 near field, which
// point samples of a large or near light have without bound. In a penumbra E is a ratio
// estimate: consistent, its bias O(1 / samples). A point whose samples all miss its
// hemisphere (U = 0) gets 0, as it did from the samples alone.
//
// The noise (host/render/render_error.h): the samples of even and of odd index are the
// two halves of the estimate, each a well-spread set (light_samples.h), and the pass
// also sums the even half's S and U (the odd half's are the rest). The last batch writes
// half the difference of the halves' own estimates (each A * S / U over its samples, or
// its S scaled up without the emitters) into noise[2 i].

#extension GL_GOOGLE_include_directive : require
#include "shared_types.glsl"

layout(local_size_x = 64) in;

struct Frame {  // the orthonormal frame the sample's faces were rendered with
  vec4 t;
  vec4 b;
  vec4 n;
};

layout(std430, binding = 0) readonly buffer Points { GatherPoint points[]; };
layout(std430, binding = 1) readonly buffer Samples { LightSample samples[]; };
layout(std430, binding = 2) readonly buffer Frames { Frame frames[]; };
layout(std430, binding = 3) buffer Irradiance { vec4 irradiance[]; };
layout(binding = 4, r32ui) readonly uniform uimage2DArray maps;

layout(push_constant) uniform Push {
  uint first_sample;  // of this batch, in samples[] and frames[]
  uint count;         // samples in this batch; sample k's maps are layers 3k..3k+2
  uint num_points;
  uint res;           // texels along a face's edge
  uint num_emitters;  // 0: irradiance is the samples' sum alone
  uint last_batch;    // 1: write A * S / U (num_emitters > 0)
} pc;

struct Emitter {  // DirectEmitter (direct_light.h): an emissive triangle
  vec4 v0;          // w: how far in front of it its light samples sit
  vec4 v1;
  vec4 v2;
  vec4 radiance;
};
layout(std430, binding = 6) readonly buffer Emitters { Emitter emitters[]; };
layout(std430, binding = 7) buffer Unshadowed { vec4 unshadowed[]; };
// Per point: [2i] the even half's shadowed sum, [2i + 1] its unshadowed sum; after the
// last batch, [2i] the halves' half difference.
layout(std430, binding = 8) buffer Noise { vec4 noise[]; };

// The test. A shadow map that stores depths must compare them with a bias, and any
// bias lets light leak under a contact edge for receivers closer than the bias to the
// occluder (a wall just under a box's lid reads as lit). A map that stores one
// triangle per texel and tests the receiver against that triangle's plane fixes the
// contact edge but still leaks at silhouettes, where the receiver's direction falls in
// a texel whose centre ray missed the occluder. So each texel stores the nearest
// triangle, and a receiver x is in shadow when the segment from the light sample y to
// x meets any of the triangles stored in the 2x2 texels around x's direction: an
// exact segment test against the candidate occluders, with no depth bias.
//
// That test alone fails where the occluder the segment crosses is in none of the four
// texels: a finely tessellated surface (a sphere's facets near a shared vertex) or a
// surface thinner than a texel. So a receiver is also in shadow when it lies behind
// the plane of the triangle in its own texel (as seen from the light) by more than
// kPlaneTexels texels (8: a wide margin, a silhouette face near grazing is not far
// behind anything lit): deep in a shadow, where that plane is far from x, the plane
// test is safe; near a silhouette or a contact edge, where x is within a texel or two
// of the plane and the plane test would misjudge, the segment test decides.
//
// The segment ends kNormalOffset texels off x's surface, along its normal (toward the
// light: cos_x > 0), so x's own triangle and its coplanar neighbours are never met;
// s = 2 d / res is the most a texel spans at x's distance d, so this scales with the
// scene and the map, never an absolute length. Occluders nearer to x than that offset
// (a gap thinner than 0.05 texel) are missed.
const float kNormalOffset = 0.05;
const float kPlaneTexels = 8.0;

layout(std430, binding = 5) readonly buffer Triangles { Triangle tris[]; };

// True when the segment from y to p meets triangle t (Moller-Trumbore, edges
// inclusive, so a segment through a shared edge meets both triangles).
bool segment_hits(uint t, vec3 y, vec3 p) {
  vec3 v0 = tris[t].v0.xyz;
  vec3 e1 = tris[t].v1.xyz - v0, e2 = tris[t].v2.xyz - v0;
  vec3 dir = p - y;
  vec3 pv = cross(dir, e2);
  float det = dot(e1, pv);
  if (det == 0.0) return false;
  float inv = 1.0 / det;
  vec3 tv = y - v0;
  float u = dot(tv, pv) * inv;
  if (u < 0.0 || u > 1.0) return false;
  vec3 qv = cross(tv, e1);
  float v = dot(dir, qv) * inv;
  if (v < 0.0 || u + v > 1.0) return false;
  float s = dot(e2, qv) * inv;  // along the segment: 0 at y, 1 at p
  return s > 1e-5 && s < 1.0;
}

// How far p lies behind triangle t's plane as seen from y (negative: in front).
float behind_by(uint t, vec3 y, vec3 p) {
  vec3 v0 = tris[t].v0.xyz;
  vec3 n = cross(tris[t].v1.xyz - v0, tris[t].v2.xyz - v0);
  float len = length(n);
  if (!(len > 0.0)) return 0.0;
  n /= len;
  float side_y = dot(n, y - v0);
  if (side_y == 0.0) return 0.0;  // y on the plane: it cannot come between y and p
  return side_y > 0.0 ? -dot(n, p - v0) : dot(n, p - v0);
}

// Whether the segment y -> p meets one of the triangles stored in the 2x2 texels
// around p's direction (light frame coordinates lt, lb, ln of p - y), on the face that
// the direction's largest component selects, exactly as shadow.vert projected it;
// ln <= 0 (behind the light plane) reads the horizon rows of a side face.
bool occluded(uint k, float lt, float lb, float ln, vec3 y, vec3 p, float texel) {
  float r, u, f;
  int layer, row0 = 0, rows = int(pc.res);
  int half_res = int(pc.res / 2u);
  if (ln >= abs(lt) && ln >= abs(lb)) {
    r = lt; u = lb; f = ln; layer = 0;
  } else if (abs(lt) >= abs(lb)) {
    r = lt > 0.0 ? lb : -lb; u = ln; f = abs(lt); layer = 1; row0 = lt > 0.0 ? 0 : half_res;
    rows = half_res;
  } else {
    r = lb > 0.0 ? lt : -lt; u = ln; f = abs(lb); layer = 2; row0 = lb > 0.0 ? 0 : half_res;
    rows = half_res;
  }
  float scale = 0.5 * float(pc.res);
  // Texel centres sit at integer + 0.5: the 2x2 whose centres surround the direction.
  vec2 c = vec2((r / f + 1.0) * scale, (-u / f + 1.0) * scale) - 0.5;
  ivec2 base = ivec2(floor(c));
  {
    int px = clamp(int(floor(c.x + 0.5)), 0, int(pc.res) - 1);
    int py = layer == 0 ? clamp(int(floor(c.y + 0.5)), 0, int(pc.res) - 1)
                        : clamp(int(floor(c.y + 0.5)), 0, rows - 1) + row0;
    uint id = imageLoad(maps, ivec3(px, py, int(3u * k) + layer)).r;
    if (id != 0u && behind_by(id - 1u, y, p) > kPlaneTexels * texel) return true;
  }
  uint seen[4];
  for (int j = 0; j < 4; ++j) {
    int px = clamp(base.x + (j & 1), 0, int(pc.res) - 1);
    int py = clamp(base.y + (j >> 1), 0, rows - 1) + row0;
    if (layer == 0) py = clamp(base.y + (j >> 1), 0, int(pc.res) - 1);
    uint id = imageLoad(maps, ivec3(px, py, int(3u * k) + layer)).r;
    seen[j] = id;
    bool dup = id == 0u;
    for (int m = 0; m < j; ++m) dup = dup || seen[m] == id;
    if (!dup && segment_hits(id - 1u, y, p)) return true;
  }
  return false;
}

// The integral of cos(n_x, w) over the directions w from x to the front of emitter e
// that lie above x's horizon: its irradiance at x over its radiance. Lambert's formula
// over the triangle clipped to the horizon, with each edge's angle from atan (acos of
// a dot near 1 loses the small angles of a far light). Its edge terms cancel to the
// result, so their relative rounding error, about float epsilon * distance / size,
// grows as the emitter shrinks in view; the midpoint rule's, about (size / distance)^2,
// falls. They meet near 1e-5 at a size of 1/256 of the distance, where the midpoint
// rule takes over.
float projected_solid_angle(vec3 x, vec3 nx, Emitter e) {
  vec3 a = e.v0.xyz - x, b = e.v1.xyz - x, c = e.v2.xyz - x;
  vec3 ne = cross(b - a, c - a);
  // x behind the emitter's plane, or no farther in front than its samples sit: none of
  // them lights x then (their cos_l <= 0), and neither does the emitter. A gather point
  // on the emitter itself (it may be diffuse too) is in its plane to a rounding either
  // way; taken as in front, it would get the emitter's own light, up to pi * L.
  if (!(dot(ne, a) < -e.v0.w * length(ne))) return 0.0;
  vec3 centre = (a + b + c) / 3.0;
  float dist = length(centre);
  float size = max(max(length(b - a), length(c - b)), length(a - c));
  if (size < dist / 256.0) {
    float area = 0.5 * length(ne);
    float cos_l = -dot(ne, centre) / (2.0 * area * dist);
    return area * cos_l * max(0.0, dot(nx, centre) / dist) / (dist * dist);
  }
  vec3 tri[3] = vec3[3](a, b, c);
  vec3 poly[4];
  int m = 0;
  for (int k = 0; k < 3; ++k) {
    vec3 p = tri[k], q = tri[(k + 1) % 3];
    float hp = dot(nx, p), hq = dot(nx, q);
    if (hp >= 0.0) poly[m++] = p;
    if ((hp >= 0.0) != (hq >= 0.0)) poly[m++] = p + (q - p) * (hp / (hp - hq));
  }
  if (m < 3) return 0.0;
  float sum = 0.0;
  for (int k = 0; k < m; ++k) {
    vec3 p = poly[k], q = poly[(k + 1) % m];
    float lp = length(p), lq = length(q);
    if (!(lp > 0.0) || !(lq > 0.0)) continue;
    p /= lp;
    q /= lq;
    vec3 cr = cross(p, q);
    float s = length(cr);
    if (s > 0.0) sum += atan(s, dot(p, q)) * dot(nx, cr) / s;
  }
  return 0.5 * abs(sum);
}

void main() {
  uint i = gl_GlobalInvocationID.x;
  if (i >= pc.num_points) return;
  vec3 x = points[i].pos;
  vec3 nx = points[i].normal;
  vec3 e = vec3(0.0), u = vec3(0.0);
  vec3 e_even = vec3(0.0), u_even = vec3(0.0);
  for (uint k = 0u; k < pc.count; ++k) {
    uint s = pc.first_sample + k;
    vec3 y = samples[s].pos.xyz;
    Frame fr = frames[s];
    vec3 q = x - y;
    float d = length(q);
    if (!(d > 0.0)) continue;
    float cos_l = dot(fr.n.xyz, q) / d;
    float cos_x = -dot(nx, q) / d;
    if (cos_l <= 0.0 || cos_x <= 0.0) continue;  // behind the light, or x faces away
    float texel = 2.0 * d / float(pc.res);
    vec3 ql = q + nx * (kNormalOffset * texel);  // cos_x > 0: nx points toward y
    vec3 term = samples[s].power.rgb * (cos_l * cos_x / (d * d));
    // Only the even half's sums: a select, not an indexed array, which the compiler may
    // spill to memory in this loop.
    vec3 even = (s & 1u) == 0u ? term : vec3(0.0);
    u += term;
    u_even += even;
    if (!occluded(k, dot(fr.t.xyz, ql), dot(fr.b.xyz, ql), dot(fr.n.xyz, ql), y, y + ql, texel)) {
      e += term;
      e_even += even;
    }
  }
  vec3 shadowed = irradiance[i].rgb + e;
  irradiance[i].rgb = shadowed;
  e_even += noise[2u * i].rgb;
  if (pc.num_emitters == 0u) {
    // The halves' estimates are 2 S_even and 2 S_odd.
    noise[2u * i].rgb = pc.last_batch != 0u ? 2.0 * e_even - shadowed : e_even;
    return;
  }
  u_even += noise[2u * i + 1u].rgb;
  if (pc.last_batch == 0u) {
    noise[2u * i].rgb = e_even;
    noise[2u * i + 1u].rgb = u_even;
    unshadowed[i].rgb += u;
    return;
  }
  vec3 unshadowed_sum = unshadowed[i].rgb + u;
  vec3 exact = vec3(0.0);
  for (uint j = 0u; j < pc.num_emitters; ++j)
    exact += emitters[j].radiance.rgb * projected_solid_angle(x, nx, emitters[j]);
  vec3 r;
  for (int c = 0; c < 3; ++c)
    r[c] = unshadowed_sum[c] > 0.0 ? exact[c] * (shadowed[c] / unshadowed_sum[c]) : 0.0;
  irradiance[i].rgb = r;
  // 0 in a channel where a half's samples all miss x's hemisphere: it has no ratio (at
  // x's horizon, where the light is least).
  vec3 d;
  for (int c = 0; c < 3; ++c) {
    float ue = u_even[c], uo = unshadowed_sum[c] - ue;
    d[c] = ue > 0.0 && uo > 0.0
               ? 0.5 * exact[c] * (e_even[c] / ue - (shadowed[c] - e_even[c]) / uo)
               : 0.0;
  }
  noise[2u * i].rgb = d;
}
