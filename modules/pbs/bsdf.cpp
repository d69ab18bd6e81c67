#include "pbs/bsdf.h"

#include <algorithm>

#include "sampling/warps.h"

namespace nytr::pbs {

// ---- Lambert ----
Color LambertLobe::f(const Vec3& wo, const Vec3& wi, TransportMode) const {
  if (!same_hemisphere(wo, wi)) return Color(0.f);
  return R * kInvPi;
}
float LambertLobe::pdf(const Vec3& wo, const Vec3& wi) const {
  if (!same_hemisphere(wo, wi)) return 0.f;
  return abs_cos_theta(wi) * kInvPi;
}
std::optional<BSDFSample> LambertLobe::sample(const Vec3& wo, float, Vec2 u, TransportMode) const {
  Vec3 wi = sampling::square_to_cosine_hemisphere(u);
  if (wo.z < 0.f) wi.z = -wi.z;
  BSDFSample s;
  s.wi = wi;
  s.pdf = abs_cos_theta(wi) * kInvPi;
  if (!(s.pdf > 0.f)) return std::nullopt;
  s.weight = R;  // (R/π)·cos / (cos/π)
  s.flags = kReflection | kDiffuse;
  return s;
}

// ---- Modified Phong ----
float PhongLobe::specular_probability() const {
  float d = luminance(kd), s = luminance(ks);
  return d + s > 0.f ? s / (d + s) : 0.f;
}
Color PhongLobe::f(const Vec3& wo, const Vec3& wi, TransportMode) const {
  if (!same_hemisphere(wo, wi)) return Color(0.f);
  Vec3 r = reflect_z(wo);
  float c = std::max(0.f, glm::dot(r, wi));
  return kd * kInvPi + ks * ((n + 2.f) * kInv2Pi * std::pow(c, n));
}
float PhongLobe::pdf(const Vec3& wo, const Vec3& wi) const {
  if (!same_hemisphere(wo, wi)) return 0.f;
  float ps = specular_probability();
  float c = std::max(0.f, glm::dot(reflect_z(wo), wi));
  return (1.f - ps) * abs_cos_theta(wi) * kInvPi + ps * (n + 1.f) * kInv2Pi * std::pow(c, n);
}
std::optional<BSDFSample> PhongLobe::sample(const Vec3& wo, float uc, Vec2 u, TransportMode) const {
  float ps = specular_probability();
  Vec3 wi;
  if (uc < ps) {
    // Power-cosine lobe around the mirror direction; samples below the surface are rejected
    // (their density is still counted in pdf(), so the estimator stays unbiased).
    Vec3 r = reflect_z(wo);
    Frame lobe(r);
    wi = lobe.to_world(sampling::square_to_power_cosine_hemisphere(u, n));
  } else {
    wi = sampling::square_to_cosine_hemisphere(u);
    if (wo.z < 0.f) wi.z = -wi.z;
  }
  if (!same_hemisphere(wo, wi)) return std::nullopt;
  BSDFSample s;
  s.wi = wi;
  s.pdf = pdf(wo, wi);
  if (!(s.pdf > 0.f)) return std::nullopt;
  s.weight = f(wo, wi) * abs_cos_theta(wi) / s.pdf;
  s.flags = kReflection | (uc < ps ? kGlossy : kDiffuse);
  return s;
}

// ---- Mirror ----
std::optional<BSDFSample> MirrorLobe::sample(const Vec3& wo, float, Vec2, TransportMode) const {
  BSDFSample s;
  s.wi = reflect_z(wo);
  s.pdf = 1.f;
  s.weight = R;
  s.flags = kReflection | kSpecular;
  return s;
}

// ---- Dielectric ----
float fresnel_dielectric(float cos_i, float eta) {
  cos_i = std::clamp(cos_i, -1.f, 1.f);
  if (cos_i < 0.f) {
    eta = 1.f / eta;
    cos_i = -cos_i;
  }
  float sin2_t = (1.f - cos_i * cos_i) / (eta * eta);
  if (sin2_t >= 1.f) return 1.f;  // total internal reflection
  float cos_t = safe_sqrt(1.f - sin2_t);
  float r_parl = (eta * cos_i - cos_t) / (eta * cos_i + cos_t);
  float r_perp = (cos_i - eta * cos_t) / (cos_i + eta * cos_t);
  return 0.5f * (r_parl * r_parl + r_perp * r_perp);
}

std::optional<BSDFSample> DielectricLobe::sample(const Vec3& wo, float uc, Vec2, TransportMode mode) const {
  float F = fresnel_dielectric(cos_theta(wo), eta);
  BSDFSample s;
  if (uc < F) {
    s.wi = reflect_z(wo);
    s.pdf = F;
    s.weight = Color(1.f);
    s.flags = kReflection | kSpecular;
    return s;
  }
  // Refraction (Snell), with η relative to the side wo is on.
  bool entering = cos_theta(wo) > 0.f;
  float e = entering ? eta : 1.f / eta;
  float cos_i = std::abs(cos_theta(wo));
  float sin2_t = (1.f - cos_i * cos_i) / (e * e);
  if (sin2_t >= 1.f) return std::nullopt;  // cannot happen when F < 1
  float cos_t = safe_sqrt(1.f - sin2_t);
  // Refract in the frame where wo is above the interface, then put wi on the far side.
  Vec3 wo_up(wo.x, wo.y, cos_i);
  Vec3 wi = -wo_up / e + Vec3(0.f, 0.f, cos_i / e - cos_t);
  if (!entering) wi.z = -wi.z;
  s.wi = glm::normalize(wi);
  s.pdf = 1.f - F;
  s.weight = T;
  if (mode == TransportMode::radiance) s.weight /= e * e;
  s.flags = kTransmission | kSpecular;
  s.eta = e;
  return s;
}

// ---- BSDF ----
namespace {
bool in_mask(const Lobe& lobe, uint8_t mask) {
  uint8_t fl = lobe.visit([](const auto& l) { return l.flags(); });
  return (fl & mask) == fl;
}
}  // namespace

void BSDF::add(const Lobe& lobe, const Color& weight) {
  if (count_ >= kMaxLobes || is_black(weight)) return;
  float sel = lobe.visit([&](const auto& l) { return luminance(weight * l.albedo()); });
  if (!(sel > 0.f)) return;
  lobes_[count_] = lobe;
  weights_[count_] = weight;
  sel_[count_] = sel;
  sel_total_ += sel;
  flags_ |= lobe.visit([](const auto& l) { return l.flags(); });
  ++count_;
}

Color BSDF::f(const Vec3& wo_w, const Vec3& wi_w, TransportMode mode, uint8_t mask) const {
  Vec3 wo = to_local(wo_w), wi = to_local(wi_w);
  if (wo.z == 0.f) return Color(0.f);
  // Geometric-normal side test: reflection only when both lie on the same side of the true surface.
  bool reflect = glm::dot(wi_w, ng_) * glm::dot(wo_w, ng_) > 0.f;
  Color sum(0.f);
  for (int i = 0; i < count_; ++i) {
    lobes_[i].visit([&](const auto& l) {
      uint8_t fl = l.flags();
      if ((fl & mask) != fl || (fl & kSpecular)) return;
      if ((reflect && (fl & kReflection)) || (!reflect && (fl & kTransmission))) sum += weights_[i] * l.f(wo, wi, mode);
    });
  }
  return sum;
}

Color BSDF::f_pdf(const Vec3& wo_w, const Vec3& wi_w, float* pdf_out, TransportMode mode) const {
  *pdf_out = 0.f;
  Vec3 wo = to_local(wo_w), wi = to_local(wi_w);
  if (wo.z == 0.f || !(sel_total_ > 0.f)) return Color(0.f);
  bool reflect = glm::dot(wi_w, ng_) * glm::dot(wo_w, ng_) > 0.f;
  Color sum(0.f);
  float p = 0.f;
  for (int i = 0; i < count_; ++i) {
    lobes_[i].visit([&](const auto& l) {
      uint8_t fl = l.flags();
      if (fl & kSpecular) return;
      p += sel_[i] * l.pdf(wo, wi);
      if ((reflect && (fl & kReflection)) || (!reflect && (fl & kTransmission))) sum += weights_[i] * l.f(wo, wi, mode);
    });
  }
  *pdf_out = p / sel_total_;
  return sum;
}

Color BSDF::f_diffuse(const Vec3& wo_w, const Vec3& wi_w) const {
  Vec3 wo = to_local(wo_w), wi = to_local(wi_w);
  if (wo.z == 0.f || !same_hemisphere(wo, wi)) return Color(0.f);
  if (!(glm::dot(wi_w, ng_) * glm::dot(wo_w, ng_) > 0.f)) return Color(0.f);  // reflection only
  Color sum(0.f);
  for (int i = 0; i < count_; ++i) {
    const Lobe& l = lobes_[i];
    switch (l.type) {
      case LobeType::lambert:
        sum += weights_[i] * l.lambert.R * kInvPi;
        break;
      case LobeType::phong:
        sum += weights_[i] * l.phong.kd * kInvPi;
        break;
      case LobeType::lafortune:
        sum += weights_[i] * l.lafortune.kd * kInvPi;
        break;
      case LobeType::mirror:
      case LobeType::dielectric:
      case LobeType::conductor:
      case LobeType::rough_conductor:
      case LobeType::rough_dielectric:
        break;  // no diffuse part
    }
  }
  return sum;
}

float BSDF::pdf(const Vec3& wo_w, const Vec3& wi_w, uint8_t mask) const {
  Vec3 wo = to_local(wo_w), wi = to_local(wi_w);
  if (wo.z == 0.f) return 0.f;
  float p = 0.f, total = 0.f;
  for (int i = 0; i < count_; ++i) {
    lobes_[i].visit([&](const auto& l) {
      uint8_t fl = l.flags();
      if ((fl & mask) != fl) return;
      total += sel_[i];
      if (!(fl & kSpecular)) p += sel_[i] * l.pdf(wo, wi);
    });
  }
  return total > 0.f ? p / total : 0.f;
}

std::optional<BSDFSample> BSDF::sample(const Vec3& wo_w, float uc, Vec2 u, TransportMode mode, uint8_t mask) const {
  Vec3 wo = to_local(wo_w);
  if (wo.z == 0.f || count_ == 0) return std::nullopt;
  // Choose a lobe by its selection weight and reuse the remainder of uc (a lone lobe takes uc as
  // it is: no choice to make).
  float total = 0.f, uc2 = uc;
  int chosen = -1;
  if (count_ == 1 && mask == kAllLobes) {
    total = sel_[0];
    chosen = 0;
    if (!(total > 0.f)) return std::nullopt;
  } else {
    for (int i = 0; i < count_; ++i)
      if (in_mask(lobes_[i], mask)) total += sel_[i];
    if (!(total > 0.f)) return std::nullopt;
    float target = uc * total, acc = 0.f;
    for (int i = 0; i < count_; ++i) {
      if (!in_mask(lobes_[i], mask)) continue;
      chosen = i;
      if (target < acc + sel_[i]) break;
      acc += sel_[i];
    }
    uc2 = std::min((target - acc) / sel_[chosen], kOneMinusEpsilon);
  }
  std::optional<BSDFSample> s = lobes_[chosen].visit([&](const auto& l) { return l.sample(wo, uc2, u, mode); });
  if (!s || !(s->pdf > 0.f) || s->wi.z == 0.f || !is_finite(s->wi)) return std::nullopt;
  Vec3 wi_w = to_world(s->wi);
  // Degenerate checks once for all lobes: reject samples on the wrong side of the geometric normal.
  bool reflect = glm::dot(wi_w, ng_) * glm::dot(wo_w, ng_) > 0.f;
  if (reflect != bool(s->flags & kReflection)) return std::nullopt;
  s->wi = wi_w;
  if (s->is_specular()) {
    s->pdf *= sel_[chosen] / total;
    s->weight = weights_[chosen] * s->weight / (sel_[chosen] / total);
    return s;
  }
  // A lone lobe's own pdf and weight are exact; otherwise combine with every other non-specular
  // lobe (one-sample MIS over lobes).
  if (count_ == 1) {
    s->weight *= weights_[0];
    return s;
  }
  s->pdf = pdf(wo_w, wi_w, mask);
  if (!(s->pdf > 0.f)) return std::nullopt;
  s->weight = f(wo_w, wi_w, mode, mask) * std::abs(glm::dot(wi_w, frame_.n)) / s->pdf;
  return s;
}

Color BSDF::albedo() const {
  Color a(0.f);
  for (int i = 0; i < count_; ++i) a += weights_[i] * lobes_[i].visit([](const auto& l) { return l.albedo(); });
  return a;
}

ViewResponse BSDF::view_response() const {
  ViewResponse v;
  for (int i = 0; i < count_; ++i) v.accumulate(lobes_[i].visit([](const auto& l) { return l.view(); }), weights_[i]);
  return v;
}

}  // namespace nytr::pbs
