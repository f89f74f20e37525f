// rng.cpp: PCG32 (XSH-RR output function), see https://www.pcg-random.org/ (O'Neill 2014).
#include "core/rng.h"

#include <cmath>

namespace qloss {

static constexpr uint64_t kPcgMult = 6364136223846793005ULL;

uint64_t splitmix64(uint64_t x) {
  x += 0x9E3779B97F4A7C15ULL;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ULL;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBULL;
  return x ^ (x >> 31);
}

Rng::Rng(uint64_t seed, uint64_t stream) {
  // The reference pcg32_srandom_r seeding sequence.
  state = 0;
  inc = (stream << 1u) | 1u;
  next_u32();
  state += seed;
  next_u32();
}

uint32_t Rng::next_u32() {
  uint64_t old = state;
  state = old * kPcgMult + inc;
  uint32_t xorshifted = uint32_t(((old >> 18u) ^ old) >> 27u);
  uint32_t rot = uint32_t(old >> 59u);
  return (xorshifted >> rot) | (xorshifted << ((32u - rot) & 31u));
}

uint32_t Rng::below(uint32_t n) {
  uint64_t m = uint64_t(next_u32()) * n;
  uint32_t low = uint32_t(m);
  if (low < n) {
    uint32_t threshold = uint32_t(-n) % n;
    while (low < threshold) {
      m = uint64_t(next_u32()) * n;
      low = uint32_t(m);
    }
  }
  return uint32_t(m >> 32);
}

float Rng::uniform() { return float(next_u32() >> 8) * (1.0f / 16777216.0f); }

double Rng::uniform_double() {
  uint64_t hi = next_u32() >> 5, lo = next_u32() >> 6;  // 27 + 26 = 53 bits
  return double(hi * 67108864ULL + lo) * (1.0 / 9007199254740992.0);
}

float Rng::uniform(float lo, float hi) { return lo + (hi - lo) * uniform(); }

float Rng::normal(float mean, float std) {
  // Box-Muller in double: u1 in (0, 1] so the log is finite.
  double u1 = 1.0 - uniform_double(), u2 = uniform_double();
  double r = std::sqrt(-2.0 * std::log(u1));
  return mean + std * float(r * std::cos(6.283185307179586 * u2));
}

Rng Rng::split(uint64_t stream) const {
  return Rng(splitmix64(state ^ splitmix64(stream)), splitmix64(inc + stream));
}

}  // namespace qloss
