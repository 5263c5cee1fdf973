#version 450
// Final gather, fragment lists: every fragment (no depth test) becomes a node
// (triangle, next) at the head of its texel's list. A node index at or past the
// capacity is counted but neither written nor linked, so an overflowing pass leaves
// consistent (short) lists and a counter above the capacity: the host sees it and
// reruns the batch (final_gather.cpp), and gather_resolve.comp skips such a batch.

layout(push_constant) uniform Push {
  vec4 right;
  vec4 up;
  vec4 forward;
  vec4 centre;
  uvec4 misc;  // x: layer of heads, y: node capacity
} pc;

layout(location = 0) flat in uint in_triangle;
layout(binding = 0, r32ui) uniform uimage2DArray heads;  // node index + 1; 0: end
layout(std430, binding = 1) writeonly buffer Nodes { uvec2 nodes[]; };  // (triangle, next)
layout(std430, binding = 2) buffer Counters { uint counters[]; };  // [0]: nodes allocated

void main() {
  uint node = atomicAdd(counters[0], 1u);
  if (node >= pc.misc.y) return;
  ivec3 texel = ivec3(ivec2(gl_FragCoord.xy), int(pc.misc.x));
  uint next = imageAtomicExchange(heads, texel, node + 1u);
  nodes[node] = uvec2(in_triangle, next);
}
