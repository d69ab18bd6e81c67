// pbs/material.h — a shade tree compiled for the path loop.
//
// At load, a material's light-integration part is flattened into a short list of weighted terms
// (add and mix distribute over their inputs) whose parameters are texture slots: a constant or an
// index into the material's texture array. At a hit, build_bsdf() evaluates the slots and fills a
// BSDF value; there is no virtual call and no allocation per bounce.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "core/math.h"
#include "pbs/bsdf.h"

namespace nytr::pbs {

// What texture nodes may read about the shading point.
struct ShadingPoint {
  Vec3 P{0.f};   // world position
  Vec3 N{0.f};   // shading normal
  Vec2 uv{0.f};
  uint32_t object_id = 0;
};

// A float RGB image held in memory, bilinear and repeating (uv (0,0) = bottom-left).
struct Image {
  int width = 0, height = 0;
  std::vector<float> rgb;  // linear, row 0 = top
  std::string path;
  Color lookup(Vec2 uv) const;
  Color average() const;
};

struct Texture {
  enum class Kind : uint8_t { image } kind = Kind::image;
  std::shared_ptr<const Image> image;
  Color scale{1.f};
  Color eval(const ShadingPoint& sp) const;
};

struct TexSlot {
  Color value{0.f};
  int32_t texture = -1;  // index into CompiledMaterial::textures, or -1 for the constant
  bool is_constant() const { return texture < 0; }
};

// A scalar weight factor from a mix node: value or 1 - value.
struct WeightFactor {
  TexSlot slot;
  bool one_minus = false;
};

struct ClosureTerm {
  enum class Kind : uint8_t {
    lambert, phong, mirror, dielectric, emission, conductor, rough_conductor, rough_dielectric, lafortune
  } kind;
  TexSlot color;     // lambert/mirror reflectance, phong/lafortune diffuse, dielectric tint, emitted colour
  TexSlot specular;  // phong specular, lafortune lobe colour, conductor tint
  TexSlot eta, k;    // conductor complex IOR
  float exponent = 1.f, ior = 1.5f, strength = 1.f, alpha = 0.1f;
  uint32_t lafortune = 0;  // index into CompiledMaterial::lafortune_terms
  bool two_sided = false;
  Color weight{1.f};  // constant part of the term's weight
  std::vector<WeightFactor> factors;
};

class CompiledMaterial {
 public:
  std::string name;
  std::vector<ClosureTerm> terms;
  std::vector<Texture> textures;
  std::vector<LafortuneTerms> lafortune_terms;

  bool has_emission() const;
  bool has_bsdf() const;
  // Fills `bsdf` (already constructed with the shading frame) with this material's lobes.
  void build_bsdf(const ShadingPoint& sp, BSDF& bsdf) const;
  // Radiance emitted towards `wo`; `front` tells whether wo leaves the front face.
  Color emission(const ShadingPoint& sp, bool front) const;
  // The classical description at a point (view response, for the effector's Whitted renderer).
  ViewResponse view_response(const ShadingPoint& sp) const;
  // Emitted radiance averaged over textures (for light power estimates).
  Color average_emission() const;
  bool emission_two_sided() const;

 private:
  Color eval(const TexSlot& s, const ShadingPoint& sp) const {
    return s.texture < 0 ? s.value : textures[size_t(s.texture)].eval(sp);
  }
  Color term_weight(const ClosureTerm& t, const ShadingPoint& sp) const;
};

}  // namespace nytr::pbs
