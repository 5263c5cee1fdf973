#version 450
// Final gather, one depth-peeling layer: the farthest fragment along w among those
// strictly nearer than the previous layer's at this texel, in the order of the key
// (depth, triangle): a fragment passes when its key is below the previous layer's,
// and the depth test (GREATER_OR_EQUAL, in primitive order = triangle order) keeps the
// largest depth and, among equal depths, the largest triangle. Every key is distinct,
// so each layer takes exactly one fragment per texel: coplanar triangles neither loop
// nor drop. The depth written is gl_FragCoord.z itself, so the test and the stored key
// are the same float.

layout(push_constant) uniform Push {
  vec4 right;
  vec4 up;
  vec4 forward;
  vec4 centre;
  uvec4 misc;  // z: 1 on the first layer (no previous one)
} pc;

layout(location = 0) flat in uint in_triangle;
layout(location = 0) out uvec2 out_key;            // (depth bits, triangle + 1); 0: none
layout(binding = 0) uniform usampler2D previous;  // the previous layer's keys

void main() {
  float z = gl_FragCoord.z;
  uint zbits = floatBitsToUint(z);  // z > 0: the bits order as the floats do
  uint id = in_triangle + 1u;
  if (pc.misc.z == 0u) {
    uvec2 prev = texelFetch(previous, ivec2(gl_FragCoord.xy), 0).xy;
    // prev.y == 0 (nothing left at this texel): prev.x is 0 and nothing passes.
    if (!(zbits < prev.x || (zbits == prev.x && id < prev.y))) discard;
  }
  gl_FragDepth = z;
  out_key = uvec2(zbits, id);
}
