// The structs the shaders share with the host, declared once: the std430 layouts of
// cl/shared_types.h's RgGatherPoint, RgTriangle and RgLightSample (each vec3 and the
// scalar after it pack into 16 bytes, as the C structs' float[3] + 4-byte field do).
// layout_probe.comp reads them field by field, so tests/vk_device_test.cpp can hold
// every field's offset against the C structs'.
#ifndef RASTERGI_SHARED_TYPES_GLSL
#define RASTERGI_SHARED_TYPES_GLSL

struct GatherPoint {  // RgGatherPoint
  vec3 pos;
  int pixel;
  vec3 normal;
  int triangle;
  vec3 weight;
  float b1;
  vec3 albedo;
  float b2;
};

struct Triangle {  // RgTriangle: three vertices, w unused
  vec4 v0;
  vec4 v1;
  vec4 v2;
};

struct LightSample {  // RgLightSample
  vec4 pos;
  vec4 normal;
  vec4 power;
};

// cl/shared_types.h's RG_NO_LATTICE: an irradiance lattice index meaning "none".
const uint RG_NO_LATTICE = 0xffffffffu;

#endif
