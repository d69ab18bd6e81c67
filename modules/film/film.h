// film/film.h — the multi-channel frame buffer and its OpenEXR layout (DESIGN.md §5).
//
// A Film accumulates, per pixel, the sums of everything a camera sample produced (beauty, alpha,
// emission/direct/indirect, light groups, primary-hit data, object and material coverage) with a
// box filter one pixel wide (DESIGN.md §8: each sample lands in its own pixel). Sums are kept in
// double so a pixel with millions of samples stays exact to float precision; resolved values are the
// means. Pixel coordinates are always those of the full image, also in a tile.
//
// Tiles: Film::tile() makes an independent, empty buffer over a rectangle of the image; a tile task
// renders into it, serialize()s it (it may run on another machine), and the owner merge_tile()s it.
// Merging disjoint tiles into an empty film gives the same bits as accumulating directly, because
// every sum starts from zero and per-pixel coverage lists are kept in a canonical order (by id).
//
// Threads: different pixels may be written concurrently; one pixel's samples must arrive in a fixed
// order (sample-index order) so the image is deterministic.
//
// Memory: 8 bytes per accumulated value (23 + 3 per light group + 18 with effect channels) plus two 8-byte counts and
// two 24-byte coverage lists per pixel (two entries inline, heap only for pixels that see more objects). 1920x1080
// without light groups is about 0.5 GB; each light group adds 50 MB.
#pragma once

#include <cstddef>
#include <cstdint>
#include <map>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

#include "core/math.h"

namespace nytr::film {

struct FilmLayout {
  int width = 0, height = 0;
  // Light-group names: non-empty, unique, without '.' (they become EXR layers light.<group>).
  std::vector<std::string> light_groups;
  // The light breakdown path C's effector reads (modules/effector/README.md): fx.direct_diffuse,
  // fx.direct_specular, fx.indirect_diffuse, fx.indirect_specular, fx.unshadowed, fx.albedo.
  bool effect_channels = false;
};

// The light breakdown of one camera sample at its primary hit (film layouts with effect_channels):
// radiance split by the lobes of the first surface (diffuse vs glossy/specular) and by scattering
// count; direct_* + indirect_* == direct + indirect. `unshadowed` is the direct light without
// shadow rays, `diffuse_albedo` the view response's diffuse reflectance (primary-hit data).
struct EffectSample {
  Color direct_diffuse{0.f}, direct_specular{0.f}, indirect_diffuse{0.f}, indirect_specular{0.f};
  Color unshadowed{0.f}, diffuse_albedo{0.f};
};

// What one camera sample produced; filled by the integrator.
struct SampleRecord {
  Color L{0.f};                                     // beauty radiance
  float alpha = 0.f;                                // 1 if the camera ray hit a surface, 0 if it escaped
  Color emission{0.f}, direct{0.f}, indirect{0.f};  // direct + indirect + emission == L
  const Color* light_groups = nullptr;              // layout().light_groups.size() entries summing to L; nullptr = none
  bool hit = false;                                 // the primary-hit data below is valid only when hit
  float depth = 0.f;
  Vec3 P{0.f}, N{0.f};
  Color albedo{0.f};
  uint32_t object_id = 0, material_id = 0;  // indices into the name lists given to write_exr
  const EffectSample* fx = nullptr;         // layouts with effect_channels: the breakdown (nullptr = zero)
};

// Half-open pixel rectangle [x0, x1) x [y0, y1) in full-image coordinates.
struct PixelRect {
  int x0 = 0, y0 = 0, x1 = 0, y1 = 0;
  int width() const { return x1 - x0; }
  int height() const { return y1 - y0; }
  bool contains(int x, int y) const { return x >= x0 && x < x1 && y >= y0 && y < y1; }
  bool operator==(const PixelRect&) const = default;
};

// Id written to IndexOB.X / IndexMA.X where no sample hit anything.
inline constexpr uint32_t kBackgroundId = 0xFFFFFFFFu;

struct EffectFrame;  // film/effect_frame.h

class Film {
 public:
  // The whole image. Throws UsageError for an invalid layout (size not positive or above 65536,
  // bad light-group names).
  explicit Film(const FilmLayout& layout);
  // An empty tile of the image: rect must lie inside the layout's image (NYTR_CHECK).
  Film(const FilmLayout& layout, const PixelRect& rect);
  Film(const Film& other);
  Film(Film&&) noexcept;
  Film& operator=(const Film& other);
  Film& operator=(Film&&) noexcept;
  ~Film();

