// Smallest end-to-end check of the Vulkan path: buffers in and out, push constants
// and a dispatch. out[i] = in[i] * scale + float(i).
#version 450

// A literal size, not a specialization constant: that would need LocalSizeId.
layout(local_size_x = 64) in;

layout(std430, set = 0, binding = 0) readonly buffer Input { float data_in[]; };
layout(std430, set = 0, binding = 1) writeonly buffer Output { float data_out[]; };

layout(push_constant) uniform Push {
  uint n;
  float scale;
} pc;

void main() {
  uint i = gl_GlobalInvocationID.x;
  if (i >= pc.n) return;
  // precise: no fused multiply-add, so the result matches the host's float math bit
  // for bit.
  precise float r = data_in[i] * pc.scale + float(i);
  data_out[i] = r;
}
