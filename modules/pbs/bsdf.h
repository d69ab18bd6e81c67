// pbs/bsdf.h — the BSDF contract of light-integration nodes, in the local shading frame.
//
// Directions are unit vectors in the shading frame (z = shading normal), both pointing away from the
// surface. `f` does NOT include the cosine factor. Every call takes the transport mode (radiance for
// camera paths, importance for light paths: the adjoint "light response", which differs for
// refraction) and a lobe mask. A BSDF is a small fixed array of weighted lobes — the compiled form of
// a shade tree's light-integration part — dispatched by value (no virtual call per bounce). The
// degenerate-sample checks are done once here, not in every lobe (as pbrt-v4's BSDF::Sample_f).
#pragma once

#include <array>
#include <cstdint>
#include <optional>

#include "core/math.h"
#include "pbs/bsdf_contract.h"
#include "pbs/lobes/conductor.h"
#include "pbs/lobes/lafortune.h"
#include "pbs/lobes/microfacet.h"

namespace nytr::pbs {

// ---- Lobes (closed family) -------------------------------------------------------------------

// Lambert: f = R / π, cosine-weighted sampling.
struct LambertLobe {
  Color R;
  uint8_t flags() const { return kReflection | kDiffuse; }
  Color f(const Vec3& wo, const Vec3& wi, TransportMode = TransportMode::radiance) const;
  float pdf(const Vec3& wo, const Vec3& wi) const;
  std::optional<BSDFSample> sample(const Vec3& wo, float uc, Vec2 u, TransportMode mode) const;
  Color albedo() const { return R; }
  ViewResponse view() const { return {R, Color(0.f), 1.f, Color(0.f), Color(0.f), 1.f}; }
};

// Modified Phong of Lafortune & Willems (1994), energy-normalised:
//   f = kd / π + ks (n + 2) / (2π) cos^n α,  α = angle between wi and the mirror direction of wo.
// kd + ks ≤ 1 per channel keeps it energy-conserving; sampled by choosing the diffuse or the
// specular part by their luminance and drawing the specular part ∝ cos^n α (power-cosine lobe).
struct PhongLobe {
  Color kd, ks;
  float n;
  uint8_t flags() const { return kReflection | kDiffuse | kGlossy; }
  Color f(const Vec3& wo, const Vec3& wi, TransportMode = TransportMode::radiance) const;
  float pdf(const Vec3& wo, const Vec3& wi) const;
  std::optional<BSDFSample> sample(const Vec3& wo, float uc, Vec2 u, TransportMode mode) const;
  Color albedo() const { return kd + ks; }
  ViewResponse view() const { return {kd, ks, n, Color(0.f), Color(0.f), 1.f}; }
  float specular_probability() const;
};

// Perfect mirror: reflects R of the incident light into the mirror direction.
struct MirrorLobe {
  Color R;
  uint8_t flags() const { return kReflection | kSpecular; }
  Color f(const Vec3&, const Vec3&, TransportMode = TransportMode::radiance) const { return Color(0.f); }
  float pdf(const Vec3&, const Vec3&) const { return 0.f; }
  std::optional<BSDFSample> sample(const Vec3& wo, float uc, Vec2 u, TransportMode mode) const;
  Color albedo() const { return R; }
  ViewResponse view() const { return {Color(0.f), Color(0.f), 1.f, R, Color(0.f), 1.f}; }
};

// Smooth dielectric interface (exact Fresnel, Snell refraction). The radiance scaling of refraction
// (1/η²) applies in radiance mode only — that is the difference of the light response (Veach 1997,
// §5.2). `T` tints transmission.
struct DielectricLobe {
  float eta;  // interior IOR / exterior IOR
  Color T;
  uint8_t flags() const { return kReflection | kTransmission | kSpecular; }
  Color f(const Vec3&, const Vec3&, TransportMode = TransportMode::radiance) const { return Color(0.f); }
  float pdf(const Vec3&, const Vec3&) const { return 0.f; }
  std::optional<BSDFSample> sample(const Vec3& wo, float uc, Vec2 u, TransportMode mode) const;
  Color albedo() const { return T; }
  ViewResponse view() const { return {Color(0.f), Color(0.f), 1.f, Color(fresnel_dielectric(1.f, eta)), T, eta}; }
};

enum class LobeType : uint8_t {
  lambert,
  phong,
  mirror,
  dielectric,
  conductor,
  rough_conductor,
  rough_dielectric,
  lafortune
};

// The closed family of lobes, dispatched by a switch with a case per LobeType and no default
// (-Werror=switch: a lobe added to the enum without its case does not build; STYLE.md: values in
// the hot loop). Every member
// has flags(), f(wo, wi, mode), pdf(wo, wi), sample(wo, uc, u, mode), albedo() and view() (the four
// responses of DESIGN.md §2: view response, BSDF value, sampler + density, and the light response as
// f / sample in TransportMode::importance).
struct Lobe {
  LobeType type;
  union {
    LambertLobe lambert;
    PhongLobe phong;
    MirrorLobe mirror;
    DielectricLobe dielectric;
    ConductorLobe conductor;
    RoughConductorLobe rough_conductor;
    RoughDielectricLobe rough_dielectric;
    LafortuneLobe lafortune;
  };
  // The union is left uninitialised: a BSDF holds kMaxLobes of these and reads only the ones add()
  // wrote, so constructing a BSDF per bounce costs nothing per unused lobe.
  Lobe() : type(LobeType::lambert) {}
  template <class F>
  decltype(auto) visit(F&& fn) const {
    switch (type) {
      case LobeType::lambert:
        return fn(lambert);
      case LobeType::phong:
        return fn(phong);
      case LobeType::mirror:
        return fn(mirror);
      case LobeType::dielectric:
        return fn(dielectric);
      case LobeType::conductor:
        return fn(conductor);
      case LobeType::rough_conductor:
        return fn(rough_conductor);
      case LobeType::rough_dielectric:
        return fn(rough_dielectric);
      case LobeType::lafortune:
        return fn(lafortune);
    }
    __builtin_unreachable();  // every LobeType has its case: no default, so -Werror=switch catches a new one
  }
};

// A weighted sum of lobes at one shading point, in its shading frame.
class BSDF {
 public:
  static constexpr int kMaxLobes = 8;

