// pbs/lobes/lafortune.h — the generalised cosine-lobe model of Lafortune, Foo, Torrance & Greenberg
// (1997), "Non-linear approximation of reflectance functions", eq. 4:
//
//   f(wo, wi) = kd / π + Σ_j  ρ_j [Cx,j wo.x wi.x + Cy,j wo.y wi.y + Cz,j wo.z wi.z]^n_j
//
// (local frame, both directions pointing away; a lobe contributes only where the bracket is > 0).
// The expression is symmetric in wo and wi, so the model is reciprocal by construction.
// Cx = Cy = -1, Cz = 1 is the Phong lobe about the mirror direction; Cx = Cy > 0 gives
// retro-reflection; |Cx| = |Cy| < Cz is off-specular reflection towards the normal. ρ_j is a colour
// per lobe (node parameter `lobes`: [[Cx, Cy, Cz, n], ...] with `specular` as the common colour).
//
// Energy: the model does not normalise itself. The node scales each lobe so that its directional
// albedo at normal incidence is ρ_j when |C| = 1 (factor (n+2)/(2π), as the modified Phong); with
// Σ ρ_j + kd ≤ 1 and |C| ≤ 1 the furnace albedo stays ≤ 1 (tested).
//
// Sampling: each lobe j is the power-cosine lobe (n_j) about the axis d_j = C_j ⊙ wo / |C_j ⊙ wo|,
// scaled by |C_j ⊙ wo|^n; one of diffuse / lobes is chosen by its estimated albedo and the density is
// the mixture (one-sample MIS), with samples below the surface rejected.
#pragma once

#include <cstdint>

#include "pbs/bsdf_contract.h"

namespace nytr::pbs {

struct LafortuneTerm {
  float Cx, Cy, Cz, n;
  float rho;  // lobe weight, already multiplied by the normalisation (n+2)/(2π)
};

struct LafortuneTerms {
  static constexpr int kMax = 4;
  uint32_t count = 0;
  LafortuneTerm t[kMax];
};

struct LafortuneLobe {
  static constexpr int kMaxTerms = LafortuneTerms::kMax;
  const LafortuneTerms* terms;  // constant per node, owned by the compiled material (outlives the BSDF)
  Color kd, ks;                 // diffuse colour; common colour of the lobes (multiplies every ρ_j)
  uint8_t flags() const { return kReflection | kDiffuse | kGlossy; }
  Color f(const Vec3& wo, const Vec3& wi, TransportMode = TransportMode::radiance) const;
  float pdf(const Vec3& wo, const Vec3& wi) const;
  std::optional<BSDFSample> sample(const Vec3& wo, float uc, Vec2 u, TransportMode mode) const;
  Color albedo() const;
  ViewResponse view() const;

 private:
  // Selection weights of [diffuse, term 0, term 1, ...] for this wo; returns their sum.
  float weights(const Vec3& wo, float* w) const;
};

}  // namespace nytr::pbs
