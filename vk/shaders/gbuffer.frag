#version 450
// G-buffer fragment stage: writes (triangle, b1, b2, t) of the nearest surface, floats
// as their bits so that one RGBA32UI texel carries all four.

layout(location = 0) flat in uint in_triangle;
layout(location = 1) in vec3 in_bary;
layout(location = 2) in float in_s;

layout(location = 0) out uvec4 out_texel;

void main() {
  out_texel = uvec4(in_triangle, floatBitsToUint(in_bary.y), floatBitsToUint(in_bary.z),
                    floatBitsToUint(in_s));
}
