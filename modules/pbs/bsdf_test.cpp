// Statistical and analytic tests of every light-integration lobe, through the shared chi-square
// harness (sampling/chi2.h): sampler histogram vs density, ∫pdf ≤ 1, eval/pdf consistent with
// sample, reciprocity, and energy conservation in a white furnace.
#include "pbs/bsdf.h"

#include <gtest/gtest.h>

#include <chrono>
#include <cstdio>
#include <vector>

#include "sampling/chi2.h"
#include "sampling/hash.h"

using namespace nytr;
using namespace nytr::pbs;

namespace {

Vec3 dir_from_angles(float theta_deg, float phi_deg) {
  float t = glm::radians(theta_deg), p = glm::radians(phi_deg);
  return Vec3(std::sin(t) * std::cos(p), std::sin(t) * std::sin(p), std::cos(t));
}

Lobe lambert(Color R) {
  Lobe l;
  l.type = LobeType::lambert;
  l.lambert = {R};
  return l;
}
Lobe phong(Color kd, Color ks, float n) {
  Lobe l;
  l.type = LobeType::phong;
  l.phong = {kd, ks, n};
  return l;
}
Lobe mirror(Color R) {
  Lobe l;
  l.type = LobeType::mirror;
  l.mirror = {R};
  return l;
}
Lobe dielectric(float eta) {
  Lobe l;
  l.type = LobeType::dielectric;
  l.dielectric = {eta, Color(1.f)};
  return l;
}

Lobe rough_conductor(Color eta, Color k, float alpha) {
  Lobe l;
  l.type = LobeType::rough_conductor;
  l.rough_conductor = {eta, k, alpha};
  return l;
}
Lobe rough_dielectric(float eta, float alpha) {
  Lobe l;
  l.type = LobeType::rough_dielectric;
  l.rough_dielectric = {eta, alpha, Color(1.f)};
  return l;
}
// Lafortune lobes (static: the lobe points at them): a Phong-like lobe, an off-specular one and a
// retro-reflector, each with ρ (n+2)/(2π) as the node compiles it.
LafortuneTerm laf(float cx, float cy, float cz, float n, float rho) {
  return {cx, cy, cz, n, rho * (n + 2.f) * kInv2Pi};
}
const LafortuneTerms kLaf1 = {1, {laf(-1.f, -1.f, 1.f, 20.f, 0.3f)}};
const LafortuneTerms kLaf3 = {
    3, {laf(-1.f, -1.f, 1.f, 20.f, 0.3f), laf(-0.7f, -0.7f, 0.9f, 8.f, 0.2f), laf(0.8f, 0.8f, 0.8f, 5.f, 0.1f)}};
Lobe lafortune(Color kd, int count) {
  Lobe l;
  l.type = LobeType::lafortune;
  l.lafortune = {count == 1 ? &kLaf1 : &kLaf3, kd, Color(1.f, 0.9f, 0.8f)};
  return l;
}
Color gold_eta() { return Color(0.1431189557f, 0.3749570432f, 1.4424785571f); }
Color gold_k() { return Color(3.9831604247f, 2.3857207478f, 1.6032152899f); }

struct Case {
  std::string name;
  std::vector<std::pair<Lobe, Color>> lobes;
};

std::vector<Case> glossy_cases() {
  return {
      {"lambert", {{lambert(Color(0.8f)), Color(1.f)}}},
      {"phong_n1", {{phong(Color(0.3f), Color(0.6f), 1.f), Color(1.f)}}},
      {"phong_n20", {{phong(Color(0.5f), Color(0.5f), 20.f), Color(1.f)}}},
      {"phong_n200_spec_only", {{phong(Color(0.f), Color(0.9f), 200.f), Color(1.f)}}},
      {"mix_lambert_phong",
       {{lambert(Color(0.7f, 0.2f, 0.1f)), Color(0.5f)}, {phong(Color(0.f), Color(1.f), 50.f), Color(0.5f)}}},
      {"rough_gold_a0.1", {{rough_conductor(gold_eta(), gold_k(), 0.1f), Color(1.f)}}},
      {"rough_perfect_a0.5", {{rough_conductor(Color(0.f), Color(0.f), 0.5f), Color(1.f)}}},
      {"rough_gold_a1", {{rough_conductor(gold_eta(), gold_k(), 1.f), Color(1.f)}}},
      {"lafortune_1", {{lafortune(Color(0.4f), 1), Color(1.f)}}},
      {"lafortune_3", {{lafortune(Color(0.3f, 0.2f, 0.1f), 3), Color(1.f)}}},
      // α = 0.2, not 0.1: near normal incidence the narrow refracted lobe takes the harness minutes to
      // integrate (the 1/(wi·m + wo·m/η)² Jacobian); α = 0.1 is covered by the energy tests.
      {"rough_glass_a0.2", {{rough_dielectric(1.5f, 0.2f), Color(1.f)}}},
      {"rough_glass_a0.5", {{rough_dielectric(1.33f, 0.5f), Color(1.f)}}},
      {"rough_glass_a1_inv", {{rough_dielectric(1.f / 1.5f, 1.f), Color(1.f)}}},
      {"mix_lambert_rough_gold",
       {{lambert(Color(0.5f)), Color(0.5f)}, {rough_conductor(gold_eta(), gold_k(), 0.3f), Color(0.5f)}}},
  };
}

BSDF make(const Case& c) {
  BSDF b(Frame(), Vec3(0, 0, 1));
  for (const auto& [lobe, w] : c.lobes) b.add(lobe, w);
  return b;
}

const float kIncident[] = {0.f, 30.f, 60.f, 85.f};
// Incident directions of the chi-square test: above, and one below the surface (two-sided lobes,
// and light arriving from inside a rough dielectric). 3° rather than 0°: at normal incidence a
// narrow refracted lobe sits on the pole, where the harness integrates slowly (chi2.h).
const float kIncidentChi2[] = {3.f, 30.f, 60.f, 85.f, 140.f};
constexpr int kFamily = 14 * 5;  // Šidák correction over every chi-square test in this file

}  // namespace

