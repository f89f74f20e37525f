// rng.h: the deterministic random number generator of qloss (PCG32, O'Neill 2014).
//
// No std:: distributions anywhere (they differ between standard libraries): uniform and normal
// transforms are ours, so a seed gives the same numbers with any compiler and any thread count.
// Work that runs in parallel takes its own stream with split(), never a shared generator.
#pragma once
#include <cstdint>

namespace qloss {

struct Rng {
  uint64_t state = 0;  // PCG32 state
  uint64_t inc = 1;    // PCG32 stream selector (always odd)

  Rng() : Rng(0, 0) {}
  Rng(uint64_t seed, uint64_t stream);

  uint32_t next_u32();
  uint32_t below(uint32_t n);  // uniform integer in [0, n), unbiased (Lemire's method); n > 0
  float uniform();             // uniform float in [0, 1) with 24 random bits
  double uniform_double();     // uniform double in [0, 1) with 53 random bits
  float uniform(float lo, float hi);
  float normal(float mean = 0.0f, float std = 1.0f);  // Box-Muller, one value per call

  // An independent generator for sub-task `stream` (a chunk, a sample, a layer), derived from
  // this generator's current state without advancing it.
  Rng split(uint64_t stream) const;
};

uint64_t splitmix64(uint64_t x);  // a strong 64-bit mixer, also used to hash names

}  // namespace qloss
