// integrators/splat.h — contributions that land on pixels other than the camera sample's own:
// light tracing and bidirectional t = 1 connections, and the per-strategy layers.
//
// Determinism. A tile task collects its splats (Splats); the render owner adds them to one
// SplatImage. The sums are fixed point (2^-24 units in 128-bit integers), so addition is exact
// and associative: the image is the same bits for any thread count, tile size, task order or
// machine, as long as each splat's float value is (and it is: a pure function of the sampler's
// (seed, pixel, sample, dimension)). A splat's value is rounded to 2^-24 (6e-8) once; values whose
// magnitude reaches 2^60 and non-finite ones are not added but counted (dropped()).
//
// Two forms, one result. Once the integrator has told a task's Splats the image's layout
// (set_image), its splats are summed in the task itself, in the same fixed point, into a per-pixel
// image of 64-bit sums (pooled: one per concurrent task, reused across tasks and zeroed where it
// was touched); the task then returns the touched sums, not every splat. A light-tracing tile sends
// splats all over the image, a few to some hundreds per pixel and task: summed where they are made,
// they are neither stored, copied nor read back one by one, and the owner adds one sum per touched
// pixel. The owner's integers are the same (the same rounding of the same values, added exactly),
// so the image is the same bits either way. Without set_image, or when the sums would take more
// than kMaxSumBytes, the splats stay records; a splat whose sum would leave 64 bits is kept as a
// record.
// Units: the film convention of world::Camera's importance: a pixel's value is its camera samples'
// mean plus its splat sum divided by its sample count.
#pragma once

#include <cstddef>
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
// The light breakdown's parts a splat can add to (film::EffectSample, the film's fx.* channels):
// the direct and indirect light split into the diffuse and the glossy/specular response of the
// surface the camera sees.
enum class FxChannel : uint8_t { direct_diffuse = 0, direct_specular = 1, indirect_diffuse = 2, indirect_specular = 3 };

struct SplatGrid;

class Splats {
 public:
  // The largest per-pixel sum image a task keeps (bigger images keep records).
  static constexpr size_t kMaxSumBytes = size_t(64) << 20;

  Splats() = default;
  Splats(Splats&& o) noexcept;
  Splats& operator=(Splats&& o) noexcept;
  Splats(const Splats&) = delete;
  Splats& operator=(const Splats&) = delete;
  ~Splats();

  // The image these splats land on: width x height pixels, `groups` light groups, `layers` extra
  // layers, and with `fx` the four splat parts of the light breakdown (FxChannel). Turns on the
  // summed form (above), from this splat on.
  void set_image(int width, int height, int groups, int layers, bool fx = false);
  // Splat `L` on pixel (x, y), counted in `category`, light group `group` (-1: none) and extra layer
  // `layer` (-1: none; layers are the integrator's, e.g. bdpt's strategies).
  void add(int x, int y, const Color& L, Category category, int group, int layer) {
    push({uint32_t(x),
          uint32_t(y),
          {L.r, L.g, L.b},
          uint8_t(layer >= 0 ? 3 : 1),
          uint8_t(category),
          int16_t(group),
          int16_t(layer)});
  }
  // Adds only to extra layer `layer` (the beauty and its split get the contribution elsewhere).
  void add_layer_only(int x, int y, const Color& L, int layer) {
    push({uint32_t(x), uint32_t(y), {L.r, L.g, L.b}, 2, 0, -1, int16_t(layer)});
  }
  // Adds only to the light breakdown's part `c` (the beauty gets the contribution through add()).
  // Splats summed for an image without fx (set_image) drop it, counted in dropped().
  void add_fx(int x, int y, const Color& L, FxChannel c) {
    push({uint32_t(x), uint32_t(y), {L.r, L.g, L.b}, 4, uint8_t(c), -1, -1});
  }
  // Starts bringing pixel (x, y)'s beauty sums into the cache (summed form; nothing otherwise): an
  // integrator that knows where a splat may land calls it before the work that decides whether it
  // does (a shadow ray), so that adding it does not wait for memory.
  void prefetch(int x, int y) const {
    if (!sums_base_ || uint32_t(x) >= uint32_t(width_) || uint32_t(y) >= uint32_t(height_)) return;
    const int64_t* p = sums_base_ + (size_t(y) * size_t(width_) + size_t(x)) * sums_stride_;
    __builtin_prefetch(p, 1);
    __builtin_prefetch(p + 8, 1);  // the three categories span 72 bytes
  }
  // The number of splats added (records or summed).
  size_t size() const { return count_; }
  bool empty() const { return count_ == 0; }
  // Whether the splats are summed (set_image, or read from a task that summed them).
  bool summed() const { return summed_; }
  void clear();

