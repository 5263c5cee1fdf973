#version 450
// Final gather, depth peeling's first step: the depth complexity along the direction,
// the most fragments any texel has, which is exactly the number of layers to peel
// (every layer takes one fragment from every texel that has any left).

layout(push_constant) uniform Push {
  vec4 right;
  vec4 up;
  vec4 forward;
  vec4 centre;
  uvec4 misc;  // x: layer of counts (the direction's place in its batch)
} pc;

layout(location = 0) flat in uint in_triangle;  // unused: the interface matches the vertex stage
layout(binding = 0, r32ui) uniform uimage2DArray counts;
layout(std430, binding = 2) buffer Counters { uint counters[]; };  // [2 + layer]: the max

void main() {
  uint layer = pc.misc.x;
  uint n = imageAtomicAdd(counts, ivec3(ivec2(gl_FragCoord.xy), int(layer)), 1u) + 1u;
  if (n > counters[2u + layer]) atomicMax(counters[2u + layer], n);  // a stale read only costs an atomic
}
