// pbs/material.h — a shade tree compiled for the path loop.
//
// At load, a material's light-integration part is flattened into a short list of weighted terms
// (add and mix distribute over their inputs) whose parameters are texture slots: a constant or a
// register of the material's texture program (texture.h). At a hit the program runs once
// (eval_textures), then build_bsdf() fills a BSDF value and emission() reads the emitted radiance:
// the terms and the lobes are dispatched by switches over closed enums and held by value, so
// building and evaluating a BSDF makes no virtual call and no allocation (image texture lookups,
// texture.h, and the intersection queries around it are virtual calls). A normal_map or bump node
// perturbs the shading frame of the whole BSDF.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "core/math.h"
#include "pbs/bsdf.h"
#include "pbs/texture.h"

namespace nytr::pbs {

// A scalar weight factor from a mix node: value or 1 - value.
struct WeightFactor {
  TexSlot slot;
  bool one_minus = false;
};

struct ClosureTerm {
  enum class Kind : uint8_t {
    lambert,
    phong,
    mirror,
    dielectric,
    emission,
    conductor,
    rough_conductor,
    rough_dielectric,
    lafortune
  } kind;
  TexSlot color;     // lambert/mirror reflectance, phong/lafortune diffuse, dielectric tint, emitted colour
  TexSlot specular;  // phong specular, lafortune lobe colour, conductor tint
  TexSlot eta, k;    // conductor complex IOR; eta: the dielectrics' IOR
  TexSlot scalar;    // phong exponent, emission strength, GGX alpha or roughness
  bool alpha_from_roughness = false;  // rough lobes: `scalar` is a roughness r and alpha = r²
  uint32_t lafortune = 0;             // index into CompiledMaterial::lafortune_terms
  bool two_sided = false;
  Color weight{1.f};  // constant part of the term's weight
  std::vector<WeightFactor> factors;
};

// A perturbation of the shading normal (normal_map or bump node) for the whole BSDF.
struct NormalPerturbation {
  enum class Kind : uint8_t { none, normal_map, bump } kind = Kind::none;
  TexSlot input;     // normal_map: tangent-space colour; bump: height
  TexSlot strength;  // normal_map: tilt factor; bump: height scale in scene units
  std::string node;  // the node's name, for messages
};

class CompiledMaterial {
 public:
  using Registers = TextureProgram::Registers;

  std::string name;
  std::vector<ClosureTerm> terms;
  TextureProgram program;
  NormalPerturbation normal;
  std::vector<LafortuneTerms> lafortune_terms;

  bool has_emission() const;
  bool has_bsdf() const;
  bool has_textures() const { return !program.empty(); }
  // Whether build_bsdf() and emission() read the shading point at all (not for a constant BSDF).
  bool reads_shading_point() const { return !program.empty() || normal.kind != NormalPerturbation::Kind::none; }
  // Whether the emitted radiance depends on the shading point.
  bool has_textured_emission() const;
  // What the shading point must carry for this material (the rest may stay default); set by
  // finalize() once the terms and the program are complete.
  bool needs_differentials() const { return needs_differentials_; }
  bool needs_object_space() const { return needs_object_space_; }
  void finalize();

  // Runs the texture program at `sp` (nothing to do for an untextured material).
  void eval_textures(const ShadingPoint& sp, Registers& regs) const {
    if (!program.empty()) program.run(sp, regs);
  }
  // Fills `bsdf` (constructed with the interpolated shading frame and the geometric normal) with this
  // material's lobes, and applies its normal perturbation. `regs` from eval_textures(sp).
  void build_bsdf(const ShadingPoint& sp, const Registers& regs, BSDF& bsdf) const;
  void build_bsdf(const ShadingPoint& sp, BSDF& bsdf) const;
  // Radiance emitted towards the viewer; `front` tells whether it leaves the front face.
  Color emission(const Registers& regs, bool front) const;
  Color emission(const ShadingPoint& sp, bool front) const;
  // The classical description at a point (view response, for the effector's Whitted renderer).
  ViewResponse view_response(const ShadingPoint& sp) const;
  // Emitted radiance averaged over the surface's textures (for light power estimates).
  Color average_emission() const;
  bool emission_two_sided() const;
  // The shading normal after the material's normal_map or bump (sp.N when it has none), kept on
  // the viewer's side of the geometric normal `ng` so that no reflection leaves below the surface.
  Vec3 shading_normal(const ShadingPoint& sp, const Registers& regs, const Vec3& ng) const;

 private:
  Color term_weight(const ClosureTerm& t, const Registers& regs) const;
  // Calls sink(lobe, weight) for every BSDF term at the shading point of `regs`.
  template <class Sink>
  void lobes(const Registers& regs, Sink&& sink) const;
  bool needs_differentials_ = false, needs_object_space_ = false;
  bool constant_ = false;  // no texture: the lobes below are the whole BSDF everywhere
  std::vector<std::pair<Lobe, Color>> constant_lobes_;
};

}  // namespace nytr::pbs