  const FilmLayout& layout() const { return layout_; }
  // The pixels this buffer holds: the whole image, or a tile's rectangle.
  const PixelRect& rect() const { return rect_; }

  // Adds one sample to pixel (x, y), which must lie inside rect() (NYTR_CHECK).
  void add_sample(int x, int y, const SampleRecord& s);
  // Adds the radiance channels of `s` (L, emission, direct, indirect, light groups, and the light
  // breakdown's direct and indirect parts when the layout has effect channels) to pixel (x, y)
  // without counting a sample: splats of light paths (integrators/splat.h), which the pixel's mean
  // then divides by its own sample count.
  void add_radiance(int x, int y, const SampleRecord& s);

  // An empty film over [x0, x1) x [y0, y1) (inside rect(), not empty; NYTR_CHECK), same layout.
  Film tile(int x0, int y0, int x1, int y1) const;
  // Self-describing little-endian bytes with a checksum; deserialize() validates everything and
  // throws InputError ("film data", "byte N", ...) on bad bytes.
  std::vector<uint8_t> serialize() const;
  static Film deserialize(const uint8_t* data, size_t size);
  // Adds a tile's sums into this film. Throws RuntimeError if the tile's layout differs or its
  // rectangle is not inside rect().
  void merge_tile(const Film& tile);

  // Resolved values. Radiance channels are means over all samples of the pixel (0 without samples);
  // primary-hit channels are means over the samples that hit (depth +inf, others 0 if none hit).
  Color beauty(int x, int y) const;
  float alpha(int x, int y) const;
  float depth(int x, int y) const;
  // "beauty", "alpha", "emission", "direct", "indirect", "albedo", "P", "N", "depth",
  // "light.<group>", and with effect channels "fx.direct_diffuse", "fx.direct_specular",
  // "fx.indirect_diffuse", "fx.indirect_specular", "fx.unshadowed", "fx.albedo"; scalars are
  // repeated in the three components. Throws UsageError naming the
  // valid channels for an unknown name.
  Color channel(std::string_view name, int x, int y) const;
  uint64_t sample_count(int x, int y) const;
  uint64_t hit_count(int x, int y) const;

  // Coverage of one id: the fraction of the pixel's samples whose primary hit had that id.
  struct Coverage {
    uint32_t id;
    float coverage;
  };
  // Ids seen in the pixel, most coverage first, ties to the smaller id.
  std::vector<Coverage> object_coverage(int x, int y) const;
  std::vector<Coverage> material_coverage(int x, int y) const;
  // The id covering most of the pixel (escaped samples count for kBackgroundId; ties go to the
  // smaller id, so to an object when it covers as much as the background).
  uint32_t object_id(int x, int y) const;
  uint32_t material_id(int x, int y) const;

  struct Attribute {
    std::string name;
    std::variant<std::string, double, int> value;
  };
  // A single-part scanline OpenEXR file of rect() (formats/frame/SPEC.md), ZIP-compressed (with
  // effect_channels uncompressed, for path C's reads), all channels float except the UINT ids:
  //   R G B A; depth.Z; P.X P.Y P.Z; N.X N.Y N.Z; albedo.R/G/B; IndexOB.X IndexMA.X;
  //   direct.R/G/B; indirect.R/G/B; emission.R/G/B; light.<group>.R/G/B; fx.<part>.R/G/B;
  //   CryptoObject00..02.R/G/B/A and CryptoMaterial00..02.R/G/B/A (6 ranks of (id, coverage)),
  // with the Cryptomatte header keys cryptomatte/<key>/{name,hash,conversion,manifest}, the
  // attributes, and nytr/object_names and nytr/material_names (JSON arrays). An id without a name
  // in the list (id >= size) is named "object<id>" / "material<id>". Written through AtomicOutput;
  // OutputError on failure, UsageError for an attribute name OpenEXR reserves.
  void write_exr(const std::string& path, const std::vector<std::string>& object_names,
                 const std::vector<std::string>& material_names, const std::vector<Attribute>& attributes) const;
  // What the effector reads (film/effect_frame.h), resolved as write_exr resolves it; the film
  // must have effect_channels (NYTR_CHECK). write_exr stores exactly this as the effect part.
  EffectFrame effect_frame() const;
  // 8-bit RGB PNG of the beauty through preview_transform (default: clamped to [0, 1]), sRGB
  // transfer curve, rounded; alpha ignored.
  void write_png(const std::string& path) const;

