#version 450
// Shadow-map fragment stage: which triangle is nearest to the light sample through this
// texel (the depth test picks it). direct_light.comp tests receivers against that
// triangle's plane, not against a stored depth.

layout(location = 0) flat in uint in_triangle;
layout(location = 0) out uint out_id;

void main() {
  out_id = in_triangle + 1u;  // 0 is the clear value: no triangle
}
