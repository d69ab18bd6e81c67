// pbs/lobes/conductor.h — metals: Fresnel reflection with a complex index of refraction.
//
// Node `conductor` (smooth: a specular lobe) and the Fresnel term shared with `rough_conductor`
// (lobes/microfacet.h). η + i k per RGB channel; presets from measured spectral data reduced to
// linear Rec.709 RGB (the values Mitsuba and Tungsten ship): gold, silver, copper, aluminium, and
// `perfect` (F = 1, the lossless reference used by the furnace tests).
#pragma once

#include <string>

#include "pbs/bsdf_contract.h"

namespace nytr::pbs {

// Unpolarised Fresnel reflectance of a conductor for cos_i = |cos θ| (pbrt-v4 FrComplex). k = 0
// gives the dielectric value; eta = k = 0 is the sentinel for a perfect reflector (F = 1).
float fresnel_conductor(float cos_i, float eta, float k);
Color fresnel_conductor(float cos_i, const Color& eta, const Color& k);

// Preset by name; returns false for an unknown name.
bool conductor_preset(const std::string& name, Color* eta, Color* k);
const char* conductor_preset_names();  // "gold, silver, copper, aluminium, perfect"

// Smooth conductor: reflects F(θ) into the mirror direction (both sides of the surface).
struct ConductorLobe {
  Color eta, k;
  uint8_t flags() const { return kReflection | kSpecular; }
  Color f(const Vec3&, const Vec3&, TransportMode = TransportMode::radiance) const { return Color(0.f); }
  float pdf(const Vec3&, const Vec3&) const { return 0.f; }
  std::optional<BSDFSample> sample(const Vec3& wo, float uc, Vec2 u, TransportMode mode) const;
  // Normal-incidence reflectance (lobe selection and the albedo channel).
  Color albedo() const { return fresnel_conductor(1.f, eta, k); }
  ViewResponse view() const {
    ViewResponse v;
    v.reflection = albedo();
    return v;
  }
};

}  // namespace nytr::pbs
