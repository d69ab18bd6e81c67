// Light sampling: densities against sampled histograms (chi-square), and radiometry of each type.
#include "lights/lights.h"

#include <gtest/gtest.h>

#include "pbs/graph.h"
#include "sampling/chi2.h"
#include "sampling/hash.h"
#include "sampling/spherical.h"

using namespace nytr;
using namespace nytr::lights;

namespace {

std::shared_ptr<imageio::Image> test_image(int w, int h) {
  auto img = std::make_shared<imageio::Image>();
  img->width = w;
  img->height = h;
  img->rgb.resize(size_t(w * h * 3));
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      for (int c = 0; c < 3; ++c)
        img->rgb[size_t((y * w + x) * 3 + c)] = (x == 3 && y == 2) ? 50.f : 0.1f + 0.05f * float((x * 7 + y * 3) % 5);
  return img;
}

}  // namespace

TEST(Lights, EnvironmentMapSamplingMatchesDensity) {
  EnvironmentMap env(test_image(16, 8), Color(1.f), Mat4(1.f));
  Light l;
  l.type = LightType::image_environment;
  l.env = &env;
  LightSet set;
  set.add(l);
  set.finalize(Bounds3{});
  // Tested in the map's (u, v) domain, where the density is piecewise constant: on the sphere it
  // has an integrable 1/sin θ singularity at the poles that numerical bin integration cannot
  // resolve. pdf_uv = pdf_ω · 2π² sin θ.
  sampling::Chi2Options o;
  o.samples = 400000;
  o.theta_bins = 32;
  o.phi_bins = 64;
  auto r = sampling::chi2_square(
      [&](Vec2 u, float) -> std::optional<Vec2> {
        auto s = set.sample_Li(set[0], Vec3(0.f), u);
        if (!s) return std::nullopt;
        // The sampled radiance is the map's value in that direction.
        EXPECT_NEAR(s->L.r, env.eval(s->wi).r, 1e-4f);
        EXPECT_FLOAT_EQ(s->pdf, env.pdf(s->wi));
        EXPECT_FLOAT_EQ(s->pdf, set.pdf_Li(set[0], Vec3(0.f), s->wi, kInfinity));
        return sampling::direction_to_latlong(s->wi);
      },
      [&](const Vec2& uv) {
        Vec3 w = sampling::latlong_to_direction(uv);
        // sin θ of the direction pdf() sees (not of uv, which differs by rounding at the poles).
        double sin_theta = std::sin(double(sampling::direction_to_latlong(w).y) * kPi);
        return double(env.pdf(w)) * 2.0 * kPi * kPi * std::max(0.0, sin_theta);
      },
      o);
  EXPECT_TRUE(r.passed) << r.report;
  EXPECT_NEAR(r.pdf_integral, 1.0, 2e-3);
  // The bright texel is where the samples go: its share of the weight is its share of the samples.
}

TEST(Lights, TriangleLightSolidAngleDensity) {
  auto mat = pbs::compile_material(
      nlohmann::json::parse(R"({"nodes": {"e": {"type": "emission", "color": 2}}, "output": "e"})"), "e", "t", "", ".");
  Light l;
  l.type = LightType::triangle;
  l.v0 = Vec3(-1, 1, -1);
  l.v1 = Vec3(1, 1, -1);
  l.v2 = Vec3(0, 1, 1);  // normal (0,-1,0)... by winding: (v1-v0)x(v2-v0) = (2,0,0)x(1,0,2) = (0,-4,0)
  l.material = &mat;
  LightSet set;
  set.add(l);
  set.finalize(Bounds3{});
  EXPECT_NEAR(set[0].area, 2.f, 1e-6f);
  EXPECT_NEAR(set[0].normal.y, -1.f, 1e-6f);
  Vec3 p(0.2f, 0.f, 0.1f);
  sampling::Chi2Options o;
  o.samples = 300000;
  auto r = sampling::chi2_sphere(
      [&](Vec2 u, float) -> std::optional<Vec3> {
        auto s = set.sample_Li(set[0], p, u);
        if (!s) return std::nullopt;
        EXPECT_NEAR(s->L.r, 2.f, 1e-6f);
        return s->wi;
      },
      [&](const Vec3& w) -> double {
        // Density of a direction: where the ray from p hits the triangle's plane y = 1.
        if (w.y <= 0.f) return 0.0;
        float t = (1.f - p.y) / w.y;
        Vec3 q = p + w * t;
        Vec3 e1 = l.v1 - l.v0, e2 = l.v2 - l.v0, d = q - l.v0;
        // barycentrics in the xz plane
        float den = e1.x * e2.z - e1.z * e2.x;
        float b1 = (d.x * e2.z - d.z * e2.x) / den, b2 = (e1.x * d.z - e1.z * d.x) / den;
        if (b1 < 0 || b2 < 0 || b1 + b2 > 1) return 0.0;
        return double(set.pdf_Li(set[0], p, w, t));
      },
      o);
  EXPECT_TRUE(r.passed) << r.report;
  EXPECT_NEAR(r.pdf_integral, 1.0, 5e-3);
  // Seen from behind, a one-sided emitter gives nothing.
  EXPECT_FALSE(set.sample_Li(set[0], Vec3(0, 2, 0), Vec2(0.3f, 0.3f)).has_value());
}

