// integrators/splat.h — contributions that land on pixels other than the camera sample's own:
// light tracing and bidirectional t = 1 connections, and the per-strategy layers.
//
// Determinism. A tile task collects its splats as records (Splats); the render owner adds them to
// one SplatImage. The sums are fixed point (2^-24 units in 128-bit integers), so addition is exact
// and associative: the image is the same bits for any thread count, tile size, task order or
// machine, as long as each splat's float value is (and it is: a pure function of the sampler's
// (seed, pixel, sample, dimension)). A splat's value is rounded to 2^-24 (6e-8) once; values whose
// magnitude reaches 2^60 and non-finite ones are not added but counted (dropped()).
//
// Units: the film convention of world::Camera's importance: a pixel's value is its camera samples'
// mean plus its splat sum divided by its sample count.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "core/math.h"

namespace nytr::film {
class Film;
}

namespace nytr::integrators {

// Radiance categories of the film's split (film::SampleRecord): emission seen directly, direct
// (one scattering), indirect (more).
enum class Category : uint8_t { emission = 0, direct = 1, indirect = 2 };

class Splats {
 public:
  // Splat `L` on pixel (x, y), counted in `category`, light group `group` (-1: none) and extra layer
  // `layer` (-1: none; layers are the integrator's, e.g. bdpt's strategies).
  void add(int x, int y, const Color& L, Category category, int group, int layer);
  // Adds only to extra layer `layer` (the beauty and its split get the contribution elsewhere).
  void add_layer_only(int x, int y, const Color& L, int layer);
  size_t size() const { return records_.size(); }
  bool empty() const { return records_.empty(); }
  void clear() { records_.clear(); }

  // Little-endian bytes: "NYSP", u32 version 1, u64 record count, records (u32 x, u32 y, f32 r g b,
  // u8 flags, u8 category, i16 group, i16 layer). deserialize() validates every field against the
  // image size, group and layer counts and throws InputError ("splat data", "byte N") on bad bytes.
  std::vector<uint8_t> serialize() const;
  static Splats deserialize(const uint8_t* data, size_t size, int width, int height, int groups, int layers);

  struct Record {
    uint32_t x, y;
    float L[3];
    uint8_t flags;  // bit 0: beauty and split; bit 1: layer
    uint8_t category;
    int16_t group, layer;
  };
  const std::vector<Record>& records() const { return records_; }

 private:
  std::vector<Record> records_;
};

class SplatImage {
 public:
  SplatImage(int width, int height, int groups, std::vector<std::string> layers);
  void add(const Splats& s);
  uint64_t dropped() const { return dropped_; }
  bool empty() const { return sums_.empty(); }
  // Adds the sums to the film's radiance channels (beauty, split, light groups) without counting
  // samples (film::Film::add_radiance), so that the resolved value gains sum / sample count.
  void add_to(film::Film& film) const;
  // Extra layer `layer` at pixel (x, y): its sum divided by `samples`.
  Color layer_value(int layer, int x, int y, double samples) const;
  const std::vector<std::string>& layer_names() const { return layers_; }
  // The beauty sum of one pixel (for tests).
  Color beauty_sum(int x, int y) const;

 private:
  size_t stride() const { return 12 + 3 * size_t(groups_) + 3 * layers_.size(); }
  int width_, height_, groups_;
  std::vector<std::string> layers_;
  std::vector<__int128> sums_;  // per pixel: beauty, emission, direct, indirect, groups, layers (3 each)
  uint64_t dropped_ = 0;
};

}  // namespace nytr::integrators
