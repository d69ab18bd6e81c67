#include "pbs/texture.h"

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>
#include <mutex>

#include "core/check.h"
#include "core/error.h"
#include "core/log.h"
#include "imageio/imageio.h"
#include "pbs/nodes/aspect.h"
#include "pbs/nodes/blend.h"
#include "pbs/nodes/checker.h"
#include "pbs/nodes/elevation.h"
#include "pbs/nodes/facing_ratio.h"
#include "pbs/nodes/fractal_noise.h"
#include "pbs/nodes/grid.h"
#include "pbs/nodes/image_texture.h"
#include "pbs/nodes/math.h"
#include "pbs/nodes/normal.h"
#include "pbs/nodes/object_id.h"
#include "pbs/nodes/position.h"
#include "pbs/nodes/ramp.h"
#include "pbs/nodes/separate.h"
#include "pbs/nodes/slope.h"
#include "pbs/nodes/uv.h"
#include "pbs/nodes/value_noise.h"
#include "sampling/hash.h"

namespace nytr::pbs {

// ---- noise ----------------------------------------------------------------------------------

namespace {

float lattice(int x, int y, int z, uint32_t seed) {
  uint64_t h = sampling::hash(uint32_t(x), uint32_t(y), uint32_t(z), seed);
  return float(h >> 40) * 0x1p-24f;
}

// Perlin's quintic fade: C2 continuous, zero first and second derivative at the lattice.
float fade(float t) { return t * t * t * (t * (t * 6.f - 15.f) + 10.f); }

float lerp(float a, float b, float t) { return a + (b - a) * t; }

}  // namespace

float value_noise(const Vec3& p, uint32_t seed) {
  float fx = std::floor(p.x), fy = std::floor(p.y), fz = std::floor(p.z);
  // Coordinates beyond ±2^31 wrap (the pattern repeats there); finite input never traps.
  auto cell = [](float f) { return int(int64_t(std::clamp(f, -2.1e9f, 2.1e9f))); };
  int x = cell(fx), y = cell(fy), z = cell(fz);
  float tx = fade(p.x - fx), ty = fade(p.y - fy), tz = fade(p.z - fz);
  float c[2][2][2];
  for (int k = 0; k < 2; ++k)
    for (int j = 0; j < 2; ++j)
      for (int i = 0; i < 2; ++i) c[k][j][i] = lattice(x + i, y + j, z + k, seed);
  float z0 = lerp(lerp(c[0][0][0], c[0][0][1], tx), lerp(c[0][1][0], c[0][1][1], tx), ty);
  float z1 = lerp(lerp(c[1][0][0], c[1][0][1], tx), lerp(c[1][1][0], c[1][1][1], tx), ty);
  return lerp(z0, z1, tz);
}

float fractal_noise(const Vec3& p, float octaves, float lacunarity, float gain, uint32_t seed) {
  octaves = std::clamp(octaves, 1.f, 16.f);
  float sum = 0.f, norm = 0.f, amp = 1.f, freq = 1.f;
  int whole = int(octaves);
  for (int i = 0; i < whole; ++i) {
    sum += amp * value_noise(p * freq, seed + uint32_t(i));
    norm += amp;
    amp *= gain;
    freq *= lacunarity;
  }
  float frac = octaves - float(whole);
  if (frac > 0.f) {  // a fractional last octave fades in, so octaves can be animated smoothly
    sum += frac * amp * value_noise(p * freq, seed + uint32_t(whole));
    norm += frac * amp;
  }
  return norm > 0.f ? sum / norm : 0.f;
}

// ---- colour ramp --------------------------------------------------------------------------------

Color ColorRamp::eval(float t) const {
  NYTR_DCHECK(!positions.empty());
  if (!(t > positions.front())) return colors.front();  // also NaN
  if (t >= positions.back()) return colors.back();
  size_t i = size_t(std::upper_bound(positions.begin(), positions.end(), t) - positions.begin());
  float a = positions[i - 1], b = positions[i];
  float f = b > a ? (t - a) / (b - a) : 1.f;
  switch (interpolation) {
    case Interpolation::constant:
      return colors[i - 1];
    case Interpolation::smooth:
      f = f * f * (3.f - 2.f * f);
      break;
    case Interpolation::linear:
      break;
  }
  return colors[i - 1] * (1.f - f) + colors[i] * f;
}

// ---- image files ----------------------------------------------------------------------------------

struct TextureFiles::Impl {
  std::unique_ptr<imageio::TextureCache> cache;
  struct File {
    std::string path, colorspace, scene_file, where;
    void* handle = nullptr;
    int channels = 3;
    bool srgb = false;
    std::once_flag opened;  // deferred files: opened at their first lookup
  };
  std::vector<std::unique_ptr<File>> files;  // stable addresses: lookups hold no lock
  std::map<std::string, uint32_t> by_key;
  std::mutex mutex;
  bool deferred = false;