  BSDF() = default;
  BSDF(const Frame& frame, const Vec3& ng) : frame_(frame), ng_(ng) {}
  void add(const Lobe& lobe, const Color& weight);

  int lobe_count() const { return count_; }
  uint8_t flags() const { return flags_; }
  bool has_non_specular() const { return flags_ & (kDiffuse | kGlossy); }
  const Frame& frame() const { return frame_; }

  Vec3 to_local(const Vec3& w) const { return frame_.to_local(w); }
  Vec3 to_world(const Vec3& w) const { return frame_.to_world(w); }

  // World-space directions. f excludes the cosine. Zero for directions on the wrong side of the
  // geometric normal for reflection-only configurations (no light leaks through the horizon).
  Color f(const Vec3& wo_world, const Vec3& wi_world, TransportMode mode = TransportMode::radiance,
          uint8_t mask = kAllLobes) const;
  float pdf(const Vec3& wo_world, const Vec3& wi_world, uint8_t mask = kAllLobes) const;
  // f and pdf together (one pass over the lobes): what next-event estimation needs.
  Color f_pdf(const Vec3& wo_world, const Vec3& wi_world, float* pdf,
              TransportMode mode = TransportMode::radiance) const;
  std::optional<BSDFSample> sample(const Vec3& wo_world, float uc, Vec2 u, TransportMode mode = TransportMode::radiance,
                                   uint8_t mask = kAllLobes) const;
  // The diffuse part of f (Lambert lobes, and the kd / pi term of Phong and Lafortune lobes): what
  // the light breakdown calls diffuse; f - f_diffuse is the glossy part. Same conventions as f.
  Color f_diffuse(const Vec3& wo_world, const Vec3& wi_world) const;
  // Directional-hemispherical reflectance estimate (the albedo output channel).
  Color albedo() const;
  // The classical description of all lobes together (view response, for the Whitted effector).
  ViewResponse view_response() const;
  // Replaces the shading frame (normal mapping); the geometric normal stays.
  void set_frame(const Frame& frame) { frame_ = frame; }
  const Vec3& geometric_normal() const { return ng_; }

 private:
  float selection_weight(int i) const { return sel_[i]; }
  Frame frame_;
  Vec3 ng_{0, 0, 1};
  std::array<Lobe, kMaxLobes> lobes_;
  std::array<Color, kMaxLobes> weights_;
  std::array<float, kMaxLobes> sel_{};
  float sel_total_ = 0.f;
  int count_ = 0;
  uint8_t flags_ = 0;
};

}  // namespace nytr::pbs
