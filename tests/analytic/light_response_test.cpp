// The light response of every non-delta lobe (pbs::TransportMode::importance, what light subpaths
// of lt and bdpt scatter with): it is the adjoint of the BSDF, f*(wo, wi) = f(wi, wo) (Veach 1997
// §3.7), its sampler draws the density pdf(wo, wi) (chi-square against it), and its sample weight
// is f*(wo, wi) |cos θi| / pdf. For the refracting lobes this is where the modes differ (the
// 1/η² radiance scaling belongs to radiance only).
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "pbs/bsdf.h"
#include "sampling/chi2.h"
#include "sampling/hash.h"

using namespace nytr;
using namespace nytr::pbs;

namespace {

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
LafortuneTerm laf(float cx, float cy, float cz, float n, float rho) {
  return {cx, cy, cz, n, rho * (n + 2.f) * kInv2Pi};
}
const LafortuneTerms kLaf = {2, {laf(-1.f, -1.f, 1.f, 20.f, 0.3f), laf(0.8f, 0.8f, 0.8f, 5.f, 0.1f)}};
Lobe lafortune(Color kd) {
  Lobe l;
  l.type = LobeType::lafortune;
  l.lafortune = {&kLaf, kd, Color(1.f, 0.9f, 0.8f)};
  return l;
}

struct Case {
  std::string name;
  std::vector<std::pair<Lobe, Color>> lobes;
};
std::vector<Case> cases() {
  const Color gold_eta(0.1431f, 0.3750f, 1.4425f), gold_k(3.9832f, 2.3857f, 1.6032f);
  return {
      {"lambert", {{lambert(Color(0.8f)), Color(1.f)}}},
      {"phong", {{phong(Color(0.3f), Color(0.6f), 20.f), Color(1.f)}}},
      {"rough_gold", {{rough_conductor(gold_eta, gold_k, 0.3f), Color(1.f)}}},
      {"lafortune", {{lafortune(Color(0.3f, 0.2f, 0.1f)), Color(1.f)}}},
      {"rough_glass", {{rough_dielectric(1.5f, 0.5f), Color(1.f)}}},
      {"rough_glass_inv", {{rough_dielectric(1.f / 1.33f, 0.7f), Color(1.f)}}},
      {"mix", {{lambert(Color(0.5f)), Color(0.5f)}, {rough_conductor(gold_eta, gold_k, 0.2f), Color(0.5f)}}},
  };
}

BSDF make(const Case& c) {
  BSDF b(Frame(), Vec3(0, 0, 1));
  for (const auto& [lobe, w] : c.lobes) b.add(lobe, w);
  return b;
}

Vec3 uniform_sphere(sampling::Pcg32& rng) {
  float z = 1.f - 2.f * rng.next_float(), phi = 2.f * kPi * rng.next_float();
  float r = std::sqrt(std::max(0.f, 1.f - z * z));
  return Vec3(r * std::cos(phi), r * std::sin(phi), z);
}

constexpr int kFamily = 7 * 3;  // Šidák over the chi-square tests below

}  // namespace

class LightResponse : public ::testing::TestWithParam<int> {};

TEST_P(LightResponse, IsTheAdjointOfTheBsdf) {
  const Case c = cases()[size_t(GetParam())];
  BSDF b = make(c);
  sampling::Pcg32 rng(uint64_t(GetParam()) + 1);
  int nonzero = 0;
  for (int i = 0; i < 20000; ++i) {
    Vec3 wo = uniform_sphere(rng), wi = uniform_sphere(rng);
    Color imp = b.f(wo, wi, TransportMode::importance), rad = b.f(wi, wo, TransportMode::radiance);
    for (int k = 0; k < 3; ++k) ASSERT_NEAR(imp[k], rad[k], 1e-4f * (1.f + rad[k])) << c.name << " " << i;
    nonzero += max_component(imp) > 0.f;
  }
  EXPECT_GT(nonzero, 1000) << c.name;
}

