#include "pbs/lobes/microfacet.h"

#include <algorithm>

#include "pbs/lobes/conductor.h"

namespace nytr::pbs {

float GGX::D(const Vec3& wm) const {
  float c2 = wm.z * wm.z;
  if (!(c2 > 0.f)) return 0.f;
  float a2 = alpha * alpha;
  // D = α² / (π ((α² - 1) cos²θ + 1)²): the same as Walter's form, without tan θ.
  float d = (a2 - 1.f) * c2 + 1.f;
  return a2 / (kPi * d * d);
}

float GGX::lambda(const Vec3& w) const {
  float c2 = w.z * w.z;
  if (!(c2 > 0.f)) return kInfinity;
  float s2 = std::max(0.f, 1.f - c2);
  float tan2 = s2 / c2;
  return 0.5f * (std::sqrt(1.f + alpha * alpha * tan2) - 1.f);
}

float GGX::D_visible(const Vec3& w, const Vec3& wm) const {
  float c = std::abs(w.z);
  if (!(c > 0.f)) return 0.f;
  return G1(w) / c * D(wm) * std::abs(glm::dot(w, wm));
}

Vec3 GGX::sample_visible(const Vec3& w, Vec2 u) const {
  // Heitz 2018, listing 1: stretch to the hemisphere configuration, sample the projected disk.
  Vec3 wh = glm::normalize(Vec3(alpha * w.x, alpha * w.y, w.z));
  if (wh.z < 0.f) wh = -wh;
  float l2 = wh.x * wh.x + wh.y * wh.y;
  Vec3 T1 = l2 > 0.f ? Vec3(-wh.y, wh.x, 0.f) / std::sqrt(l2) : Vec3(1.f, 0.f, 0.f);
  Vec3 T2 = glm::cross(wh, T1);
  float r = std::sqrt(u.x), phi = 2.f * kPi * u.y;
  float t1 = r * std::cos(phi), t2 = r * std::sin(phi);
  float s = 0.5f * (1.f + wh.z);
  t2 = (1.f - s) * std::sqrt(std::max(0.f, 1.f - t1 * t1)) + s * t2;
  Vec3 nh = t1 * T1 + t2 * T2 + std::sqrt(std::max(0.f, 1.f - t1 * t1 - t2 * t2)) * wh;
  return glm::normalize(Vec3(alpha * nh.x, alpha * nh.y, std::max(1e-6f, nh.z)));
}

// ---- Rough conductor ----
namespace {
// Puts wo (and wi) on the upper side: the lobe is two-sided.
inline Vec3 up(const Vec3& w, bool flip) { return flip ? Vec3(w.x, w.y, -w.z) : w; }
}  // namespace

Color RoughConductorLobe::f(const Vec3& wo_, const Vec3& wi_, TransportMode) const {
  if (!same_hemisphere(wo_, wi_)) return Color(0.f);
  bool flip = wo_.z < 0.f;
  Vec3 wo = up(wo_, flip), wi = up(wi_, flip);
  Vec3 wm = wo + wi;
  float l2 = glm::dot(wm, wm);
  if (!(l2 > 0.f)) return Color(0.f);
  wm /= std::sqrt(l2);
  GGX d{alpha};
  Color F = fresnel_conductor(glm::dot(wo, wm), eta, k);
  return F * (d.D(wm) * d.G(wo, wi) / (4.f * wo.z * wi.z));
}

float RoughConductorLobe::pdf(const Vec3& wo_, const Vec3& wi_) const {
  if (!same_hemisphere(wo_, wi_)) return 0.f;
  bool flip = wo_.z < 0.f;
  Vec3 wo = up(wo_, flip), wi = up(wi_, flip);
  Vec3 wm = wo + wi;
  float l2 = glm::dot(wm, wm);
  if (!(l2 > 0.f)) return 0.f;
  wm /= std::sqrt(l2);
  GGX d{alpha};
  // Reflection Jacobian dωm/dωi = 1 / (4 |wo·wm|).
  return d.D_visible(wo, wm) / (4.f * std::abs(glm::dot(wo, wm)));
}

std::optional<BSDFSample> RoughConductorLobe::sample(const Vec3& wo_, float, Vec2 u, TransportMode) const {
  if (wo_.z == 0.f) return std::nullopt;
  bool flip = wo_.z < 0.f;
  Vec3 wo = up(wo_, flip);
  GGX d{alpha};
  Vec3 wm = d.sample_visible(wo, u);
  Vec3 wi = reflect(wo, wm);
  if (!(wi.z > 0.f)) return std::nullopt;
  float dot_om = glm::dot(wo, wm);
  BSDFSample s;
  s.pdf = d.D_visible(wo, wm) / (4.f * std::abs(dot_om));
  if (!(s.pdf > 0.f)) return std::nullopt;
  // f cos / pdf simplifies to F G / G1(wo) for visible-normal sampling.
  s.weight = fresnel_conductor(dot_om, eta, k) * (d.G(wo, wi) / d.G1(wo));
  s.wi = up(wi, flip);
  s.flags = kReflection | kGlossy;
  return s;
}

Color RoughConductorLobe::albedo() const { return fresnel_conductor(1.f, eta, k); }

ViewResponse RoughConductorLobe::view() const {
  ViewResponse v;
  v.specular = albedo();
  // The Phong exponent of the same lobe width (Walter et al. 2007, eq. 35 for Beckmann; a common
  // approximation for GGX).
  v.exponent = std::max(0.f, 2.f / std::max(1e-4f, alpha * alpha) - 2.f);
  return v;
}

// ---- Rough dielectric ----
namespace {
// Generalised half vector of reflection (etap = 1) or refraction, on the upper side; false where
// undefined or the facet is back-facing for either direction.
bool half_vector(const Vec3& wo, const Vec3& wi, float eta, Vec3* wm, float* etap) {
  float co = wo.z, ci = wi.z;
  if (co == 0.f || ci == 0.f) return false;
  bool reflect = co * ci > 0.f;
  *etap = reflect ? 1.f : (co > 0.f ? eta : 1.f / eta);
  Vec3 h = wi * *etap + wo;
  float l2 = glm::dot(h, h);
  if (!(l2 > 0.f)) return false;
  h /= std::sqrt(l2);
  if (h.z < 0.f) h = -h;
  if (glm::dot(h, wi) * ci < 0.f || glm::dot(h, wo) * co < 0.f) return false;
  *wm = h;
  return true;
}

bool refract(const Vec3& wi, Vec3 n, float eta, float* etap, Vec3* wt) {
  float cos_i = glm::dot(n, wi);
  if (cos_i < 0.f) {
    eta = 1.f / eta;
    cos_i = -cos_i;
    n = -n;
  }
  float sin2_t = std::max(0.f, 1.f - cos_i * cos_i) / (eta * eta);
  if (sin2_t >= 1.f) return false;
  float cos_t = std::sqrt(1.f - sin2_t);
  *wt = -wi / eta + (cos_i / eta - cos_t) * n;
  *etap = eta;
  return true;
}
}  // namespace

Color RoughDielectricLobe::f(const Vec3& wo, const Vec3& wi, TransportMode mode) const {
  Vec3 wm;
  float etap;
  if (!half_vector(wo, wi, eta, &wm, &etap)) return Color(0.f);
  GGX d{alpha};
  float F = fresnel_dielectric(glm::dot(wo, wm), eta);
  if (etap == 1.f) return Color(d.D(wm) * d.G(wo, wi) * F / std::abs(4.f * wi.z * wo.z));
  float denom = sqr(glm::dot(wi, wm) + glm::dot(wo, wm) / etap) * wi.z * wo.z;
  float ft = d.D(wm) * (1.f - F) * d.G(wo, wi) * std::abs(glm::dot(wi, wm) * glm::dot(wo, wm) / denom);
  if (mode == TransportMode::radiance) ft /= sqr(etap);
  return T * ft;
}

float RoughDielectricLobe::pdf(const Vec3& wo, const Vec3& wi) const {
  Vec3 wm;
  float etap;
  if (!half_vector(wo, wi, eta, &wm, &etap)) return 0.f;
  GGX d{alpha};
  float R = fresnel_dielectric(glm::dot(wo, wm), eta);
  if (etap == 1.f) return d.D_visible(wo, wm) / (4.f * std::abs(glm::dot(wo, wm))) * R;
  float dwm_dwi = std::abs(glm::dot(wi, wm)) / sqr(glm::dot(wi, wm) + glm::dot(wo, wm) / etap);
  return d.D_visible(wo, wm) * dwm_dwi * (1.f - R);
}

std::optional<BSDFSample> RoughDielectricLobe::sample(const Vec3& wo, float uc, Vec2 u, TransportMode mode) const {
  if (wo.z == 0.f) return std::nullopt;
  GGX d{alpha};
  Vec3 wm = d.sample_visible(wo, u);
  float R = fresnel_dielectric(glm::dot(wo, wm), eta);
  BSDFSample s;
  if (uc < R) {
    s.wi = reflect(wo, wm);
    if (!same_hemisphere(wo, s.wi)) return std::nullopt;
    s.flags = kReflection | kGlossy;
  } else {
    float etap;
    Vec3 wt;
    if (!refract(wo, wm, eta, &etap, &wt)) return std::nullopt;
    s.wi = glm::normalize(wt);
    if (same_hemisphere(wo, s.wi) || s.wi.z == 0.f) return std::nullopt;
    s.flags = kTransmission | kGlossy;
    s.eta = etap;
  }
  // Evaluate through f and pdf so the three agree exactly (and back-facing facets are rejected the
  // same way).
  s.pdf = pdf(wo, s.wi);
  if (!(s.pdf > 0.f)) return std::nullopt;
  s.weight = f(wo, s.wi, mode) * std::abs(s.wi.z) / s.pdf;
  return s;
}

ViewResponse RoughDielectricLobe::view() const {
  ViewResponse v;
  v.specular = Color(fresnel_dielectric(1.f, eta));
  v.exponent = std::max(0.f, 2.f / std::max(1e-4f, alpha * alpha) - 2.f);
  v.transmission = T;
  v.ior = eta;
  return v;
}

}  // namespace nytr::pbs
