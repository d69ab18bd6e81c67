// Model-specific checks of the lobes in lobes/ (the shared chi-square, reciprocity and furnace
// checks of every lobe are in bsdf_test.cpp): Fresnel for complex IOR, microfacet normalisation,
// the documented single-scattering energy loss, and the adjoint relation of the light response.
#include <gtest/gtest.h>

#include <cstdio>

#include "pbs/bsdf.h"
#include "sampling/hash.h"
#include "sampling/warps.h"

using namespace nytr;
using namespace nytr::pbs;

namespace {
Vec3 dir(float theta_deg, float phi_deg) {
  float t = glm::radians(theta_deg), p = glm::radians(phi_deg);
  return Vec3(std::sin(t) * std::cos(p), std::sin(t) * std::sin(p), std::cos(t));
}

// Mean and standard error of the sampler's weights (the directional albedo) in importance mode.
template <class L>
std::pair<Color, Color> albedo(const L& lobe, const Vec3& wo, int n) {
  sampling::Pcg32 rng(5);
  glm::dvec3 s(0.0), s2(0.0);  // double: a float sum of 1e6 terms is biased by rounding
  for (int i = 0; i < n; ++i) {
    auto r = lobe.sample(wo, rng.next_float(), Vec2(rng.next_float(), rng.next_float()), TransportMode::importance);
    glm::dvec3 w = r ? glm::dvec3(r->weight) : glm::dvec3(0.0);
    s += w;
    s2 += w * w;
  }
  glm::dvec3 m = s / double(n);
  return {Color(m), Color(glm::sqrt(glm::max(glm::dvec3(0.0), s2 / double(n) - m * m) / double(n)))};
}
}  // namespace

TEST(Conductor, FresnelComplexIor) {
  // k = 0 is the dielectric formula; normal incidence is ((n-1)² + k²) / ((n+1)² + k²).
  for (float c : {1.f, 0.7f, 0.3f, 0.05f})
    EXPECT_NEAR(fresnel_conductor(c, 1.5f, 0.f), fresnel_dielectric(c, 1.5f), 1e-5f);
  Color eta, k;
  ASSERT_TRUE(conductor_preset("gold", &eta, &k));
  Color F0 = fresnel_conductor(1.f, eta, k);
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(F0[i], (sqr(eta[i] - 1) + sqr(k[i])) / (sqr(eta[i] + 1) + sqr(k[i])), 1e-5f);
  EXPECT_GT(F0.r, F0.b);                                        // gold is yellow
  EXPECT_NEAR(fresnel_conductor(0.f, eta.r, k.r), 1.f, 1e-5f);  // grazing: total reflection
  ASSERT_TRUE(conductor_preset("aluminium", &eta, &k));
  EXPECT_GT(fresnel_conductor(1.f, eta, k).b, 0.9f);
  ASSERT_TRUE(conductor_preset("perfect", &eta, &k));
  EXPECT_EQ(fresnel_conductor(0.4f, eta, k), Color(1.f));
  EXPECT_FALSE(conductor_preset("unobtainium", &eta, &k));
}

TEST(Conductor, SmoothIsMirrorTimesFresnel) {
  Color eta, k;
  conductor_preset("copper", &eta, &k);
  ConductorLobe l{eta, k};
  for (float th : {0.f, 45.f, 80.f}) {
    Vec3 wo = dir(th, 30.f);
    auto s = l.sample(wo, 0.5f, Vec2(0.5f), TransportMode::radiance);
    ASSERT_TRUE(s);
    EXPECT_TRUE(s->is_specular());
    EXPECT_NEAR(s->wi.z, wo.z, 1e-6f);
    EXPECT_NEAR(s->wi.x, -wo.x, 1e-6f);
    Color F = fresnel_conductor(wo.z, eta, k);
    for (int i = 0; i < 3; ++i) EXPECT_FLOAT_EQ(s->weight[i], F[i]);
  }
  ConductorLobe perfect{Color(0.f), Color(0.f)};  // lossless
  EXPECT_EQ(perfect.sample(dir(70.f, 0.f), 0.5f, Vec2(0.5f), TransportMode::radiance)->weight, Color(1.f));
}

