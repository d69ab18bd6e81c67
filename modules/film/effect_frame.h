// film/effect_frame.h — what the effector reads from a physical frame (path C), in a form that loads
// in a fraction of a second (formats/frame/SPEC.md).
//
// A nytr-render frame with film.effect_channels is one uncompressed OpenEXR part (Blender's
// compositor crashes on multi-part files) holding every channel of DESIGN.md §5 and the light
// breakdown (fx.*). read_effect_frame reads only what the effect nodes and the outline need, per
// pixel, into EffectPixel: the beauty, alpha, depth, P and the majority ids at full precision, N,
// emission, the breakdown and the light groups as half floats. Reading it is a copy, not a
// decompression.
//
// Film::effect_frame() builds the same record from an in-memory film (path C live), so the live and
// the cached paths see the same bits.
#pragma once

#include <algorithm>
#include <bit>
#include <cstdint>
#include <map>
#include <memory>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include "core/big_buffer.h"
#include "core/math.h"
#include "film/film.h"

namespace nytr::film {

// IEEE 754 binary16 <-> binary32. half_to_float is exact for every half (subnormals, inf, NaN);
// float_to_half rounds to nearest even (overflow to inf), as OpenEXR's half does.
inline float half_to_float(uint16_t h) {
  const uint32_t sign = uint32_t(h & 0x8000u) << 16, em = h & 0x7fffu;
  if (em >= 0x7c00u) return std::bit_cast<float>(sign | 0x7f800000u | (em & 0x3ffu) << 13);
  // Exponent and mantissa in place, rebiased from 15 to 127 by a power-of-two product (exact, also
  // for subnormal halves).
  return std::bit_cast<float>(sign | std::bit_cast<uint32_t>(std::bit_cast<float>(em << 13) * 0x1p112f));
}
uint16_t float_to_half(float f);

// One pixel of the effect part. The field order is the file's channel order below.
struct EffectPixel {
  float rgb[3];                     // R G B: the beauty
  float alpha;                      // A
  float depth;                      // depth.Z (+inf where no sample hit)
  float P[3];                       // P.X/Y/Z
  uint32_t object_id, material_id;  // IndexOB.X, IndexMA.X: the majority ids (kBackgroundId: none)
  uint16_t N[3];                    // N.X/Y/Z (half)
  uint16_t emission[3];             // emission.R/G/B (half)
  uint16_t fx[6][3];                // fx.direct_diffuse ... fx.albedo .R/G/B (half), in kEffectLayers order
};

// The fx layers, in EffectPixel::fx order.
inline constexpr const char* kEffectLayers[6] = {"fx.direct_diffuse",    "fx.direct_specular", "fx.indirect_diffuse",
                                                 "fx.indirect_specular", "fx.unshadowed",      "fx.albedo"};
// The effect part's name in an older, two-part frame.
inline constexpr const char* kEffectPartName = "nytr.effect";

// The record's arrays: memory of their own, or a view of a file mapped copy-on-write (the effect
// sidecar, read in place: writing an element changes this process's copy, never the file). A copy is
// always one of its own; resize() drops a view for memory of its own.
template <class T>
class FrameArray {
 public:
  FrameArray() = default;
  FrameArray(const FrameArray& o) : own_(o.begin(), o.end()) { point_at_own(); }
  FrameArray(FrameArray&& o) noexcept { *this = std::move(o); }
  FrameArray& operator=(const FrameArray& o) {
    if (this != &o) {
      BigVector<T> copy(o.begin(), o.end());
      own_.swap(copy);
      mapping_.reset();
      point_at_own();
    }
    return *this;
  }
  FrameArray& operator=(FrameArray&& o) noexcept {
    own_ = std::move(o.own_);
    mapping_ = std::move(o.mapping_);
    data_ = o.data_;
    size_ = o.size_;
    o.data_ = nullptr;
    o.size_ = 0;
    return *this;
  }

