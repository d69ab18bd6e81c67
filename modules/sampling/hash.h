// sampling/hash.h — integer hashes and a small PCG32 random number generator.
//
// The hashes turn (seed, pixel, sample, dimension) into well-mixed bits for the samplers; PCG32 is
// the independent-random reference used by tests and by the chi-square harness. All inline.
#pragma once

#include <cstdint>
#include <type_traits>

namespace nytr::sampling {

// MurmurHash3 64-bit finaliser (Appleby): a bijective avalanche mix.
inline constexpr uint64_t mix64(uint64_t x) {
  x ^= x >> 33;
  x *= 0xff51afd7ed558ccdULL;
  x ^= x >> 33;
  x *= 0xc4ceb9fe1a85ec53ULL;
  x ^= x >> 33;
  return x;
}

// MurmurHash3 32-bit finaliser.
inline constexpr uint32_t mix32(uint32_t x) {
  x ^= x >> 16;
  x *= 0x85ebca6bu;
  x ^= x >> 13;
  x *= 0xc2b2ae35u;
  x ^= x >> 16;
  return x;
}

// Hash of any number of integer arguments (order matters). Each value is mixed before it is
// combined so that small, structured inputs (pixel coordinates, dimension numbers) decorrelate.
template <typename... Ts>
inline constexpr uint64_t hash(Ts... values) {
  static_assert((std::is_integral_v<Ts> && ...), "nytr::sampling::hash takes integers");
  uint64_t h = 0x9e3779b97f4a7c15ULL;
  ((h = mix64(h ^ mix64(static_cast<uint64_t>(values) + 0x632be59bd9b4e019ULL))), ...);
  return h;
}

inline constexpr uint32_t reverse_bits32(uint32_t v) {
  // Bytes by one bswap instruction, then the bits within each byte (it is on the sampler's hot path).
  v = __builtin_bswap32(v);
  v = ((v >> 1) & 0x55555555u) | ((v & 0x55555555u) << 1);
  v = ((v >> 2) & 0x33333333u) | ((v & 0x33333333u) << 2);
  return ((v >> 4) & 0x0f0f0f0fu) | ((v & 0x0f0f0f0fu) << 4);
}

// The top 24 bits of v as a float in [0, 1): exact, and never 1.0.
inline constexpr float bits_to_unit_float(uint32_t v) { return static_cast<float>(v >> 8) * 0x1p-24f; }
// The top 53 bits of v as a double in [0, 1).
inline constexpr double bits_to_unit_double(uint64_t v) { return static_cast<double>(v >> 11) * 0x1p-53; }

// PCG32 (O'Neill 2014, "PCG: a family of simple fast space-efficient statistically good algorithms
// for random number generation"): 64-bit LCG state, XSH-RR output permutation.
class Pcg32 {
 public:
  explicit constexpr Pcg32(uint64_t seed = 0x853c49e6748fea9bULL, uint64_t stream = 0xda3e39cb94b95bdbULL) {
    set_sequence(seed, stream);
  }
  constexpr void set_sequence(uint64_t seed, uint64_t stream) {
    state_ = 0;
    inc_ = (stream << 1) | 1;
    next_u32();
    state_ += seed;
    next_u32();
  }
  constexpr uint32_t next_u32() {
    uint64_t old = state_;
    state_ = old * kMultiplier + inc_;
    uint32_t xorshifted = static_cast<uint32_t>(((old >> 18) ^ old) >> 27);
    uint32_t rot = static_cast<uint32_t>(old >> 59);
    return (xorshifted >> rot) | (xorshifted << ((32 - rot) & 31));
  }
  constexpr uint64_t next_u64() { return (static_cast<uint64_t>(next_u32()) << 32) | next_u32(); }
  // Uniform in [0, 1), never 1.0.
  constexpr float next_float() { return bits_to_unit_float(next_u32()); }
  constexpr double next_double() { return bits_to_unit_double(next_u64()); }
  // Uniform integer in [0, bound), unbiased (rejection of the short top range).
  constexpr uint32_t next_bounded(uint32_t bound) {
    uint32_t threshold = (0u - bound) % bound;
    for (;;) {
      uint32_t r = next_u32();
      if (r >= threshold) return r % bound;
    }
  }

 private:
  static constexpr uint64_t kMultiplier = 0x5851f42d4c957f2dULL;
  uint64_t state_ = 0, inc_ = 1;
};

}  // namespace nytr::sampling