TEST(Microfacet, DistributionsAreNormalised) {
  // ∫ D(m) cos θm dωm = 1 and ∫ D_wo(m) dωm = 1, by Monte Carlo over the uniform hemisphere.
  sampling::Pcg32 rng(9);
  for (float alpha : {0.1f, 0.5f, 1.f}) {
    GGX d{alpha};
    const int n = 400000;
    for (float th : {0.f, 50.f, 80.f}) {
      Vec3 wo = dir(th, 10.f);
      double sD = 0, sV = 0, sD2 = 0;
      for (int i = 0; i < n; ++i) {
        // Cosine-power importance for narrow lobes: sample m from D cos itself for the first
        // integral is circular, so use the uniform hemisphere with many samples and a loose bound.
        Vec3 m = sampling::square_to_uniform_hemisphere(Vec2(rng.next_float(), rng.next_float()));
        double v = d.D(m) * m.z / sampling::uniform_hemisphere_pdf(m);
        sD += v;
        sD2 += v * v;
        // Only facets facing wo are visible.
        if (glm::dot(wo, m) > 0.f) sV += d.D_visible(wo, m) / sampling::uniform_hemisphere_pdf(m);
      }
      double mean = sD / n, se = std::sqrt(std::max(0.0, sD2 / n - mean * mean) / n);
      EXPECT_NEAR(mean, 1.0, 5 * se + 1e-3) << "alpha " << alpha;
      EXPECT_NEAR(sV / n, 1.0, 10 * se + 2e-3) << "alpha " << alpha << " theta " << th;
    }
  }
}

// The single-scattering loss of GGX: with F = 1 the albedo is 1 minus the energy that would scatter
// again between facets (Heitz et al. 2016; Kulla & Conty 2017 report losses up to ~60% at α = 1).
// Measured with 2e6 samples of this sampler (standard error ≤ 3e-4), and cross-checked by the
// chi-square and eval/pdf tests that tie the sampler's weights to ∫ f cos:
//
//   rough_conductor, F = 1     θo = 0°    θo = 60°   θo = 85°
//   α = 0.1                    0.9883     0.9692     0.8864
//   α = 0.5                    0.6883     0.6987     0.8722
//   α = 1.0                    0.3069     0.4511     0.7804
//
// (at α = 1, D is uniform in projected solid angle and half the mirrored directions fall under the
// horizon). The test asserts albedo ≤ 1 and the documented value within 5 standard errors + 1e-3.
TEST(Microfacet, RoughConductorSingleScatteringLoss) {
  struct Row {
    float alpha, theta, documented;
  };
  const Row rows[] = {
      {0.1f, 0.f, 0.9883f},  {0.1f, 60.f, 0.9692f}, {0.1f, 85.f, 0.8864f}, {0.5f, 0.f, 0.6883f},  {0.5f, 60.f, 0.6987f},
      {0.5f, 85.f, 0.8722f}, {1.0f, 0.f, 0.3069f},  {1.0f, 60.f, 0.4511f}, {1.0f, 85.f, 0.7804f},
  };
  for (const Row& r : rows) {
    RoughConductorLobe l{Color(0.f), Color(0.f), r.alpha};
    auto [a, se] = albedo(l, dir(r.theta, 0.f), 400000);
    std::printf("rough_conductor F=1 alpha=%.1f theta_o=%2.0f: albedo %.4f +- %.4f\n", r.alpha, r.theta, a.r, se.r);
    EXPECT_LE(a.r, 1.f + 4.f * se.r);
    EXPECT_NEAR(a.r, r.documented, 5.f * se.r + 1e-3f) << "alpha " << r.alpha << " theta " << r.theta;
  }
}

