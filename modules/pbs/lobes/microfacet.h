// pbs/lobes/microfacet.h — rough surfaces: GGX (Trowbridge–Reitz) microfacets.
//
// Nodes `rough_conductor` and `rough_dielectric`. Isotropic GGX normal distribution D (Walter et al.
// 2007, eq. 33), the height-correlated Smith masking-shadowing G = 1 / (1 + Λ(wo) + Λ(wi)) (Heitz
// 2014, eq. 99), and sampling of the distribution of visible normals D_wo(wm) = G1(wo) |wo·wm| D(wm)
// / |cos θo| (Heitz 2018, "Sampling the GGX distribution of visible normals", JCGT 7(4)), so the
// only variance left in a sample weight is G / G1 and Fresnel.
//
// Roughness: the parameter α is the GGX width (α = 0: a mirror; α = 1: very rough). Node parameters
// `roughness` r map to α = r² (the perceptual convention of Disney/glTF); `alpha` sets α directly.
// α is clamped below at 1e-3: narrower lobes are numerically a mirror (use `conductor`/`dielectric`).
//
// These models are single-scattering: light reflected more than once between microfacets is lost,
// so even with F = 1 the albedo is below one at grazing angles and high α (documented figures in
// bsdf_test.cpp, MicrofacetEnergyLoss).
#pragma once

#include "pbs/bsdf_contract.h"

namespace nytr::pbs {

struct GGX {
  float alpha;
  float D(const Vec3& wm) const;
  float lambda(const Vec3& w) const;
  float G1(const Vec3& w) const { return 1.f / (1.f + lambda(w)); }
  float G(const Vec3& wo, const Vec3& wi) const { return 1.f / (1.f + lambda(wo) + lambda(wi)); }
  // Density of visible normals seen from w (normalised over wm in the upper hemisphere).
  float D_visible(const Vec3& w, const Vec3& wm) const;
  // A visible normal from w (any hemisphere; the normal is in the upper one).
  Vec3 sample_visible(const Vec3& w, Vec2 u) const;
};

// f = D(wm) F(wo·wm) G(wo, wi) / (4 |cos θo cos θi|), F for complex IOR; two-sided.
struct RoughConductorLobe {
  Color eta, k;  // eta = k = 0: F = 1 (lossless facets)
  float alpha;
  uint8_t flags() const { return kReflection | kGlossy; }
  Color f(const Vec3& wo, const Vec3& wi, TransportMode = TransportMode::radiance) const;
  float pdf(const Vec3& wo, const Vec3& wi) const;
  std::optional<BSDFSample> sample(const Vec3& wo, float uc, Vec2 u, TransportMode mode) const;
  Color albedo() const;
  ViewResponse view() const;
};

// Walter et al. 2007 rough dielectric with visible-normal sampling (pbrt-v4 DielectricBxDF): the
// facet is chosen from D_wo, then reflection or refraction by the facet's Fresnel term. The radiance
// scaling 1/η'² of refraction applies in radiance mode only (the light response omits it).
struct RoughDielectricLobe {
  float eta;  // interior / exterior
  float alpha;
  Color T;  // transmission tint
  uint8_t flags() const { return kReflection | kTransmission | kGlossy; }
  Color f(const Vec3& wo, const Vec3& wi, TransportMode mode = TransportMode::radiance) const;
  float pdf(const Vec3& wo, const Vec3& wi) const;
  std::optional<BSDFSample> sample(const Vec3& wo, float uc, Vec2 u, TransportMode mode) const;
  Color albedo() const { return T; }
  ViewResponse view() const;
};

// α from the node parameters: `alpha` if given (>= 0), else roughness².
inline float roughness_to_alpha(float roughness) { return roughness * roughness; }

}  // namespace nytr::pbs
