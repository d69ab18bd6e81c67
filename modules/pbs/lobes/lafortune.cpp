#include "pbs/lobes/lafortune.h"

#include <algorithm>

#include "sampling/warps.h"

namespace nytr::pbs {

namespace {
inline Vec3 lobe_axis(const LafortuneTerm& t, const Vec3& wo) { return Vec3(t.Cx * wo.x, t.Cy * wo.y, t.Cz * wo.z); }
}  // namespace

Color LafortuneLobe::f(const Vec3& wo, const Vec3& wi, TransportMode) const {
  if (!same_hemisphere(wo, wi)) return Color(0.f);
  Color v = kd * kInvPi;
  for (uint32_t j = 0; j < terms->count; ++j) {
    float c = glm::dot(lobe_axis(terms->t[j], wo), wi);
    if (c > 0.f) v += ks * (terms->t[j].rho * std::pow(c, terms->t[j].n));
  }
  return v;
}

float LafortuneLobe::weights(const Vec3& wo, float* w) const {
  // Diffuse: its albedo. Lobe j: the lobe's magnitude |a|^n times the normalised power-cosine
  // integral 2π/(n+2), a cheap estimate of its albedo (exact for an axis at the normal).
  w[0] = luminance(kd);
  float total = w[0];
  for (uint32_t j = 0; j < terms->count; ++j) {
    Vec3 a = lobe_axis(terms->t[j], wo);
    float len = glm::length(a);
    w[j + 1] = len > 0.f
                   ? luminance(ks) * terms->t[j].rho * std::pow(len, terms->t[j].n) * 2.f * kPi / (terms->t[j].n + 2.f)
                   : 0.f;
    total += w[j + 1];
  }
  return total;
}

float LafortuneLobe::pdf(const Vec3& wo, const Vec3& wi) const {
  if (!same_hemisphere(wo, wi)) return 0.f;
  float w[kMaxTerms + 1];
  float total = weights(wo, w);
  if (!(total > 0.f)) return 0.f;
  float p = w[0] * abs_cos_theta(wi) * kInvPi;
  for (uint32_t j = 0; j < terms->count; ++j) {
    if (!(w[j + 1] > 0.f)) continue;
    Vec3 a = glm::normalize(lobe_axis(terms->t[j], wo));
    float c = glm::dot(a, wi);
    if (c > 0.f) p += w[j + 1] * (terms->t[j].n + 1.f) * kInv2Pi * std::pow(c, terms->t[j].n);
  }
  return p / total;
}

std::optional<BSDFSample> LafortuneLobe::sample(const Vec3& wo, float uc, Vec2 u, TransportMode mode) const {
  float w[kMaxTerms + 1];
  float total = weights(wo, w);
  if (!(total > 0.f)) return std::nullopt;
  float target = uc * total, acc = 0.f;
  uint32_t chosen = 0;
  for (uint32_t i = 0; i <= terms->count; ++i) {
    chosen = i;
    if (target < acc + w[i]) break;
    acc += w[i];
  }
  Vec3 wi;
  if (chosen == 0) {
    wi = sampling::square_to_cosine_hemisphere(u);
    if (wo.z < 0.f) wi.z = -wi.z;
  } else {
    const LafortuneTerm& t = terms->t[chosen - 1];
    Frame lobe(glm::normalize(lobe_axis(t, wo)));
    wi = lobe.to_world(sampling::square_to_power_cosine_hemisphere(u, t.n));
  }
  if (!same_hemisphere(wo, wi)) return std::nullopt;
  BSDFSample s;
  s.wi = wi;
  s.pdf = pdf(wo, wi);
  if (!(s.pdf > 0.f)) return std::nullopt;
  s.weight = f(wo, wi, mode) * abs_cos_theta(wi) / s.pdf;
  s.flags = kReflection | (chosen == 0 ? kDiffuse : kGlossy);
  return s;
}

Color LafortuneLobe::albedo() const {
  Color a = kd;
  for (uint32_t j = 0; j < terms->count; ++j) a += ks * (terms->t[j].rho * 2.f * kPi / (terms->t[j].n + 2.f));
  return a;
}

ViewResponse LafortuneLobe::view() const {
  ViewResponse v;
  v.diffuse = kd;
  for (uint32_t j = 0; j < terms->count; ++j) {
    Color rho = ks * (terms->t[j].rho * 2.f * kPi / (terms->t[j].n + 2.f));
    if (luminance(rho) > luminance(v.specular)) v.exponent = terms->t[j].n;
    v.specular += rho;
  }
  return v;
}

}  // namespace nytr::pbs