// Rough dielectric, η = 1.5, importance mode (energy): reflection + transmission, single scattering.
//   α = 0.1: 0.9990 (θo = 0°), 0.9923 (60°), 0.9745 (140°, from inside)
//   α = 0.5: 0.9679, 0.8926, 0.6990        α = 1.0: 0.8933, 0.7417, 0.4805
TEST(Microfacet, RoughDielectricEnergyAndAdjoint) {
  sampling::Pcg32 rng(13);
  for (float alpha : {0.1f, 0.5f, 1.f}) {
    RoughDielectricLobe l{1.5f, alpha, Color(1.f)};
    for (float th : {0.f, 60.f, 140.f}) {
      auto [a, se] = albedo(l, dir(th, 0.f), 400000);
      std::printf("rough_dielectric alpha=%.1f theta_o=%3.0f: albedo %.4f +- %.4f\n", alpha, th, a.r, se.r);
      EXPECT_LE(a.r, 1.f + 4.f * se.r);
      EXPECT_GE(a.r, 0.47f);  // the lowest documented value (α = 1 from inside) less 5 standard errors
    }
    // The light response is the adjoint: f_importance(wi, wo) = f_radiance(wo, wi) for refraction
    // (Veach 1997, §5.2), and reflection is the same in both modes.
    for (int i = 0; i < 2000; ++i) {
      Vec3 wo = dir(89.f * rng.next_float(), 360.f * rng.next_float());
      Vec3 wi = dir(180.f - 89.f * rng.next_float(), 360.f * rng.next_float());
      float fr = l.f(wo, wi, TransportMode::radiance).r, fi = l.f(wi, wo, TransportMode::importance).r;
      ASSERT_NEAR(fr, fi, 1e-3f * std::max(1.f, fr));
      Vec3 wr = dir(89.f * rng.next_float(), 360.f * rng.next_float());
      ASSERT_FLOAT_EQ(l.f(wo, wr, TransportMode::radiance).r, l.f(wo, wr, TransportMode::importance).r);
    }
  }
}

TEST(Lafortune, PhongLikeLobePeaksAtMirrorAndIsReciprocal) {
  LafortuneTerms t{1, {{-1.f, -1.f, 1.f, 30.f, 0.5f * 32.f * kInv2Pi}}};
  LafortuneLobe l{&t, Color(0.f), Color(1.f)};
  Vec3 wo = dir(40.f, 0.f);
  Color peak = l.f(wo, reflect_z(wo));
  EXPECT_NEAR(peak.r, 0.5f * 32.f * kInv2Pi, 1e-5f);  // bracket = 1 at the mirror direction
  EXPECT_LT(l.f(wo, dir(10.f, 0.f)).r, peak.r);
  // Retro-reflection: Cx = Cy > 0 peaks back towards the viewer.
  LafortuneTerms r{1, {{1.f, 1.f, 1.f, 10.f, 1.f}}};
  LafortuneLobe retro{&r, Color(0.f), Color(1.f)};
  EXPECT_GT(retro.f(wo, wo).r, retro.f(wo, reflect_z(wo)).r);
}

TEST(Lobes, ViewResponse) {
  BSDF b(Frame(), Vec3(0, 0, 1));
  Lobe d;
  d.type = LobeType::lambert;
  d.lambert = {Color(0.6f)};
  b.add(d, Color(0.5f));
  Lobe g;
  g.type = LobeType::rough_conductor;
  g.rough_conductor = {Color(0.f), Color(0.f), 0.2f};
  b.add(g, Color(0.5f));
  ViewResponse v = b.view_response();
  EXPECT_NEAR(v.diffuse.r, 0.3f, 1e-6f);
  EXPECT_NEAR(v.specular.r, 0.5f, 1e-6f);
  EXPECT_NEAR(v.exponent, 2.f / 0.04f - 2.f, 1e-3f);
}
