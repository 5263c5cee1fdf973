#version 450
// Final gather, the vertex stage of every pass: the orthographic view of the scene's
// bounding sphere along the gather direction w. The frame (right, up, w) and the texel
// grid (texels per unit, shifted by the direction's jitter) are the floats
// gather_resolve.comp finds a gather point's texel with:
//   u = right.q * s + right.w, v = up.q * s + up.w (texels), q = p - centre;
// depth 0.5 + w.q * forward.w lies in [0.25, 0.75], larger = farther along w.

layout(push_constant) uniform Push {
  vec4 right;    // xyz: frame axis; w: u of the centre, in texels
  vec4 up;       // w: v of the centre
  vec4 forward;  // xyz: the gather direction; w: depth per unit length
  vec4 centre;   // xyz: bounding sphere centre; w: s, texels per unit length
  uvec4 misc;    // x: layer, y: node capacity, z: 1 on the first peel layer, w: res
} pc;

layout(location = 0) in vec4 in_pos;
layout(location = 0) flat out uint out_triangle;

void main() {
  vec3 q = in_pos.xyz - pc.centre.xyz;
  float u = dot(pc.right.xyz, q) * pc.centre.w + pc.right.w;
  float v = dot(pc.up.xyz, q) * pc.centre.w + pc.up.w;
  float to_ndc = 2.0 / float(pc.misc.w);
  gl_Position =
      vec4(u * to_ndc - 1.0, v * to_ndc - 1.0, 0.5 + dot(pc.forward.xyz, q) * pc.forward.w, 1.0);
  out_triangle = uint(gl_VertexIndex) / 3u;  // non-indexed: three vertices a triangle
}
