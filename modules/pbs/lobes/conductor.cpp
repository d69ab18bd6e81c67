#include "pbs/lobes/conductor.h"

#include <algorithm>
#include <complex>

namespace nytr::pbs {

float fresnel_conductor(float cos_i, float eta, float k) {
  if (eta == 0.f && k == 0.f) return 1.f;
  using C = std::complex<float>;
  cos_i = std::clamp(std::abs(cos_i), 0.f, 1.f);
  C n(eta, k);
  float sin2_i = 1.f - cos_i * cos_i;
  C sin2_t = sin2_i / (n * n);
  C cos_t = std::sqrt(1.f - sin2_t);
  C r_parl = (n * cos_i - cos_t) / (n * cos_i + cos_t);
  C r_perp = (cos_i - n * cos_t) / (cos_i + n * cos_t);
  return std::min(1.f, 0.5f * (std::norm(r_parl) + std::norm(r_perp)));
}

Color fresnel_conductor(float cos_i, const Color& eta, const Color& k) {
  return Color(fresnel_conductor(cos_i, eta.r, k.r), fresnel_conductor(cos_i, eta.g, k.g),
               fresnel_conductor(cos_i, eta.b, k.b));
}

bool conductor_preset(const std::string& name, Color* eta, Color* k) {
  struct P {
    const char* name;
    Color eta, k;
  };
  static const P presets[] = {
      {"gold", {0.1431189557f, 0.3749570432f, 1.4424785571f}, {3.9831604247f, 2.3857207478f, 1.6032152899f}},
      {"silver", {0.1552646489f, 0.1167232965f, 0.1383806959f}, {4.8283433224f, 3.1222459278f, 2.1469504455f}},
      {"copper", {0.2004376970f, 0.9240334304f, 1.1022119527f}, {3.9129485033f, 2.4528477015f, 2.1421879552f}},
      {"aluminium", {1.6574599595f, 0.8803689579f, 0.5212287346f}, {9.2238691996f, 6.2695232477f, 4.8370012281f}},
      {"perfect", {0.f, 0.f, 0.f}, {0.f, 0.f, 0.f}},
  };
  for (const P& p : presets)
    if (name == p.name) {
      *eta = p.eta;
      *k = p.k;
      return true;
    }
  return false;
}

const char* conductor_preset_names() { return "gold, silver, copper, aluminium, perfect"; }

std::optional<BSDFSample> ConductorLobe::sample(const Vec3& wo, float, Vec2, TransportMode) const {
  BSDFSample s;
  s.wi = reflect_z(wo);
  s.pdf = 1.f;
  s.weight = fresnel_conductor(abs_cos_theta(wo), eta, k);
  s.flags = kReflection | kSpecular;
  return s;
}

}  // namespace nytr::pbs
