// The halves a stage's samples are split into for the render's error estimate
// (host/render/render_error.h): sample i lies in half i % 2, each half a well-spread set
// of its own. For an estimate that sums its samples' contributions l, each weighted as
// in the full sum, the signed sum, sum(even i) - sum(odd i), is half the difference of
// the two halves' own estimates.
#ifndef RASTERGI_NOISE_HALVES_GLSL
#define RASTERGI_NOISE_HALVES_GLSL

vec3 half_sign(uint i, vec3 l) {
  return (i & 1u) == 0u ? l : -l;
}

#endif
