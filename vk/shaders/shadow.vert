#version 450
// Shadow-map vertex stage: one 90-degree cube face seen from a light sample y. The
// rows (right, up, forward) are a face of the sample's orthonormal frame; clip
// x = right.q / forward.q, y = -up.q / forward.q (up is toward the top rows). z = near,
// w = forward.q is reversed z with an infinite far plane: relative precision at any
// scale. The same frame, as the same floats, is what direct_light.comp looks up with.

layout(push_constant) uniform Push {
  vec4 right;
  vec4 up;
  vec4 forward;
  vec4 light;  // xyz: the sample's position y; w: the near plane
} pc;

layout(location = 0) in vec4 in_pos;
layout(location = 0) flat out uint out_triangle;

void main() {
  vec3 q = in_pos.xyz - pc.light.xyz;
  gl_Position = vec4(dot(pc.right.xyz, q), -dot(pc.up.xyz, q), pc.light.w, dot(pc.forward.xyz, q));
  out_triangle = uint(gl_VertexIndex) / 3u;  // non-indexed: three vertices a triangle
}
