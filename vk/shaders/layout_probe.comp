#version 450
// Writes every field of two elements of each shared struct (shared_types.glsl), word by
// word in declaration order, so the host can compare each field with the same field of
// the C struct it filled (tests/vk_device_test.cpp). Ints are copied as their bits.
#extension GL_GOOGLE_include_directive : require
#include "shared_types.glsl"

layout(local_size_x = 1) in;

layout(std430, binding = 0) readonly buffer Points { GatherPoint points[]; };
layout(std430, binding = 1) readonly buffer Triangles { Triangle tris[]; };
layout(std430, binding = 2) readonly buffer Samples { LightSample samples[]; };
layout(std430, binding = 3) writeonly buffer Words { uint words[]; };

uint n = 0;
void put(float f) { words[n++] = floatBitsToUint(f); }
void put(int i) { words[n++] = uint(i); }
void put(vec3 v) { put(v.x); put(v.y); put(v.z); }
void put(vec4 v) { put(v.x); put(v.y); put(v.z); put(v.w); }

void main() {
  for (int e = 0; e < 2; ++e) {
    GatherPoint g = points[e];
    put(g.pos); put(g.pixel); put(g.normal); put(g.triangle);
    put(g.weight); put(g.b1); put(g.albedo); put(g.b2);
  }
  for (int e = 0; e < 2; ++e) {
    put(tris[e].v0); put(tris[e].v1); put(tris[e].v2);
  }
  for (int e = 0; e < 2; ++e) {
    put(samples[e].pos); put(samples[e].normal); put(samples[e].power);
  }
}