// One test per case (ctest runs them in parallel).
class BsdfChi2Case : public ::testing::TestWithParam<int> {};

TEST_P(BsdfChi2Case, SamplerMatchesDensity) {
  const Case c = glossy_cases()[size_t(GetParam())];
  BSDF b = make(c);
  for (float theta : kIncidentChi2) {
    Vec3 wo = dir_from_angles(theta, 20.f);
    auto t0 = std::chrono::steady_clock::now();
    sampling::Chi2Options o;
    o.samples = 300000;
    o.test_count = kFamily;
    o.theta_bins = 20;
    o.phi_bins = 40;
    auto r = sampling::chi2_sphere(
        [&](Vec2 u, float uc) -> std::optional<Vec3> {
          auto s = b.sample(wo, uc, u);
          if (!s) return std::nullopt;
          return s->wi;
        },
        [&](const Vec3& wi) { return double(b.pdf(wo, wi)); }, o);
    EXPECT_TRUE(r.passed) << c.name << " theta_o=" << theta << ": " << r.report;
    EXPECT_LE(r.pdf_integral, 1.0 + 2e-3) << c.name;
    // The sampler returns a direction exactly as often as the density integrates to.
    EXPECT_NEAR(r.sample_fraction, r.pdf_integral, 0.01) << c.name << " theta_o=" << theta;
    if (getenv("NYTR_CHI2_TIMING"))
      std::printf("%s %g: %.2f s\n", c.name.c_str(), theta,
                  std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  }
}

INSTANTIATE_TEST_SUITE_P(AllLobes, BsdfChi2Case, ::testing::Range(0, int(glossy_cases().size())),
                         [](const ::testing::TestParamInfo<int>& i) {
                           std::string n = glossy_cases()[size_t(i.param)].name;
                           for (char& ch : n)
                             if (!std::isalnum(static_cast<unsigned char>(ch))) ch = '_';
                           return n;
                         });

TEST(BsdfChi2, WrongDensityIsDetected) {
  // The harness must be able to fail: a Phong sampler checked against the Lambert density.
  BSDF b = make({"phong", {{phong(Color(0.f), Color(1.f), 20.f), Color(1.f)}}});
  Vec3 wo = dir_from_angles(30.f, 0.f);
  sampling::Chi2Options o;
  o.samples = 200000;
  auto r = sampling::chi2_sphere(
      [&](Vec2 u, float uc) -> std::optional<Vec3> {
        auto s = b.sample(wo, uc, u);
        return s ? std::optional<Vec3>(s->wi) : std::nullopt;
      },
      [&](const Vec3& wi) { return wi.z > 0 ? double(wi.z * kInvPi) : 0.0; }, o);
  EXPECT_FALSE(r.passed);
}

TEST(Bsdf, SampleWeightAgreesWithEvalAndPdf) {
  sampling::Pcg32 rng(7);
  for (const Case& c : glossy_cases()) {
    BSDF b = make(c);
    for (float theta : kIncidentChi2) {
      Vec3 wo = dir_from_angles(theta, 50.f);
      for (int i = 0; i < 2000; ++i) {
        auto s = b.sample(wo, rng.next_float(), Vec2(rng.next_float(), rng.next_float()));
        if (!s) continue;
        float pdf = b.pdf(wo, s->wi);
        Color f = b.f(wo, s->wi);
        float pdf2 = 0.f;
        Color f2 = b.f_pdf(wo, s->wi, &pdf2);
        ASSERT_FLOAT_EQ(pdf2, pdf) << c.name;
        for (int k = 0; k < 3; ++k) ASSERT_FLOAT_EQ(f2[k], f[k]) << c.name;
        ASSERT_NEAR(s->pdf, pdf, 1e-4f * std::max(1.f, pdf)) << c.name;
        Color expect = f * std::abs(s->wi.z) / pdf;
        for (int k = 0; k < 3; ++k) ASSERT_NEAR(s->weight[k], expect[k], 1e-3f * std::max(1.f, expect[k])) << c.name;
      }
    }
  }
}

TEST(Bsdf, Reciprocity) {
  sampling::Pcg32 rng(11);
  for (const Case& c : glossy_cases()) {
    BSDF b = make(c);
    for (int i = 0; i < 5000; ++i) {
      Vec3 a = dir_from_angles(89.f * rng.next_float(), 360.f * rng.next_float());
      Vec3 d = dir_from_angles(89.f * rng.next_float(), 360.f * rng.next_float());
      Color f1 = b.f(a, d), f2 = b.f(d, a);
      for (int k = 0; k < 3; ++k) ASSERT_NEAR(f1[k], f2[k], 1e-4f * std::max(1.f, f1[k])) << c.name;
    }
  }
}

// Directional albedo ∫ f cos dωi by Monte Carlo over the sampler's weights; its noise gives the
// tolerance (4 standard errors).
static Color furnace(const BSDF& b, const Vec3& wo, TransportMode mode, int n, Color* stderr_out) {
  sampling::Pcg32 rng(3);
  Color sum(0.f), sum2(0.f);
  for (int i = 0; i < n; ++i) {
    auto s = b.sample(wo, rng.next_float(), Vec2(rng.next_float(), rng.next_float()), mode);
    Color w = s ? s->weight : Color(0.f);
    sum += w;
    sum2 += w * w;
  }
  Color mean = sum / float(n);
  *stderr_out = glm::sqrt(glm::max(Color(0.f), sum2 / float(n) - mean * mean) / float(n));
  return mean;
}

TEST(Bsdf, WhiteFurnaceAlbedoAtMostOne) {
  for (const Case& c : glossy_cases()) {
    BSDF b = make(c);
    for (float theta : kIncidentChi2) {
      Color se;
      // Importance mode: no 1/η² radiance scaling, so a transmitting lobe's albedo is its energy.
      Color a = furnace(b, dir_from_angles(theta, 0.f), TransportMode::importance, 200000, &se);
      for (int k = 0; k < 3; ++k) EXPECT_LE(a[k], 1.f + 4.f * se[k] + 1e-4f) << c.name << " theta=" << theta;
    }
  }
  // Lossless: an albedo-1 Lambert reflects everything.
  Color se;
  Color a = furnace(make({"l", {{lambert(Color(1.f)), Color(1.f)}}}), dir_from_angles(40.f, 0.f),
                    TransportMode::radiance, 100000, &se);
  EXPECT_NEAR(a.r, 1.f, 1e-5f);
}

TEST(Bsdf, MirrorAndDielectricAreLossless) {
  for (float theta : kIncident) {
    Vec3 wo = dir_from_angles(theta, 10.f);
    Color se;
    Color m = furnace(make({"m", {{mirror(Color(1.f)), Color(1.f)}}}), wo, TransportMode::radiance, 1000, &se);
    EXPECT_NEAR(m.r, 1.f, 1e-6f);
    // In importance mode (no 1/η² radiance scaling) a clear dielectric conserves energy exactly.
    for (float eta : {1.33f, 1.5f, 2.4f}) {
      BSDF b = make({"d", {{dielectric(eta), Color(1.f)}}});
      Color d = furnace(b, wo, TransportMode::importance, 20000, &se);
      EXPECT_NEAR(d.r, 1.f, 1e-5f) << "eta " << eta << " theta " << theta;
      Vec3 inside = Vec3(wo.x, wo.y, -wo.z);
      Color d2 = furnace(b, inside, TransportMode::importance, 20000, &se);
      EXPECT_NEAR(d2.r, 1.f, 1e-5f) << "from inside, eta " << eta << " theta " << theta;
    }
  }
}

TEST(Bsdf, DielectricFresnelAndSnell) {
  EXPECT_NEAR(fresnel_dielectric(1.f, 1.5f), 0.04f, 1e-6f);
  EXPECT_NEAR(fresnel_dielectric(-1.f, 1.5f), 0.04f, 1e-6f);
  EXPECT_FLOAT_EQ(fresnel_dielectric(-0.2f, 1.5f), 1.f);  // beyond the critical angle from inside
  EXPECT_NEAR(fresnel_dielectric(0.f, 1.5f), 1.f, 1e-6f);
  DielectricLobe glass{1.5f, Color(1.f)};
  Vec3 wo = dir_from_angles(45.f, 0.f);
  // uc close to 1 picks refraction.
  auto s = glass.sample(wo, 0.999f, Vec2(0.f), TransportMode::radiance);
  ASSERT_TRUE(s);
  EXPECT_TRUE(s->flags & kTransmission);
  float sin_i = std::sqrt(1 - wo.z * wo.z), sin_t = std::sqrt(1 - s->wi.z * s->wi.z);
  EXPECT_NEAR(sin_i, 1.5f * sin_t, 1e-5f);
  EXPECT_LT(s->wi.z, 0.f);
  EXPECT_NEAR(s->weight.r, 1.f / (1.5f * 1.5f), 1e-5f);  // radiance scaling entering glass
  auto adj = glass.sample(wo, 0.999f, Vec2(0.f), TransportMode::importance);
  EXPECT_NEAR(adj->weight.r, 1.f, 1e-6f);  // the light response does not scale
  // Reversibility: refracting the refracted direction back gives the original.
  auto back = glass.sample(s->wi, 0.999f, Vec2(0.f), TransportMode::importance);
  ASSERT_TRUE(back);
  EXPECT_NEAR(back->wi.x, wo.x, 1e-4f);
  EXPECT_NEAR(back->wi.y, wo.y, 1e-4f);
  EXPECT_NEAR(back->wi.z, wo.z, 1e-4f);
}

// The light response of the smooth dielectric against its radiance response, path by path: a
// radiance sample wo -> wi and the importance sample of the reversed direction wi -> wo have the
// same discrete probability (Fresnel is symmetric across the interface), and their throughputs
// differ exactly by the radiance scaling (η_wi / η_wo)², which only radiance carries (Veach 1997,
// §5.2). Through a slab (in, then out) the two scalings cancel, so a camera path and the photon
// path that retraces it carry the same throughput: the dielectric is not why photon caustics
// through glass could come out dimmer than the path tracer's.
TEST(Bsdf, DielectricLightResponseIsTheAdjointOfTheRadianceResponse) {
  sampling::Pcg32 rng(29);
  for (float eta : {1.33f, 1.5f, 2.4f})
    for (int i = 0; i < 2000; ++i) {
      Vec3 wo = dir_from_angles(89.f * rng.next_float(), 360.f * rng.next_float());
      if (i & 1) wo.z = -wo.z;  // from inside
      DielectricLobe glass{eta, Color(0.9f, 0.7f, 0.5f)};
      const float uc = rng.next_float();
      auto r = glass.sample(wo, uc, Vec2(0.f), TransportMode::radiance);
      if (!r) continue;  // total internal reflection has no refraction to pick
      // The same choice from the reversed direction: reflection stays reflection.
      const bool refracted = bool(r->flags & kTransmission);
      auto l = glass.sample(r->wi, refracted ? 0.9999999f : 0.f, Vec2(0.f), TransportMode::importance);
      ASSERT_TRUE(l) << "eta " << eta << " wo " << wo.x << " " << wo.y << " " << wo.z;
      ASSERT_EQ(l->flags, r->flags);
      EXPECT_NEAR(l->wi.x, wo.x, 2e-4f);
      EXPECT_NEAR(l->wi.y, wo.y, 2e-4f);
      EXPECT_NEAR(l->wi.z, wo.z, 2e-4f);
      EXPECT_NEAR(l->pdf, r->pdf, 2e-4f) << "Fresnel differs across the interface";
      const float e2 = refracted ? r->eta * r->eta : 1.f;  // (η_wi / η_wo)²
      for (int k = 0; k < 3; ++k) EXPECT_NEAR(l->weight[k], r->weight[k] * e2, 1e-5f * e2);
      if (refracted) {
        // Out again from the far side: the scaling is the inverse, so a path that enters and leaves
        // the glass carries the same throughput as a camera path and as a photon path.
        auto out = glass.sample(Vec3(-r->wi.x, -r->wi.y, r->wi.z), 0.9999999f, Vec2(0.f), TransportMode::radiance);
        if (out && (out->flags & kTransmission)) {
          EXPECT_NEAR(out->eta * r->eta, 1.f, 1e-5f);
        }
      }
    }
}

TEST(Bsdf, GeometricNormalStopsLightLeaks) {
  // Shading normal tilted away from the geometric normal: no reflection towards directions under
  // the true surface.
  Vec3 ng(0, 0, 1);
  Vec3 ns = glm::normalize(Vec3(0.5f, 0, 1));
  BSDF b(Frame(ns), ng);
  b.add(lambert(Color(0.8f)), Color(1.f));
  Vec3 wo = glm::normalize(Vec3(0.2f, 0.f, 1.f));
  Vec3 below = glm::normalize(Vec3(0.9f, 0.f, -0.1f));  // above the shading plane, below the surface
  ASSERT_GT(glm::dot(below, ns), 0.f);
  EXPECT_TRUE(is_black(b.f(wo, below)));
}

TEST(Bsdf, EmptyAndBlackLobesAreSkipped) {
  BSDF b(Frame(), Vec3(0, 0, 1));
  b.add(lambert(Color(0.f)), Color(1.f));
  EXPECT_EQ(b.lobe_count(), 0);
  EXPECT_FALSE(b.sample(Vec3(0, 0, 1), 0.5f, Vec2(0.5f)).has_value());
  b.add(mirror(Color(1.f)), Color(0.5f));
  EXPECT_EQ(b.lobe_count(), 1);
  auto s = b.sample(Vec3(0, 0, 1), 0.5f, Vec2(0.5f));
  ASSERT_TRUE(s);
  EXPECT_TRUE(s->is_specular());
  EXPECT_NEAR(s->weight.r, 0.5f, 1e-6f);
  EXPECT_NEAR(b.albedo().r, 0.5f, 1e-6f);
}