TEST_P(LightResponse, SamplerAndWeightMatchTheDensityAndValue) {
  const Case c = cases()[size_t(GetParam())];
  BSDF b = make(c);
  for (float theta : {20.f, 70.f, 150.f}) {
    const float t = glm::radians(theta);
    const Vec3 wo(std::sin(t), 0.f, std::cos(t));
    sampling::Chi2Options o;
    o.samples = 200000;
    o.test_count = kFamily;
    sampling::Pcg32 rng(7);
    auto r = sampling::chi2_sphere(
        [&](Vec2 u, float) -> std::optional<Vec3> {
          auto s = b.sample(wo, rng.next_float(), u, TransportMode::importance);
          if (!s || s->is_specular() || !(s->pdf > 0.f)) return std::nullopt;
          // weight = f* |cos θi| / pdf
          Color f = b.f(wo, s->wi, TransportMode::importance);
          Color expect = f * std::abs(s->wi.z) / s->pdf;
          for (int k = 0; k < 3; ++k) EXPECT_NEAR(s->weight[k], expect[k], 2e-3f * (1.f + expect[k])) << c.name;
          return s->wi;
        },
        [&](const Vec3& wi) { return double(b.pdf(wo, wi)); }, o);
    EXPECT_TRUE(r.passed) << c.name << " θo " << theta << ": " << r.report;
  }
}

INSTANTIATE_TEST_SUITE_P(EveryLobe, LightResponse, ::testing::Range(0, 7),
                         [](const ::testing::TestParamInfo<int>& i) { return cases()[size_t(i.param)].name; });

TEST(LightResponse, SmoothDielectricRefractionIsAdjoint) {
  // Delta lobes have no f to compare: the weights. Sampled by the Fresnel term, a refraction's
  // weight is the radiance scaling alone: radiance going from glass (wi inside) out into air (wo)
  // is scaled by (1/1.5)², importance along the reversed path not at all (Veach §5.2).
  Lobe l;
  l.type = LobeType::dielectric;
  l.dielectric = {1.5f, Color(1.f)};
  BSDF b(Frame(), Vec3(0, 0, 1));
  b.add(l, Color(1.f));
  const float t = glm::radians(35.f);
  const Vec3 wo(std::sin(t), 0.f, std::cos(t));
  // uc near 1 chooses transmission (the lobe samples reflection with probability F).
  auto rad = b.sample(wo, 0.999f, Vec2(0.f), TransportMode::radiance);
  ASSERT_TRUE(rad && (rad->flags & kTransmission));
  auto imp = b.sample(rad->wi, 0.999f, Vec2(0.f), TransportMode::importance);
  ASSERT_TRUE(imp && (imp->flags & kTransmission));
  EXPECT_NEAR(imp->wi.x, wo.x, 1e-5f);  // the reversed path
  EXPECT_NEAR(imp->wi.z, wo.z, 1e-5f);
  EXPECT_NEAR(rad->weight.r, 1.f / (1.5f * 1.5f), 1e-4f);
  EXPECT_NEAR(imp->weight.r, 1.f, 1e-4f);
}

TEST(LightResponse, MirrorIsAdjoint) {
  // The delta form of f*(wo, wi) = f(wi, wo): the importance sample from the mirror direction goes
  // back to wo with the weight the radiance sample from wo had, through the BSDF wrapper (frame,
  // side checks), above and below the surface and at grazing angles.
  Lobe l;
  l.type = LobeType::mirror;
  l.mirror = {Color(0.9f, 0.6f, 0.3f)};
  BSDF b(Frame(), Vec3(0, 0, 1));
  b.add(l, Color(1.f));
  for (float theta : {0.f, 30.f, 60.f, 89.f, 120.f, 170.f}) {
    for (float phi : {0.f, 1.f, 4.f}) {
      const float t = glm::radians(theta);
      const Vec3 wo(std::sin(t) * std::cos(phi), std::sin(t) * std::sin(phi), std::cos(t));
      auto rad = b.sample(wo, 0.3f, Vec2(0.2f, 0.7f), TransportMode::radiance);
      ASSERT_TRUE(rad) << theta;
      EXPECT_TRUE(rad->is_specular());
      EXPECT_NEAR(rad->wi.x, -wo.x, 1e-5f);
      EXPECT_NEAR(rad->wi.y, -wo.y, 1e-5f);
      EXPECT_NEAR(rad->wi.z, wo.z, 1e-5f);
      auto imp = b.sample(rad->wi, 0.3f, Vec2(0.2f, 0.7f), TransportMode::importance);
      ASSERT_TRUE(imp) << theta;
      EXPECT_NEAR(imp->wi.x, wo.x, 1e-5f);
      EXPECT_NEAR(imp->wi.y, wo.y, 1e-5f);
      EXPECT_NEAR(imp->wi.z, wo.z, 1e-5f);
      for (int k = 0; k < 3; ++k) {
        EXPECT_NEAR(imp->weight[k], rad->weight[k], 1e-6f) << theta << " " << k;
        EXPECT_NEAR(rad->weight[k], l.mirror.R[k], 1e-6f) << theta << " " << k;
      }
    }
  }
}
