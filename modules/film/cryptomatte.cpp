// Cryptomatte ids (Friedman & Jones, "Fully Automatic ID Mattes with Support for Motion Blur and
// Transparency", SIGGRAPH 2015 poster; Cryptomatte specification 1.1.0).
#include <cstdio>
#include <cstring>

#include "film/film.h"

namespace nytr::film {

namespace {
inline uint32_t rotl32(uint32_t x, int r) { return (x << r) | (x >> (32 - r)); }

// MurmurHash3 finalization mix: forces every bit of the state to avalanche.
inline uint32_t fmix32(uint32_t h) {
  h ^= h >> 16;
  h *= 0x85ebca6bu;
  h ^= h >> 13;
  h *= 0xc2b2ae35u;
  h ^= h >> 16;
  return h;
}
}  // namespace

// MurmurHash3_x86_32 (Austin Appleby, public domain algorithm), seed 0: 4-byte little-endian
// blocks, then the 1-3 byte tail, then the length and the finalizer.
uint32_t cryptomatte_hash(std::string_view name) {
  constexpr uint32_t c1 = 0xcc9e2d51u, c2 = 0x1b873593u;
  const auto* data = reinterpret_cast<const uint8_t*>(name.data());
  const size_t len = name.size();
  uint32_t h = 0;
  size_t blocks = len / 4;
  for (size_t i = 0; i < blocks; ++i) {
    const uint8_t* p = data + 4 * i;
    uint32_t k = uint32_t(p[0]) | uint32_t(p[1]) << 8 | uint32_t(p[2]) << 16 | uint32_t(p[3]) << 24;
    k *= c1;
    k = rotl32(k, 15);
    k *= c2;
    h ^= k;
    h = rotl32(h, 13);
    h = h * 5 + 0xe6546b64u;
  }
  const uint8_t* tail = data + 4 * blocks;
  uint32_t k = 0;
  switch (len & 3) {
    case 3:
      k ^= uint32_t(tail[2]) << 16;
      [[fallthrough]];
    case 2:
      k ^= uint32_t(tail[1]) << 8;
      [[fallthrough]];
    case 1:
      k ^= tail[0];
      k *= c1;
      k = rotl32(k, 15);
      k *= c2;
      h ^= k;
  }
  h ^= uint32_t(len);
  return fmix32(h);
}

// The specification's uint32_to_float32 conversion: the bits are kept, except that an exponent of
// 0 (zero/denormal) becomes 1 and 255 (inf/NaN) becomes 254, so every id is a normal float.
float cryptomatte_id_float(uint32_t hash) {
  uint32_t exponent = (hash >> 23) & 0xffu;
  exponent = exponent < 1 ? 1 : (exponent > 254 ? 254 : exponent);
  uint32_t bits = (hash & 0x807fffffu) | (exponent << 23);
  float f;
  std::memcpy(&f, &bits, 4);
  return f;
}

std::string cryptomatte_manifest_hex(uint32_t hash) {
  float f = cryptomatte_id_float(hash);
  uint32_t bits;
  std::memcpy(&bits, &f, 4);
  char buf[9];
  std::snprintf(buf, sizeof buf, "%08x", bits);
  return buf;
}

std::string cryptomatte_layer_key(std::string_view layer_name) {
  char buf[9];
  std::snprintf(buf, sizeof buf, "%08x", cryptomatte_hash(layer_name));
  return std::string(buf, 7);
}

}  // namespace nytr::film
