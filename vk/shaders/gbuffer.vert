#version 450
// G-buffer vertex stage: projects scene vertices with the RgCamera ray convention.
// The ray through image position (u, v) is eye + s * (forward + a right + b up),
// a = 2u - 1, b = 1 - 2v; `to_cam` (the inverse of [right up forward]) turns
// p - eye into (a s, b s, s). Clip x = a - dx, y = -b - dy (Vulkan's y points down)
// put the sub-pixel jitter (dx, dy) on the pixel centres; z = near, w = s is reversed
// z with an infinite far plane: depth = near / s, whose float precision is relative,
// so it holds at any scene scale.

layout(push_constant) uniform Push {
  vec4 to_cam[3];  // rows of inverse([right up forward]); w unused
  vec4 eye;
  vec4 params;     // x: dx, y: dy (jitter in NDC), z: near
} pc;

layout(location = 0) in vec4 in_pos;

layout(location = 0) flat out uint out_triangle;
layout(location = 1) out vec3 out_bary;
layout(location = 2) out float out_s;

void main() {
  vec3 q = in_pos.xyz - pc.eye.xyz;
  float as_ = dot(pc.to_cam[0].xyz, q);
  float bs = dot(pc.to_cam[1].xyz, q);
  float s = dot(pc.to_cam[2].xyz, q);
  // An emitter's depth as if it were 1e-5 of s nearer (in_pos.w: RgTriangle), so that it
  // wins the tie with a surface in its plane (a light laid on a ceiling), as the BVH's
  // closest hits give it (cl/bvh_traverse.h).
  const float tie = in_pos.w != 0.0 ? 1.00001 : 1.0;
  gl_Position = vec4(as_ - pc.params.x * s, -bs - pc.params.y * s, pc.params.z * tie, s);
  // Non-indexed draw of the scene's triangle array: vertex i belongs to triangle i / 3.
  int corner = gl_VertexIndex % 3;
  out_triangle = uint(gl_VertexIndex / 3);
  out_bary = vec3(corner == 0 ? 1.0 : 0.0, corner == 1 ? 1.0 : 0.0, corner == 2 ? 1.0 : 0.0);
  out_s = s;  // linear in world space, so perspective-correct interpolation is exact
}
