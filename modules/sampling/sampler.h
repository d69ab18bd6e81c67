// sampling/sampler.h — the deterministic low-discrepancy sampler of the path tracer.
//
// Padded, Owen-scrambled Sobol' (the scheme of pbrt-v4's PaddedSobolSampler, after Burley 2020,
// "Practical Hash-based Owen Scrambling", JCGT 9(4)). Every 1D or 2D request is served by the first
// one or two Sobol' dimensions, evaluated at a per-(seed, pixel, dimension) pseudo-random permutation
// of the sample index and then Owen-scrambled with per-(seed, pixel, dimension) hashes. So:
//
//  * a sample is a pure function of (seed, pixel, sample index, dimension): no state survives
//    start(), and the image does not depend on thread count, tile order or cluster node
//    (DESIGN.md §4);
//  * for any sample count the points of one dimension pair over a pixel's samples are the first
//    samples_per_pixel points of a scrambled (0,2)-sequence; at a power of two they are a (0,m,2)-net
//    (one point in every elementary interval of area 1/spp, e.g. each cell of an 8x8 grid at 64 spp),
//    and every power-of-two prefix of the sample indices is a net as well;
//  * distinct dimensions are decorrelated by their independent permutations ("padding").
//
// The sampler is a cheap value type: copy one per thread or per pixel, call start() for each sample.
//
//   Sampler s(seed, spp);
//   s.start(pixel, i);
//   Vec2 film = s.get_pixel_2d();   // position in the pixel
//   float lobe = s.get_1d(); Vec2 dir = s.get_2d(); ...
#pragma once

#include <cstdint>

#include "core/check.h"
#include "core/math.h"
#include "sampling/hash.h"

namespace nytr::sampling {

namespace detail {

// Base-2 nested uniform scrambling of a *bit-reversed* value: bit k of the result is bit k of v
// flipped by a hash of the seed and of bits 0..k-1 only. This is the Laine & Karras (2011)
// construction with the constants of Vegdahl 2021 ("Building a better LK hash"), which Burley 2020
// §3 shows is an Owen scramble when applied to reversed bits.
inline constexpr uint32_t lk_scramble(uint32_t v, uint32_t seed) {
  v ^= v * 0x3d20adeau;
  v += seed;
  v *= (seed >> 16) | 1u;
  v ^= v * 0x05526c56u;
  v ^= v * 0x53a22864u;
  return v;
}

// Owen scrambling of a value in the usual (most significant bit first) order.
inline constexpr uint32_t owen_scramble(uint32_t v, uint32_t seed) {
  return reverse_bits32(lk_scramble(reverse_bits32(v), seed));
}

// Generator of the second Sobol' dimension (the upper-triangular Pascal matrix mod 2, Joe & Kuo's
// dimension 2): column j is the previous one xor itself shifted right by one.
struct SobolDim1 {
  uint32_t v[32]{};
  constexpr SobolDim1() {
    v[0] = 0x80000000u;
    for (int i = 1; i < 32; ++i) v[i] = v[i - 1] ^ (v[i - 1] >> 1);
  }
};
inline constexpr SobolDim1 kSobolDim1{};

// First Sobol' dimension: the van der Corput radical inverse of the index.
inline constexpr uint32_t sobol0(uint32_t index) { return reverse_bits32(index); }
// The product with the generator matrix, a byte of the index at a time: four lookups in 4 KiB of
// tables instead of a loop over the index's bits (the loop was the sampler's hot spot).
struct SobolDim1Bytes {
  uint32_t t[4][256]{};
  constexpr SobolDim1Bytes() {
    for (int b = 0; b < 4; ++b)
      for (uint32_t x = 0; x < 256; ++x) {
        uint32_t r = 0;
        for (int i = 0; i < 8; ++i)
          if (x & (1u << i)) r ^= kSobolDim1.v[8 * b + i];
        t[b][x] = r;
      }
  }
};
inline constexpr SobolDim1Bytes kSobolDim1Bytes{};
inline constexpr uint32_t sobol1(uint32_t index) {
  return kSobolDim1Bytes.t[0][index & 0xffu] ^ kSobolDim1Bytes.t[1][(index >> 8) & 0xffu] ^
         kSobolDim1Bytes.t[2][(index >> 16) & 0xffu] ^ kSobolDim1Bytes.t[3][index >> 24];
}
// The same, bit-reversed (what Owen scrambling works on), from tables of reversed columns.
struct SobolDim1BytesReversed {
  uint32_t t[4][256]{};
  constexpr SobolDim1BytesReversed() {
    for (int b = 0; b < 4; ++b)
      for (uint32_t x = 0; x < 256; ++x) t[b][x] = reverse_bits32(kSobolDim1Bytes.t[b][x]);
  }
};
inline constexpr SobolDim1BytesReversed kSobolDim1BytesReversed{};
inline constexpr uint32_t sobol1_reversed(uint32_t index) {
  return kSobolDim1BytesReversed.t[0][index & 0xffu] ^ kSobolDim1BytesReversed.t[1][(index >> 8) & 0xffu] ^
         kSobolDim1BytesReversed.t[2][(index >> 16) & 0xffu] ^ kSobolDim1BytesReversed.t[3][index >> 24];
}

// A pseudo-random permutation of [0, n) evaluated at i < n: Burley's shuffling, an Owen scramble of
// the index itself, so that bit j is flipped by a hash of the bits above it. Masked to the k bits of
// [0, 2^k) it is a bijection, and it maps every aligned block of 2^m indices onto another aligned
// block; a block of consecutive Sobol' indices is a digitally shifted (0,m,2)-net, so every
// power-of-two prefix of a pixel's samples stays stratified. Other n cycle-walk (Black & Rogaway
// 2002) until the value falls in [0, n); each step lands there with probability > 1/2.
inline constexpr uint32_t permute_index(uint32_t i, uint32_t n, uint32_t mask, uint32_t seed) {
  do {
    i = owen_scramble(i, seed) & mask;
  } while (i >= n);
  return i;
}
// The same with reverse_bits32(i) given (the sampler reverses the sample index once per sample,
// not once per dimension).
inline constexpr uint32_t permute_index_reversed(uint32_t i, uint32_t reversed_i, uint32_t n, uint32_t mask,
                                                 uint32_t seed) {
  uint32_t j = reverse_bits32(lk_scramble(reversed_i, seed)) & mask;
  return j < n ? j : permute_index(j, n, mask, seed);
}

}  // namespace detail

class Sampler {
 public:
  Sampler(uint32_t seed, uint32_t samples_per_pixel) : seed_(seed), spp_(samples_per_pixel) {
    NYTR_CHECK(samples_per_pixel > 0);
    uint32_t m = samples_per_pixel - 1;
    m |= m >> 1, m |= m >> 2, m |= m >> 4, m |= m >> 8, m |= m >> 16;
    mask_ = m;
  }

