#version 450
// Direct light, accumulate: for every gather point x and every light sample of this
// batch, look x up in the sample's shadow map and, where visible, add
// power * max(0, n_l.w) * max(0, n_x.-w) / d^2 to x's irradiance (one invocation per
// point, so the read-modify-write of its own element needs no atomics).

layout(local_size_x = 64) in;

struct GatherPoint {  // RgGatherPoint, std430: each vec3 and the scalar after it pack
  vec3 pos;
  int pixel;
  vec3 normal;
  int triangle;
  vec3 weight;
  float b1;
  vec3 albedo;
  float b2;
};
struct LightSample {  // RgLightSample
  vec4 pos;
  vec4 normal;
  vec4 power;
};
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
} pc;

// The test. A shadow map that stores depths must compare them with a bias, and any
// bias lets light leak under a contact edge for receivers closer than the bias to the
// occluder (a wall just under a box's lid reads as lit). So each texel stores the
// nearest triangle instead, and a receiver is in shadow when it lies behind that
// triangle's plane, on the side away from the light: exact for planar occluders at any
// distance from the receiver, with no depth bias at all.
//
// The lookup point is first moved kNormalOffset * s off the surface along its normal,
// toward the light, with s = 2 d / res the most a texel spans at the receiver's
// distance d. That gives the receiver's own surface a margin: the texel's triangle may
// be its own (then the moved point is s * kNormalOffset in front of the plane: lit) or
// a neighbour seen past a convex edge (then the move carries the lookup off that
// neighbour). Both scale with d and the texel size, never an absolute length, so the
// test is the same at any scene scale.
const float kNormalOffset = 1.5;

struct Triangle {  // RgTriangle
  vec4 v0;
  vec4 v1;
  vec4 v2;
};
layout(std430, binding = 5) readonly buffer Triangles { Triangle tris[]; };

// True when p lies strictly behind triangle t's plane as seen from y.
bool behind(uint t, vec3 p, vec3 y) {
  vec3 v0 = tris[t].v0.xyz;
  vec3 n = cross(tris[t].v1.xyz - v0, tris[t].v2.xyz - v0);
  float side_y = dot(n, y - v0);
  float side_p = dot(n, p - v0);
  // y on the plane (side_y == 0): the plane cannot come between y and p.
  return (side_y > 0.0 && side_p < 0.0) || (side_y < 0.0 && side_p > 0.0);
}

// The triangle (index + 1, 0: none) toward q (light frame coordinates lt, lb, ln), from the face that
// q's largest component selects, exactly as shadow.vert projected it; ln <= 0 (behind
// the light plane) reads the horizon row of a side face.
uint stored_triangle(uint k, float lt, float lb, float ln) {
  float r, u, f;
  int layer, row0 = 0;
  int half_res = int(pc.res / 2u);
  if (ln >= abs(lt) && ln >= abs(lb)) {
    r = lt; u = lb; f = ln; layer = 0;
  } else if (abs(lt) >= abs(lb)) {
    r = lt > 0.0 ? lb : -lb; u = ln; f = abs(lt); layer = 1; row0 = lt > 0.0 ? 0 : half_res;
  } else {
    r = lb > 0.0 ? lt : -lt; u = ln; f = abs(lb); layer = 2; row0 = lb > 0.0 ? 0 : half_res;
  }
  float scale = 0.5 * float(pc.res);
  int px = clamp(int(floor((r / f + 1.0) * scale)), 0, int(pc.res) - 1);
  int py = int(floor((-u / f + 1.0) * scale));
  py = layer == 0 ? clamp(py, 0, int(pc.res) - 1) : clamp(py, 0, half_res - 1) + row0;
  return imageLoad(maps, ivec3(px, py, int(3u * k) + layer)).r;
}

void main() {
  uint i = gl_GlobalInvocationID.x;
  if (i >= pc.num_points) return;
  vec3 x = points[i].pos;
  vec3 nx = points[i].normal;
  vec3 e = vec3(0.0);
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
    // Within ~kNormalOffset texels of the light's horizon the offset can carry the
    // lookup behind the light plane; stored_triangle then reads the horizon row, the
    // nearest texels the map has in that direction.
    uint id = stored_triangle(k, dot(fr.t.xyz, ql), dot(fr.b.xyz, ql), dot(fr.n.xyz, ql));
    if (id == 0u || !behind(id - 1u, y + ql, y))
      e += samples[s].power.rgb * (cos_l * cos_x / (d * d));
  }
  irradiance[i].rgb += e;
}
