// Light sampling: densities against sampled histograms (chi-square), and radiometry of each type.
#include "lights/lights.h"

#include <gtest/gtest.h>

#include "pbs/graph.h"
#include "sampling/chi2.h"
#include "sampling/hash.h"
#include "sampling/spherical.h"
#include "sampling/warps.h"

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

namespace {

std::shared_ptr<imageio::Image> flat_image(int w, int h, float value) {
  auto img = std::make_shared<imageio::Image>();
  img->width = w;
  img->height = h;
  img->rgb.assign(size_t(w * h * 3), value);
  return img;
}

float unit(int i, int dim) {
  return sampling::bits_to_unit_float(uint32_t(sampling::hash(uint64_t(i), uint64_t(dim))));
}

void set_texel(imageio::Image& img, int x, int y, Color c) {
  float* p = &img.rgb[size_t((y * img.width + x) * 3)];
  p[0] = c.r;
  p[1] = c.g;
  p[2] = c.b;
}

}  // namespace

TEST(Lights, EnvironmentMapClampsNegativeTexelsAndSaysHowMany) {
  auto img = flat_image(8, 4, 0.5f);
  set_texel(*img, 1, 1, Color(-3894.f, 0.2f, 0.2f));
  set_texel(*img, 5, 2, Color(0.1f, -0.5f, -0.5f));  // one texel, however many bad components
  set_texel(*img, 6, 3, Color(std::nanf(""), 0.f, 0.f));
  testing::internal::CaptureStderr();
  EnvironmentMap env(img, Color(1.f), Mat4(1.f), "studio.hdr");
  const std::string err = testing::internal::GetCapturedStderr();
  EXPECT_EQ(env.clamped_texels(), 3u);
  EXPECT_NE(err.find("studio.hdr: 3 of 32 texels"), std::string::npos) << err;
  EXPECT_NE(err.find("set to 0"), std::string::npos) << err;
  // No direction sees a negative value (bilinear lookups included), and none is NaN.
  for (int i = 0; i < 4096; ++i) {
    Vec2 u(unit(i, 1), unit(i, 2));
    Color L = env.eval(sampling::square_to_uniform_sphere(u));
    EXPECT_TRUE(L.r >= 0.f && L.g >= 0.f && L.b >= 0.f) << L.r << " " << L.g << " " << L.b;
  }
  // A clean map says nothing.
  testing::internal::CaptureStderr();
  EnvironmentMap clean(flat_image(8, 4, 0.5f), Color(1.f), Mat4(1.f), "clean.hdr");
  EXPECT_EQ(testing::internal::GetCapturedStderr(), "");
  EXPECT_EQ(clean.clamped_texels(), 0u);
}

TEST(Lights, EnvironmentMapWarnsWhenOneTexelHoldsMostPower) {
  auto img = flat_image(64, 32, 0.01f);
  set_texel(*img, 20, 10, Color(1e5f));  // 1e5 against 2047 texels of 0.01: 99.98 %
  testing::internal::CaptureStderr();
  EnvironmentMap sun(img, Color(1.f), Mat4(1.f), "sunny.exr");
  std::string err = testing::internal::GetCapturedStderr();
  EXPECT_GT(sun.max_texel_power_share(), 0.9f);
  EXPECT_NE(err.find("sunny.exr: one texel holds 100 % of the map's power"), std::string::npos) << err;
  // A sky without a sun texel: no warning.
  testing::internal::CaptureStderr();
  auto overcast = flat_image(16, 8, 0.2f);
  set_texel(*overcast, 3, 2, Color(3.f));  // a bright patch, not most of the power
  EnvironmentMap sky(overcast, Color(1.f), Mat4(1.f), "sky.exr");
  err = testing::internal::GetCapturedStderr();
  EXPECT_LT(sky.max_texel_power_share(), 0.5f);
  EXPECT_EQ(err.find("one texel holds"), std::string::npos) << err;
}

TEST(Lights, EnvironmentMapIsBilinearBetweenTexelCentres) {
  // Two columns: 0 and 1. Nearest-texel lookups give only 0 or 1; bilinear ones ramp between the
  // texel centres (u = 0.25 and 0.75) and wrap around at u = 0.
  auto img = flat_image(2, 2, 0.f);
  set_texel(*img, 1, 0, Color(1.f));
  set_texel(*img, 1, 1, Color(1.f));
  EnvironmentMap env(img, Color(1.f), Mat4(1.f));
  auto at = [&](float u) { return env.eval(sampling::latlong_to_direction(Vec2(u, 0.5f))).r; };
  EXPECT_NEAR(at(0.25f), 0.f, 1e-4f);
  EXPECT_NEAR(at(0.75f), 1.f, 1e-4f);
  EXPECT_NEAR(at(0.5f), 0.5f, 1e-3f);
  EXPECT_NEAR(at(0.375f), 0.25f, 1e-3f);
  EXPECT_NEAR(at(0.0f + 1e-4f), 0.5f, 1e-3f);  // wraps: halfway between the last and the first column
}

TEST(Lights, FilteredEnvironmentKeepsTheEstimatorUnbiased) {
  // A sparse map (a few bright texels among zeros): the bilinear radiance spills into zero texels,
  // so the density must be positive there too, and E[L(wi) / pdf(wi)] over sample() must be the
  // integral of L over the sphere, which a fine quadrature gives.
  auto img = flat_image(32, 16, 0.f);
  set_texel(*img, 4, 3, Color(20.f));
  set_texel(*img, 17, 8, Color(5.f, 2.f, 1.f));
  set_texel(*img, 31, 12, Color(8.f));
  EnvironmentMap env(img, Color(1.f), Mat4(1.f));
  double quad = 0;
  const int nt = 1024, np = 2048;
  for (int j = 0; j < nt; ++j) {
    const double theta = (j + 0.5) / nt * kPi;
    for (int i = 0; i < np; ++i) {
      const double phi = (i + 0.5) / np * 2 * kPi;
      Vec3 w = sampling::latlong_to_direction(Vec2(float((i + 0.5) / np), float((j + 0.5) / nt)));
      const float L = luminance(env.eval(w));
      if (L > 0.f) {
        EXPECT_GT(env.pdf(w), 0.f) << "radiance without density at theta " << theta << " phi " << phi;
      }
      quad += double(L) * std::sin(theta) * (kPi / nt) * (2 * kPi / np);
    }
  }
  double mc = 0, mc2 = 0;
  const int n = 400000;
  for (int i = 0; i < n; ++i) {
    Vec2 u(unit(i, 7), unit(i, 8));
    float pdf = 0.f;
    Vec3 w = env.sample(u, &pdf);
    ASSERT_GT(pdf, 0.f);
    const double f = double(luminance(env.eval(w))) / double(pdf);
    mc += f;
    mc2 += f * f;
  }
  mc /= n;
  const double sigma = std::sqrt(std::max(0.0, mc2 / n - mc * mc) / n);
  EXPECT_NEAR(mc, quad, 4 * sigma + 1e-3 * quad) << "sigma " << sigma;
}