  void resize(size_t n) {
    if (mapping_) {
      BigVector<T> copy(begin(), begin() + std::min(n, size_));
      own_.swap(copy);
      mapping_.reset();
    }
    own_.resize(n);
    point_at_own();
  }
  // Views `n` elements at `data`, kept valid by `mapping` (which unmaps when the last holder goes).
  void view(std::shared_ptr<void> mapping, T* data, size_t n) {
    own_ = BigVector<T>();
    mapping_ = std::move(mapping);
    data_ = data;
    size_ = n;
  }
  bool is_view() const { return mapping_ != nullptr; }

  size_t size() const { return size_; }
  bool empty() const { return size_ == 0; }
  T* data() { return data_; }
  const T* data() const { return data_; }
  T& operator[](size_t i) { return data_[i]; }
  const T& operator[](size_t i) const { return data_[i]; }
  T* begin() { return data_; }
  T* end() { return data_ + size_; }
  const T* begin() const { return data_; }
  const T* end() const { return data_ + size_; }
  friend bool operator==(const FrameArray& a, const FrameArray& b) {
    return a.size_ == b.size_ && std::equal(a.begin(), a.end(), b.begin());
  }

 private:
  void point_at_own() {
    data_ = own_.data();
    size_ = own_.size();
  }
  BigVector<T> own_;
  std::shared_ptr<void> mapping_;
  T* data_ = nullptr;
  size_t size_ = 0;
};

struct EffectFrame {
  int width = 0, height = 0;
  // The frame's header attributes (part 0), as read_exr gives them.
  std::map<std::string, std::string> attributes;
  // False only for a frame read from a plain EXR without fx.* channels (then fx is zero).
  bool has_breakdown = false;
  std::vector<std::string> light_groups;
  FrameArray<EffectPixel> pixels;  // row by row from the top of the data window
  FrameArray<uint16_t> groups;     // per pixel, light_groups.size() x R G B halves

  Color rgb(size_t i) const { return Color(pixels[i].rgb[0], pixels[i].rgb[1], pixels[i].rgb[2]); }
  static Color color(const uint16_t* h) { return Color(half_to_float(h[0]), half_to_float(h[1]), half_to_float(h[2])); }
  Color group(size_t i, size_t g) const { return color(&groups[(i * light_groups.size() + g) * 3]); }
};

// Reads a frame's effect record: from the frame's channels of those names (a single-part frame, as
// nytr writes them), or from part "nytr.effect" of an older two-part frame. Throws InputError naming
// the file and the channel: not an OpenEXR file, a channel missing or of the wrong type (fx.*
// missing is not an error: has_breakdown = false), parts of different sizes, sizes no frame has.
//
// A frame with the breakdown has an effect sidecar beside it (effect_sidecar_path; written by
// Film::write_exr, formats/frame/SPEC.md): the same record as raw bytes, bound to the frame by the
// token in its header attribute nytr/effect_sidecar. read_effect_frame copies it when it belongs to
// the frame (token, size, light groups, length) and else reads the frame's channels, with a
// warning naming the refused sidecar; a stale sidecar is never used.
EffectFrame read_effect_frame(const std::string& path);

// The effect sidecar of a frame: `frame_path` + ".nyfx".
std::string effect_sidecar_path(const std::string& frame_path);

// The lean outputs of path C. A one-part, uncompressed OpenEXR file of R G B A (float) from
// `rgba` (width x height x 4, row-major from the top) with the attributes (the rules of
// Film::write_exr: UsageError for reserved or repeated names), written through AtomicOutput;
// OutputError on failure.
void write_rgba_exr(const std::string& path, int width, int height, std::span<const float> rgba,
                    const std::vector<Film::Attribute>& attributes);
// 8-bit RGB PNG of `rgba`'s colour: clamped to [0, 1], sRGB transfer curve, rounded.
void write_rgba_png(const std::string& path, int width, int height, std::span<const float> rgba);

}  // namespace nytr::film
