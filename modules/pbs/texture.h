// pbs/texture.h — texture nodes compiled into straight-line register code.
//
// Texture nodes are pure functions of the shading point (DESIGN.md §2). At load, every texture
// node a material reads is compiled into one TexOp of the material's TextureProgram, in dependency
// order; op i writes register i. A parameter is a TexSlot: a constant, or the register of the node
// it is connected to. At a hit the program runs once (run()) and every slot is a register read:
// one switch per op, no allocation, no recursion per bounce; the only indirect call is an image
// texture's lookup, which goes through OpenImageIO's texture system behind the imageio interface
// (a virtual call per lookup). A material without texture nodes has an empty program and pays
// nothing.
//
// Image textures go through OpenImageIO's TextureSystem (mip-mapped, filtered by the ray
// footprint: ShadingPoint::duv_dx / duv_dy); its headers stay in texture.cpp.
#pragma once

#include <array>
#include <memory>
#include <string>
#include <vector>

#include "core/math.h"
#include "imageio/image.h"

namespace nytr::pbs {

// What texture nodes may read about the shading point. The integrator fills what the material's
// program needs (CompiledMaterial::needs_differentials() and needs_object_space()); the rest keeps
// its defaults.
struct ShadingPoint {
  Vec3 P{0.f};            // world position
  Vec3 N{0.f, 0.f, 1.f};  // shading normal (world, unit)
  Vec2 uv{0.f};
  uint32_t object_id = 0;
  Vec3 wo{0.f, 0.f, 1.f};         // towards the viewer (world, unit): facing ratio
  Vec3 P_object{0.f};             // object-space position (heightmaps: x east, y north, z up, metres)
  Vec3 N_object{0.f, 0.f, 1.f};   // object-space shading normal (unit)
  Vec3 dpdu{0.f}, dpdv{0.f};      // world-space surface derivatives with respect to uv (0: unknown)
  Vec2 duv_dx{0.f}, duv_dy{0.f};  // uv footprint of the ray: its two axes (0: point sampling)
};

// A parameter: a constant, or the register written by the op of the connected node.
struct TexSlot {
  Color value{0.f};
  int32_t reg = -1;
  bool is_constant() const { return reg < 0; }
};

enum class TexOpKind : uint8_t {
  image,
  checker,
  grid,
  value_noise,
  fractal_noise,
  blend,
  math,
  ramp,
  separate,
  uv,
  position,
  normal,
  object_id,
  elevation,
  slope,
  aspect,
  facing_ratio,
};

// Sub-operations of `math`.
enum class MathOp : uint8_t { add, subtract, multiply, divide, power, minimum, maximum, clamp, remap, abs, one_minus };
// Where procedural patterns are evaluated.
enum class Coordinates : uint8_t { uv, world, object };
// Image wrap modes (as OpenImageIO's).
enum class Wrap : uint8_t { periodic, clamp, black, mirror };
enum class Interpolation : uint8_t { linear, constant, smooth };
// Image texel interpolation (as OpenImageIO's).
enum class TexelFilter : uint8_t { smartcubic, cubic, linear, closest };

struct TexOp {
  TexOpKind kind;
  uint8_t mode = 0;   // MathOp, Coordinates, Wrap, channel or axis, by kind
  uint8_t mode2 = 0;  // image: TexelFilter
  std::array<TexSlot, 6> in{};
  std::array<float, 4> p{};  // constant parameters, by kind
  uint32_t data = 0;         // image or ramp index
};

struct ColorRamp {
  std::vector<float> positions;  // ascending
  std::vector<Color> colors;
  Interpolation interpolation = Interpolation::linear;
  Color eval(float t) const;
};

// Image files shared by all materials of a world, looked up through one OpenImageIO TextureSystem.
class TextureFiles {
 public:
  TextureFiles();
  ~TextureFiles();
  TextureFiles(const TextureFiles&) = delete;
  TextureFiles& operator=(const TextureFiles&) = delete;

  // Deferred opening: open() only checks that the file is there and readable, and OpenImageIO reads
  // it at its first lookup (a file that fails then looks up black). For runs that load a world but
  // look no texture up — path C's cached re-runs — so that they need not load OpenImageIO at all.
  // Set before the first open().
  void defer_opening(bool deferred);
  // Opens (or reuses) an image; throws InputError(file, where, ...) if it cannot be read.
  // `colorspace`: auto (8/16-bit files sRGB unless the file says linear; float files linear) | srgb | linear.
  uint32_t open(const std::string& path, const std::string& colorspace, const std::string& file,
                const std::string& where);
  // Filtered lookup at uv (v = 0 at the image's bottom) with the footprint's two uv axes.
  Color lookup(uint32_t image, Vec2 uv, Vec2 duv_dx, Vec2 duv_dy, Wrap wrap,
               TexelFilter filter = TexelFilter::smartcubic) const;
  // The average colour of the whole image (its coarsest mip level).
  Color average(uint32_t image) const;
  const std::string& path(uint32_t image) const;
  // The process-wide instance (one cache for the whole render).
  static TextureFiles& shared();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

class TextureProgram {
 public:
  static constexpr int kMaxOps = 64;
  using Registers = std::array<Color, kMaxOps>;

  std::vector<TexOp> ops;
  std::vector<ColorRamp> ramps;
  const TextureFiles* files = nullptr;

  bool empty() const { return ops.empty(); }
  // Evaluates every op into `regs` (registers 0 .. ops.size()-1).
  void run(const ShadingPoint& sp, Registers& regs) const;
  static Color get(const TexSlot& s, const Registers& regs) { return s.reg < 0 ? s.value : regs[size_t(s.reg)]; }
  // What the program reads from the shading point, so integrators compute only that.
  bool needs_differentials() const;
  bool needs_object_space() const;
  // Evaluates one slot at `sp` (runs the program when the slot is not constant). For tests and
  // for load-time estimates; the path loop uses run() once per hit.
  Color eval(const TexSlot& s, const ShadingPoint& sp) const;
};

// The sRGB transfer curve decoded (imageio/image.h).
using imageio::srgb_to_linear;

// Value noise: a smooth (quintic-interpolated) function of 3D position with values in [0, 1], equal
// to a hash of the lattice point at every integer lattice point (Perlin 2002's fade, value lattice).
float value_noise(const Vec3& p, uint32_t seed);
// Fractal (fBm) sum of value noise: octaves (possibly fractional), each `lacunarity` times the
// frequency and `gain` times the amplitude of the last, normalised to [0, 1].
float fractal_noise(const Vec3& p, float octaves, float lacunarity, float gain, uint32_t seed);

}  // namespace nytr::pbs