TEST(Lights, DeltaLightsRadiometry) {
  LightSet set;
  Light p;
  p.type = LightType::point;
  p.position = Vec3(0, 2, 0);
  p.intensity = Color(8.f);
  set.add(p);
  Light d;
  d.type = LightType::directional;
  d.axis = Vec3(0, 1, 0);
  d.irradiance = Color(3.f);
  set.add(d);
  Light s;
  s.type = LightType::spot;
  s.position = Vec3(0, 1, 0);
  s.axis = Vec3(0, -1, 0);
  s.intensity = Color(5.f);
  s.cos_outer = std::cos(glm::radians(30.f));
  s.cos_inner = std::cos(glm::radians(20.f));
  set.add(s);
  set.finalize(Bounds3{});
  auto a = set.sample_Li(set[0], Vec3(0.f), Vec2(0.5f));
  ASSERT_TRUE(a && a->delta);
  EXPECT_NEAR(a->L.r, 2.f, 1e-6f);  // I / r²
  EXPECT_NEAR(a->dist, 2.f, 1e-6f);
  auto b = set.sample_Li(set[1], Vec3(0.f), Vec2(0.5f));
  EXPECT_NEAR(b->L.r, 3.f, 1e-6f);
  EXPECT_TRUE(std::isinf(b->dist));
  EXPECT_NEAR(set.sample_Li(set[2], Vec3(0.f), Vec2(0.5f))->L.r, 5.f, 1e-5f);        // on axis
  EXPECT_FALSE(set.sample_Li(set[2], Vec3(1.f, 0.f, 0.f), Vec2(0.5f)).has_value());  // 45°: outside
  // Choice in proportion to power.
  float pmf_sum = 0;
  for (int i = 0; i < 3; ++i) pmf_sum += set.choice_pmf(i);
  EXPECT_NEAR(pmf_sum, 1.f, 1e-5f);
}

TEST(Lights, SunWithAngularSizeGivesItsIrradiance) {
  // ∫ L cos dω over the sun's disk equals the irradiance (normal incidence), by Monte Carlo.
  LightSet set;
  Light d;
  d.type = LightType::directional;
  d.axis = Vec3(0, 0, 1);
  d.irradiance = Color(1000.f);
  d.cos_max = std::cos(glm::radians(0.53f / 2));
  set.add(d);
  set.finalize(Bounds3{});
  sampling::Pcg32 rng(1);
  double E = 0;
  const int n = 20000;
  for (int i = 0; i < n; ++i) {
    auto s = set.sample_Li(set[0], Vec3(0.f), Vec2(rng.next_float(), rng.next_float()));
    ASSERT_TRUE(s);
    E += s->L.r * s->wi.z / s->pdf;
    ASSERT_NEAR(set.pdf_Li(set[0], Vec3(0.f), s->wi, kInfinity), s->pdf, 1e-3f * s->pdf);
  }
  EXPECT_NEAR(E / n, 1000.0, 0.1);
  EXPECT_EQ(set.escaped_lights().size(), 1u);
}