  // Begins sample `sample_index` (< samples_per_pixel) of `pixel`; later requests continue from
  // `dimension` (each get_1d takes one dimension, each get_2d two).
  void start(IVec2 pixel, uint32_t sample_index, uint32_t dimension = 0) {
    NYTR_DCHECK(sample_index < spp_);
    if (pixel != pixel_ || !pixel_hash_valid_) {
      uint64_t xy = static_cast<uint32_t>(pixel.x) | (static_cast<uint64_t>(static_cast<uint32_t>(pixel.y)) << 32);
      pixel_hash_ = hash(xy, static_cast<uint64_t>(seed_));
      pixel_hash_valid_ = true;
      cached_dims_ = 0;
      pixel_dim_hash_ = mix_dimension(kPixelDimension);
    }
    pixel_ = pixel;
    index_ = sample_index;
    reversed_index_ = reverse_bits32(sample_index);
    dimension_ = dimension;
  }

  // All values are in [0, 1), never 1.0.
  float get_1d() {
    uint64_t h = dimension_hash(dimension_++);
    uint32_t i = detail::permute_index_reversed(index_, reversed_index_, spp_, mask_, static_cast<uint32_t>(h));
    // owen_scramble(sobol0(i)) = reverse(lk(reverse(reverse(i)))) = reverse(lk(i)).
    return bits_to_unit_float(reverse_bits32(detail::lk_scramble(i, static_cast<uint32_t>(h >> 32))));
  }
  Vec2 get_2d() {
    uint64_t h = dimension_hash(dimension_);
    dimension_ += 2;
    return sample_2d(h);
  }
  // Moves past `n` dimensions without computing them: a path that does not need a value still
  // consumes its dimension, so later bounces keep their dimensions.
  void skip(uint32_t n) { dimension_ += n; }
  // The position inside the pixel. It has a dimension of its own, outside the numbered ones, so it
  // is the same whenever in the sample it is requested and does not shift the other dimensions.
  Vec2 get_pixel_2d() const { return sample_2d(pixel_hash_valid_ ? pixel_dim_hash_ : mix_dimension(kPixelDimension)); }

  uint32_t samples_per_pixel() const { return spp_; }
  uint32_t seed() const { return seed_; }
  // The next dimension that get_1d / get_2d will use.
  uint32_t dimension() const { return dimension_; }

 private:
  static constexpr uint32_t kPixelDimension = 0xffffffffu;

  // One mix per (pixel, dimension): the (seed, pixel) part is hashed once per pixel in start(), and
  // the hashes of the first kCachedDimensions dimensions are kept until the pixel changes (a pixel's
  // samples are usually drawn one after another, so each is mixed once per pixel, not per sample).
  uint64_t mix_dimension(uint32_t dimension) const {
    return mix64(pixel_hash_ ^ (static_cast<uint64_t>(dimension) * 0x9e3779b97f4a7c15ULL + 0x632be59bd9b4e019ULL));
  }
  uint64_t dimension_hash(uint32_t dimension) {
    if (dimension >= kCachedDimensions) return mix_dimension(dimension);
    while (cached_dims_ <= dimension) {
      dim_hash_[cached_dims_] = mix_dimension(cached_dims_);
      ++cached_dims_;
    }
    return dim_hash_[dimension];
  }
  Vec2 sample_2d(uint64_t h) const {
    // A third 32-bit seed from the same hash: one multiply (the high half of h * odd constant).
    uint64_t h2 = (h * 0x2545f4914f6cdd1dULL) >> 32;
    uint32_t i = detail::permute_index_reversed(index_, reversed_index_, spp_, mask_, static_cast<uint32_t>(h));
    return Vec2(
        bits_to_unit_float(reverse_bits32(detail::lk_scramble(i, static_cast<uint32_t>(h >> 32)))),
        bits_to_unit_float(reverse_bits32(detail::lk_scramble(detail::sobol1_reversed(i), static_cast<uint32_t>(h2)))));
  }

  uint32_t seed_ = 0, spp_ = 1, mask_ = 0;
  IVec2 pixel_{0, 0};
  uint64_t pixel_hash_ = 0;
  bool pixel_hash_valid_ = false;
  uint32_t index_ = 0, reversed_index_ = 0, dimension_ = 0;
  static constexpr uint32_t kCachedDimensions = 64;
  uint32_t cached_dims_ = 0;  // dim_hash_[0, cached_dims_) hold the current pixel's hashes
  uint64_t pixel_dim_hash_ = 0;
  uint64_t dim_hash_[kCachedDimensions];
};

}  // namespace nytr::sampling