  // The image's spec from OpenImageIO (the plugin is loaded with the first image); throws InputError.
  void read_spec(File& f) {
    std::lock_guard<std::mutex> lock(mutex);
    if (!cache) cache = imageio::backend().texture_cache();
    imageio::ImageSpec spec;
    std::string err;
    if (!cache->spec(f.path, &spec, &err))
      throw InputError(f.scene_file, f.where, "cannot read texture '" + f.path + "'" + (err.empty() ? "" : ": " + err));
    if (spec.width <= 0 || spec.height <= 0 || spec.channels <= 0)
      throw InputError(f.scene_file, f.where, "texture '" + f.path + "' has an unusable size");
    if (spec.clamped_texels > 0)
      log::warn(format_location(f.scene_file, f.where,
                                "texture '" + f.path + "': " + std::to_string(spec.clamped_texels) + " of " +
                                    std::to_string(uint64_t(spec.width) * uint64_t(spec.height)) +
                                    " texels are negative or not finite; set to 0"));
    f.handle = cache->handle(f.path);
    f.channels = spec.channels >= 3 ? 3 : 1;
    f.srgb = f.colorspace == "srgb";
    if (f.colorspace == "auto") {
      const std::string& cs = spec.colorspace;
      if (cs.empty())
        f.srgb = !spec.is_float;
      else
        f.srgb = cs == "sRGB" || cs == "srgb" || cs == "srgb_rec709_scene";
    }
  }
};

TextureFiles::TextureFiles() : impl_(std::make_unique<Impl>()) {}

TextureFiles::~TextureFiles() = default;

TextureFiles& TextureFiles::shared() {
  // Never destroyed: OpenImageIO's own statics may be gone by the time ours would be.
  static TextureFiles* files = new TextureFiles;
  return *files;
}

void TextureFiles::defer_opening(bool deferred) { impl_->deferred = deferred; }

uint32_t TextureFiles::open(const std::string& path, const std::string& colorspace, const std::string& file,
                            const std::string& where) {
  if (colorspace != "auto" && colorspace != "srgb" && colorspace != "linear")
    throw InputError(file, where, "colorspace must be auto, srgb or linear (got '" + colorspace + "')");
  std::string key = path + "|" + colorspace;
  {
    std::lock_guard<std::mutex> lock(impl_->mutex);
    if (auto it = impl_->by_key.find(key); it != impl_->by_key.end()) return it->second;
  }
  auto f = std::make_unique<Impl::File>();
  f->path = path;
  f->colorspace = colorspace;
  f->scene_file = file;
  f->where = where;
  if (impl_->deferred) {
    std::error_code ec;
    if (!std::filesystem::is_regular_file(path, ec) || access(path.c_str(), R_OK) != 0)
      throw InputError(file, where, "cannot read texture '" + path + "': no such file, or not readable");
  } else {
    Impl::File& ref = *f;
    std::call_once(ref.opened, [&] { impl_->read_spec(ref); });
  }
  std::lock_guard<std::mutex> lock(impl_->mutex);
  if (auto it = impl_->by_key.find(key); it != impl_->by_key.end()) return it->second;
  uint32_t index = uint32_t(impl_->files.size());
  impl_->files.push_back(std::move(f));
  impl_->by_key[key] = index;
  return index;
}

const std::string& TextureFiles::path(uint32_t image) const { return impl_->files.at(image)->path; }

Color TextureFiles::lookup(uint32_t image, Vec2 uv, Vec2 duv_dx, Vec2 duv_dy, Wrap wrap, TexelFilter filter) const {
  Impl::File& f = *impl_->files[image];
  if (impl_->deferred) {
    // Opened at the first lookup; a file that cannot be read then looks up as black (the deferred
    // mode serves runs that look nothing up: path C's cached re-runs).
    try {
      std::call_once(f.opened, [&] { impl_->read_spec(f); });
    } catch (const Error&) {
    }
    if (!f.handle) return Color(0.f);
  }
  float out[3] = {0.f, 0.f, 0.f};
  // OIIO's t runs down the image; our v runs up (OBJ/glTF convention). The enums' orders are the
  // interface's (imageio.h).
  if (!impl_->cache->texture(f.handle, int(filter), int(wrap), uv.x, 1.f - uv.y, duv_dx.x, -duv_dx.y, duv_dy.x,
                             -duv_dy.y, f.channels, out))
    return Color(0.f);
  Color c = f.channels == 3 ? Color(out[0], out[1], out[2]) : Color(out[0]);
  if (f.srgb)
    for (int i = 0; i < 3; ++i) c[i] = srgb_to_linear(std::max(0.f, c[i]));
  return c;
}

Color TextureFiles::average(uint32_t image) const {
  // A footprint as large as the image selects the coarsest mip level: the image's mean.
  return lookup(image, Vec2(0.5f), Vec2(1.f, 0.f), Vec2(0.f, 1.f), Wrap::periodic);
}

// ---- the program ------------------------------------------------------------------------------------

// One case per op kind, no default: a kind without its node's evaluation does not build
// (-Werror=switch). Each eval_NODE is inlined from nodes/NODE.h.
void TextureProgram::run(const ShadingPoint& sp, Registers& regs) const {
  using namespace texture_eval;
  for (size_t i = 0; i < ops.size(); ++i) {
    const TexOp& op = ops[i];
    Color r(0.f);
    switch (op.kind) {
      case TexOpKind::image:
        r = eval_image_texture(op, sp, regs, *this);
        break;
      case TexOpKind::checker:
        r = eval_checker(op, sp, regs, *this);
        break;
      case TexOpKind::grid:
        r = eval_grid(op, sp, regs, *this);
        break;
      case TexOpKind::value_noise:
        r = eval_value_noise(op, sp, regs, *this);
        break;
      case TexOpKind::fractal_noise:
        r = eval_fractal_noise(op, sp, regs, *this);
        break;
      case TexOpKind::blend:
        r = eval_blend(op, sp, regs, *this);
        break;
      case TexOpKind::math:
        r = eval_math(op, sp, regs, *this);
        break;
      case TexOpKind::ramp:
        r = eval_ramp(op, sp, regs, *this);
        break;
      case TexOpKind::separate:
        r = eval_separate(op, sp, regs, *this);
        break;
      case TexOpKind::uv:
        r = eval_uv(op, sp, regs, *this);
        break;
      case TexOpKind::position:
        r = eval_position(op, sp, regs, *this);
        break;
      case TexOpKind::normal:
        r = eval_normal(op, sp, regs, *this);
        break;
      case TexOpKind::object_id:
        r = eval_object_id(op, sp, regs, *this);
        break;
      case TexOpKind::elevation:
        r = eval_elevation(op, sp, regs, *this);
        break;
      case TexOpKind::slope:
        r = eval_slope(op, sp, regs, *this);
        break;
      case TexOpKind::aspect:
        r = eval_aspect(op, sp, regs, *this);
        break;
      case TexOpKind::facing_ratio:
        r = eval_facing_ratio(op, sp, regs, *this);
        break;
    }
    regs[i] = r;
  }
}

bool TextureProgram::needs_differentials() const {
  for (const TexOp& op : ops)
    if (op.kind == TexOpKind::image) return true;
  return false;
}

bool TextureProgram::needs_object_space() const {
  for (const TexOp& op : ops) {
    switch (op.kind) {
      case TexOpKind::checker:
      case TexOpKind::grid:
      case TexOpKind::value_noise:
      case TexOpKind::fractal_noise:
        if (Coordinates(op.mode) == Coordinates::object) return true;
        break;
      case TexOpKind::position:
      case TexOpKind::normal:
        if (op.mode == 0) return true;
        break;
      case TexOpKind::elevation:
      case TexOpKind::slope:
      case TexOpKind::aspect:
        if (!texture_eval::uses_world(op.mode)) return true;
        break;
      case TexOpKind::image:
      case TexOpKind::blend:
      case TexOpKind::math:
      case TexOpKind::ramp:
      case TexOpKind::separate:
      case TexOpKind::uv:
      case TexOpKind::object_id:
      case TexOpKind::facing_ratio:
        break;
    }
  }
  return false;
}

Color TextureProgram::eval(const TexSlot& s, const ShadingPoint& sp) const {
  if (s.is_constant()) return s.value;
  Registers regs;
  run(sp, regs);
  return regs[size_t(s.reg)];
}

}  // namespace nytr::pbs