  // Little-endian bytes: "NYSP", u32 version 3, u64 splat count, u64 dropped count, u64 record
  // count, records (u32 x, u32 y, f32 r g b, u8 flags, u8 category, i16 group, i16 layer), u32
  // width, height, groups, layers, fx (all 0 for records only), u64 sum count, sums (u32 pixel
  // y * width + x, u16 triple: 0-2 emission, direct, indirect, then the groups, then the layers,
  // then with fx the four FxChannels; i64 R G B in 2^-24 units; in increasing (pixel, triple)
  // order), then the xxHash64 of all before. deserialize() validates every field against the image
  // size, group and layer counts and fx, and throws InputError ("splat data", "byte N") on bad bytes.
  std::vector<uint8_t> serialize() const;
  static Splats deserialize(const uint8_t* data, size_t size, int width, int height, int groups, int layers,
                            bool fx = false);

  struct Record {
    uint32_t x, y;
    float L[3];
    uint8_t flags;     // bit 0: beauty and split; bit 1: layer; bit 2 (alone): light breakdown part
    uint8_t category;  // a Category (bit 0), an FxChannel (bit 2)
    int16_t group, layer;
  };
  // The records (in the summed form only the splats whose sums would have left 64 bits).
  const std::vector<Record>& records() const { return records_; }

 private:
  friend class SplatImage;
  struct Sum {
    uint32_t pixel;
    uint16_t triple;
    int64_t v[3];
  };
  void push(const Record& r) {
    ++count_;
    if (grid_)
      sum(r);
    else
      records_.push_back(r);
  }
  void sum(const Record& r);
  // Calls fn(pixel, triple, const int64_t v[3]) for every sum, in increasing (pixel, triple) order.
  template <class F>
  void for_each_sum(F&& fn) const;
  int triples() const { return 3 + groups_ + layers_ + (fx_ ? 4 : 0); }

  std::vector<Record> records_;
  SplatGrid* grid_ = nullptr;           // summed form while splats are added (pooled)
  const int64_t* sums_base_ = nullptr;  // grid_'s sums, and the values per pixel (prefetch)
  size_t sums_stride_ = 0;
  std::vector<Sum> sums_;  // summed form read from bytes
  bool summed_ = false;
  size_t count_ = 0;
  uint64_t dropped_ = 0;  // summed form: splats not added (non-finite, too large, out of the layout)
  int width_ = 0, height_ = 0, groups_ = 0, layers_ = 0;
  bool fx_ = false;
};

class SplatImage {
 public:
  // `fx`: the splats carry the light breakdown's parts (Splats::add_fx), added to the film's
  // effect channels.
  SplatImage(int width, int height, int groups, std::vector<std::string> layers, bool fx = false);
  // Releases the pooled sum images of tasks (Splats::set_image) no task holds: the render is over.
  ~SplatImage();
  SplatImage(const SplatImage&) = delete;
  SplatImage& operator=(const SplatImage&) = delete;
  void add(const Splats& s);
  uint64_t dropped() const { return dropped_; }
  bool empty() const { return sums_.empty(); }
  // Adds the sums to the film's radiance channels (beauty, split, light groups, and the light
  // breakdown's parts with fx) without counting samples (film::Film::add_radiance), so that the
  // resolved value gains sum / sample count.
  void add_to(film::Film& film) const;
  // Extra layer `layer` at pixel (x, y): its sum divided by `samples`.
  Color layer_value(int layer, int x, int y, double samples) const;
  const std::vector<std::string>& layer_names() const { return layers_; }
  // The beauty sum of one pixel (for tests).
  Color beauty_sum(int x, int y) const;

 private:
  size_t fx_offset() const { return 12 + 3 * size_t(groups_) + 3 * layers_.size(); }
  size_t stride() const { return fx_offset() + (fx_ ? 12 : 0); }
  int width_, height_, groups_;
  std::vector<std::string> layers_;
  bool fx_;
  std::vector<__int128> sums_;  // per pixel: beauty, emission, direct, indirect, groups, layers, fx (3 each)
  uint64_t dropped_ = 0;
};

}  // namespace nytr::integrators
