/* Counter-based random numbers for the kernels: each (seed, pixel, sample) gets its
 * own PCG32 stream, so an image does not depend on how samples are split into
 * launches, and a seed reproduces it exactly. */
#ifndef RASTERGI_RNG_H
#define RASTERGI_RNG_H

typedef struct {
  ulong state;
} Rng;

inline uint rng_hash(uint x) {
  /* PCG output-permutation hash (Jarzynski & Olano 2020). */
  uint state = x * 747796405u + 2891336453u;
  uint word = ((state >> ((state >> 28u) + 4u)) ^ state) * 277803737u;
  return (word >> 22u) ^ word;
}

inline uint rng_next(Rng* r) {
  ulong old = r->state;
  r->state = old * 6364136223846793005UL + 1442695040888963407UL;
  uint xorshifted = (uint)(((old >> 18u) ^ old) >> 27u);
  uint rot = (uint)(old >> 59u);
  return (xorshifted >> rot) | (xorshifted << ((-rot) & 31u));
}

inline Rng rng_make(uint seed, uint pixel, uint sample) {
  Rng r;
  uint a = rng_hash(seed ^ rng_hash(pixel));
  uint b = rng_hash(sample ^ rng_hash(a + 0x9e3779b9u));
  r.state = ((ulong)a << 32) | (ulong)b;
  rng_next(&r);
  return r;
}

/* Uniform in [0, 1): the top 24 bits, so 1.0f can never come out. */
inline float rng_float(Rng* r) {
  return (float)(rng_next(r) >> 8) * (1.0f / 16777216.0f);
}

#endif