  // Resolved RGB layers an integrator adds beside the standard ones (bdpt's per-strategy images),
  // written by write_exr as <name>.R/G/B: `pixels` holds names.size() planes of rect() in row order.
  // Owned by the whole-image film only: neither serialised nor merged.
  void set_extra_layers(std::vector<std::string> names, std::vector<Color> pixels);
  const std::vector<std::string>& extra_layer_names() const { return extra_names_; }

 private:
  class IdList;  // sorted small list of (id, sample count), defined in film_internal.h
  size_t index(int x, int y) const;
  const double* sums(int x, int y) const;

  FilmLayout layout_;
  PixelRect rect_;
  size_t stride_ = 0;             // doubles per pixel
  std::vector<double> sums_;      // rect_ pixels x stride_
  std::vector<uint64_t> counts_;  // per pixel: samples, samples that hit
  std::vector<IdList> objects_, materials_;
  std::vector<std::string> extra_names_;
  std::vector<Color> extra_pixels_;
};

// An OpenEXR file read back: every channel as float (HALF widened, UINT converted, exactly below
// 2^24), UINT channels also as uint32, and the header attributes as strings (numbers printed so
// they read back exactly). Pixels row by row from the top of the data window.
struct ExrImage {
  int width = 0, height = 0;
  std::map<std::string, std::vector<float>> channels;
  std::map<std::string, std::vector<uint32_t>> uint_channels;
  std::map<std::string, std::string> attributes;
  // The file's part names, when it has several (channels and attributes are part 0's).
  std::vector<std::string> parts;
};
// Throws InputError naming the file on failure.
ExrImage read_exr(const std::string& path);

// An OpenEXR file's headers without its pixels (what nytr-info prints, and the size of a frame):
// part 0's size, channels and attributes (as ExrImage has them), and the part names. Reads a few
// kilobytes whatever the file's size. Throws InputError naming the file on failure.
struct ExrHeader {
  int width = 0, height = 0;
  std::vector<std::string> channels, uint_channels;  // sorted; uint_channels: those of type UINT
  std::map<std::string, std::string> attributes;
  std::vector<std::string> parts;  // when the file has named parts
};
ExrHeader read_exr_header(const std::string& path);

// How PNG previews turn linear light into display values: times 2^exposure (EV), then the view
// transform. `standard` is the plain sRGB curve clamped at 1 (the default: a preview equals the
// EXR's beauty where it is within [0, 1]); `filmic` is an AgX-like curve, a log2 encoding of
// [-10, +6.5] EV about middle grey and a sigmoid over it, after a slight desaturation towards the
// pixel's mean, so highlights roll off to white instead of clipping to a hue (docs/RENDERING.md).
// One setting per process (the tools' --exposure and --view); every EXR written records it in the
// attribute nytr/preview ("standard, exposure 0 EV").
enum class ViewTransform { standard, filmic };
struct PreviewSettings {
  float exposure = 0.f;
  ViewTransform view = ViewTransform::standard;
};
void set_preview_settings(const PreviewSettings& settings);
PreviewSettings preview_settings();
// "standard" / "filmic"; parse_view_transform throws UsageError naming the valid ones.
std::string to_string(ViewTransform view);
ViewTransform parse_view_transform(const std::string& name);
// The text of nytr/preview for these settings.
std::string preview_description(const PreviewSettings& settings);
// The linear value the preview encodes with srgb8 (so that standard is the identity at EV 0).
Color preview_transform(Color linear, const PreviewSettings& settings);

// The 8-bit code of a linear value in previews: clamped to [0, 1], the IEC 61966-2-1 sRGB transfer
// curve, rounded to nearest (NaN gives 0). Table-driven, equal to the formula for every float.
uint8_t srgb8(float linear);

// Cryptomatte (Psyop Cryptomatte specification 1.1.0): MurmurHash3_x86_32 of the name, seed 0 ...
uint32_t cryptomatte_hash(std::string_view name);
// ... its float form (a bit copy with the exponent clamped to [1, 254], so never denormal, inf or
// NaN), the value stored in the pixels ...
float cryptomatte_id_float(uint32_t hash);
// ... the 8 hex digits of that float's bits, the manifest's value for the name ...
std::string cryptomatte_manifest_hex(uint32_t hash);
// ... and the metadata key of a layer: the first 7 hex digits of the hash of its name.
std::string cryptomatte_layer_key(std::string_view layer_name);

}  // namespace nytr::film
