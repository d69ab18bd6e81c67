// Emission sampling (LightSet::sample_Le / pdf_Le): for every light type the mean flux of the
// sampled rays is the light's analytic power, pdf_Le reproduces sample_Le's densities, and the
// directions and positions are distributed as those densities claim (chi-square).
#include <gtest/gtest.h>

#include <glm/gtc/matrix_transform.hpp>

#include "lights/lights.h"
#include "lights/sky.h"
#include "pbs/graph.h"
#include "sampling/chi2.h"
#include "sampling/hash.h"
#include "sampling/spherical.h"

using namespace nytr;
using namespace nytr::lights;

namespace {

// The scene bounds every test uses: centre (1, 2, 3), bounding-sphere radius 2.
Bounds3 test_bounds() {
  Bounds3 b;
  Vec3 h(2.f / std::sqrt(3.f));
  b.extend(Vec3(1, 2, 3) - h);
  b.extend(Vec3(1, 2, 3) + h);
  return b;
}

pbs::CompiledMaterial emitter(const std::string& nodes) {
  return pbs::compile_material(nlohmann::json::parse(R"({"nodes": {)" + nodes + R"(}, "output": "e"})"), "e", "t.json",
                               "/materials/e", ".");
}

Light triangle(const pbs::CompiledMaterial* m, bool two_sided) {
  Light l;
  l.type = LightType::triangle;
  l.v0 = Vec3(0, 0, 0);
  l.v1 = Vec3(1, 0, 0);
  l.v2 = Vec3(0, 1, 0);  // normal +z, area 1/2
  l.uv0 = Vec2(0, 0);
  l.uv1 = Vec2(1, 0);
  l.uv2 = Vec2(0, 1);
  l.material = m;
  l.two_sided = two_sided;
  return l;
}

// Mean red-channel flux of n rays, with its standard error; checks pdf_Le against every sample.
struct FluxEstimate {
  double mean = 0, std_error = 0;
};
FluxEstimate mean_flux(const LightSet& set, const Light& l, int n, uint64_t seed = 7) {
  sampling::Pcg32 rng(seed);
  double sum = 0, sum2 = 0;
  for (int i = 0; i < n; ++i) {
    Vec2 up(rng.next_float(), rng.next_float()), ud(rng.next_float(), rng.next_float());
    auto s = set.sample_Le(l, up, ud);
    double f = 0;
    if (s) {
      EXPECT_NEAR(glm::length(s->dir), 1.f, 1e-5f);
      float pp = -1, pd = -1;
      set.pdf_Le(l, s->p, s->n, s->dir, &pp, &pd);
      EXPECT_NEAR(pp, s->pdf_pos, 1e-4f * s->pdf_pos) << "sample " << i;
      EXPECT_NEAR(pd, s->pdf_dir, 2e-4f * s->pdf_dir) << "sample " << i;
      float cos = glm::dot(s->n, s->n) == 0.f ? 1.f : std::abs(glm::dot(s->n, s->dir));
      f = double(s->Le.r) * cos / (double(s->pdf_pos) * double(s->pdf_dir));
    }
    sum += f;
    sum2 += f * f;
  }
  FluxEstimate e;
  e.mean = sum / n;
  e.std_error = std::sqrt(std::max(0.0, sum2 / n - e.mean * e.mean) / n);
  return e;
}

// The estimate is within 4.5 standard errors of the power (a false alarm once in ~150000 runs;
// the seeds are fixed, so a pass is reproducible), and the standard error itself is small enough
// for the comparison to mean something.
void expect_power(const FluxEstimate& e, double power, double max_relative_error = 0.01) {
  EXPECT_LT(e.std_error, max_relative_error * power) << "too few samples for the test to be sharp";
  EXPECT_NEAR(e.mean, power, 4.5 * e.std_error + 1e-6 * power) << "standard error " << e.std_error;
}

// Direction chi-square: sample_Le's directions against the density pdf_Le gives them.
void expect_directions(const LightSet& set, const Light& l, const Vec3& p_for_pdf, const Vec3& n_for_pdf,
                       int theta_bins = 10) {
  sampling::Chi2Options o;
  o.samples = 200000;
  o.theta_bins = theta_bins;
  o.phi_bins = 2 * theta_bins;
  sampling::Pcg32 rng(11);
  auto r = sampling::chi2_sphere(
      [&](Vec2 u, float) -> std::optional<Vec3> {
        auto s = set.sample_Le(l, Vec2(rng.next_float(), rng.next_float()), u);
        if (!s) return std::nullopt;
        return s->dir;
      },
      [&](const Vec3& w) {
        float pp, pd;
        set.pdf_Le(l, p_for_pdf, n_for_pdf, w, &pp, &pd);
        return double(pd);
      },
      o);
  EXPECT_TRUE(r.passed) << r.report;
  EXPECT_NEAR(r.pdf_integral, r.sample_fraction, 3e-3);
}

// Position chi-square for the distant lights' disk: the point in the disk's own frame, mapped to
// the square [0,1]² over the disk's bounding square; density pdf_pos × (2r)².
void expect_disk_positions(const LightSet& set, const Light& l) {
  const Vec3 c = set.scene_center();
  const float r = set.scene_radius();
  sampling::Pcg32 rng(5);
  sampling::Chi2Options o;
  o.samples = 200000;
  o.theta_bins = o.phi_bins = 12;
  auto res = sampling::chi2_square(
      [&](Vec2 u, float) -> std::optional<Vec2> {
        auto s = set.sample_Le(l, u, Vec2(rng.next_float(), rng.next_float()));
        if (!s) return std::nullopt;
        Vec3 o0 = c - s->dir * r;
        Vec3 d = s->p - o0;
        EXPECT_NEAR(glm::dot(d, s->dir), 0.f, 1e-4f * r);  // on the plane through o0 facing dir
        EXPECT_EQ(s->n, s->dir);
        Frame f(s->dir);
        return Vec2(0.5f + 0.5f * glm::dot(d, f.s) / r, 0.5f + 0.5f * glm::dot(d, f.t) / r);
      },
      [&](const Vec2& q) {
        Vec2 d = (q - Vec2(0.5f)) * 2.f;
        return glm::dot(d, d) <= 1.f ? 4.0 / kPi : 0.0;
      },
      o);
  EXPECT_TRUE(res.passed) << res.report;
  EXPECT_NEAR(res.pdf_integral, 1.0, 2e-3);
}

}  // namespace

TEST(Emission, PointLightFluxAndDirections) {
  LightSet set;
  Light l;
  l.type = LightType::point;
  l.position = Vec3(1, 2, 3);
  l.intensity = Color(3.f, 2.f, 1.f);
  set.add(l);
  set.finalize(test_bounds());
  auto s = set.sample_Le(set[0], Vec2(0.3f), Vec2(0.6f, 0.2f));
  ASSERT_TRUE(s);
  EXPECT_TRUE(s->delta_pos);
  EXPECT_FALSE(s->delta_dir);
  EXPECT_EQ(s->p, l.position);
  EXPECT_EQ(s->n, Vec3(0.f));
  EXPECT_EQ(s->Le, l.intensity);
  expect_power(mean_flux(set, set[0], 20000), 4.0 * kPi * 3.0);
  EXPECT_NEAR(set.power(set[0]), 4.0 * kPi * luminance(l.intensity), 1e-4);
  expect_directions(set, set[0], l.position, Vec3(0.f));
}

TEST(Emission, SpotLightFluxFollowsTheConeFalloff) {
  LightSet set;
  Light l;
  l.type = LightType::spot;
  l.position = Vec3(1, 3, 3);
  l.axis = glm::normalize(Vec3(0.3f, -1.f, 0.2f));
  l.intensity = Color(5.f);
  l.cos_outer = std::cos(glm::radians(40.f));
  l.cos_inner = std::cos(glm::radians(25.f));
  set.add(l);
  set.finalize(test_bounds());
  // ∫ smoothstep over the cosine between the cones is half their difference: the smoothstep's mean.
  const double ci = l.cos_inner, co = l.cos_outer;
  const double power = 2.0 * kPi * ((1.0 - ci) + 0.5 * (ci - co)) * 5.0;
  expect_power(mean_flux(set, set[0], 40000), power);
  EXPECT_NEAR(set.power(set[0]), power, 1e-4 * power);
  // Every sampled direction's radiance is what sample_Li sees from a point along it.
  sampling::Pcg32 rng(3);
  for (int i = 0; i < 200; ++i) {
    auto s = set.sample_Le(set[0], Vec2(0.5f), Vec2(rng.next_float(), rng.next_float()));
    ASSERT_TRUE(s);
    auto li = set.sample_Li(set[0], s->p + s->dir * 2.f, Vec2(0.5f));
    ASSERT_TRUE(li) << i;
    EXPECT_NEAR(li->L.r * 4.f, s->Le.r, 1e-4f);
  }
  expect_directions(set, set[0], l.position, Vec3(0.f), 20);
}

TEST(Emission, DirectionalLightCoversTheSceneWithItsIrradiance) {
  LightSet set;
  Light l;
  l.type = LightType::directional;
  l.axis = glm::normalize(Vec3(0.2f, 1.f, -0.4f));
  l.irradiance = Color(3.f);
  set.add(l);
  set.finalize(test_bounds());
  auto s = set.sample_Le(set[0], Vec2(0.3f, 0.7f), Vec2(0.5f));
  ASSERT_TRUE(s);
  EXPECT_TRUE(s->delta_dir);
  EXPECT_FALSE(s->delta_pos);
  EXPECT_EQ(s->dir, -l.axis);
  const double r = set.scene_radius();
  EXPECT_NEAR(r, 2.0, 1e-5);
  expect_power(mean_flux(set, set[0], 20000), kPi * r * r * 3.0);
  EXPECT_NEAR(set.power(set[0]), kPi * r * r * 3.0, 1e-4);
  expect_disk_positions(set, set[0]);
  // The ray of a disk point through the disk's centre passes through the scene's centre.
  auto c = set.sample_Le(set[0], Vec2(0.5f), Vec2(0.5f));
  EXPECT_NEAR(glm::length(c->p + c->dir * float(r) - set.scene_center()), 0.f, 1e-5f);
}

TEST(Emission, SunWithAngularSize) {
  for (float radius_deg : {0.265f, 10.f}) {
    LightSet set;
    Light l;
    l.type = LightType::directional;
    l.axis = glm::normalize(Vec3(-0.3f, 1.f, 0.5f));
    l.irradiance = Color(1000.f);
    l.cos_max = std::cos(glm::radians(radius_deg));
    set.add(l);
    set.finalize(test_bounds());
    // Radiance L = E / (π sin²θ) over the cone Ω = 2π (1 - cos θ), through a disk of area π r²:
    // 2 E π r² / (1 + cos θ). power() uses E π r², the flux through a disk facing the axis,
    // which agrees up to (1 - cos θ) / 2 (1e-5 for the sun).
    const double r = set.scene_radius(), c = l.cos_max;
    const double power = 2.0 * 1000.0 * kPi * r * r / (1.0 + c);
    expect_power(mean_flux(set, set[0], 20000), power);
    EXPECT_NEAR(set.power(set[0]) / power, 1.0, 0.5 * (1.0 - c) + 1e-5);
    auto s = set.sample_Le(set[0], Vec2(0.5f), Vec2(0.2f, 0.9f));
    ASSERT_TRUE(s);
    EXPECT_FALSE(s->delta_dir || s->delta_pos);
    // Its radiance is what a ray escaping towards the sun sees.
    EXPECT_NEAR(s->Le.r, set.escaped_Le(set[0], -s->dir).r, 1e-3f * s->Le.r);
    if (radius_deg > 1.f) {
      // (The 0.53° sun is narrower than the chi-square harness resolves on the sphere.)
      expect_directions(set, set[0], Vec3(0.f), Vec3(0.f), 40);
      expect_disk_positions(set, set[0]);
    }
  }
}

TEST(Emission, ConstantEnvironment) {
  LightSet set;
  Light l;
  l.type = LightType::constant_environment;
  l.radiance = Color(0.5f);
  set.add(l);
  set.finalize(test_bounds());
  const double r = set.scene_radius();
  expect_power(mean_flux(set, set[0], 20000), 4.0 * kPi * kPi * r * r * 0.5);
  EXPECT_NEAR(set.power(set[0]), 4.0 * kPi * kPi * r * r * 0.5, 1e-3);
  expect_directions(set, set[0], Vec3(0.f), Vec3(0.f));
  expect_disk_positions(set, set[0]);
}

namespace {

std::shared_ptr<imageio::Image> env_image(int w, int h) {
  auto img = std::make_shared<imageio::Image>();
  img->width = w;
  img->height = h;
  img->rgb.resize(size_t(w * h * 3));
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      for (int c = 0; c < 3; ++c)
        img->rgb[size_t((y * w + x) * 3 + c)] = (x == 5 && y == 3) ? 40.f : 0.2f + 0.1f * float((x * 5 + y * 3) % 4);
  return img;
}

// ∫ L dω of a lat-long map (red channel): each texel is constant over its patch of solid angle
// Δφ (cos θ0 - cos θ1).
double map_integral(const imageio::Image& img, double scale) {
  double sum = 0;
  for (int y = 0; y < img.height; ++y) {
    double t0 = kPi * y / img.height, t1 = kPi * (y + 1) / img.height;
    double omega = 2.0 * kPi / img.width * (std::cos(t0) - std::cos(t1));
    for (int x = 0; x < img.width; ++x) sum += img.rgb[size_t((y * img.width + x) * 3)] * scale * omega;
  }
  return sum;
}

// Environment directions, tested in the map's (u, v) domain where their density is piecewise
// constant (as in lights_test.cpp): the light travels along -wi.
void expect_env_directions(const LightSet& set, const Light& l, const EnvironmentMap& env, const Mat4& rotation) {
  glm::mat3 to_map = glm::transpose(glm::mat3(rotation));
  sampling::Chi2Options o;
  o.samples = 300000;
  o.theta_bins = 16;
  o.phi_bins = 32;
  auto r = sampling::chi2_square(
      [&](Vec2 u, float) -> std::optional<Vec2> {
        auto s = set.sample_Le(l, Vec2(0.5f), u);
        if (!s) return std::nullopt;
        return sampling::direction_to_latlong(to_map * -s->dir);
      },
      [&](const Vec2& uv) {
        Vec3 w = glm::mat3(rotation) * sampling::latlong_to_direction(uv);
        float pp, pd;
        set.pdf_Le(l, Vec3(0.f), Vec3(0.f), -w, &pp, &pd);
        double sin_theta = std::sin(double(sampling::direction_to_latlong(to_map * w).y) * kPi);
        return double(pd) * 2.0 * kPi * kPi * std::max(0.0, sin_theta);
      },
      o);
  EXPECT_TRUE(r.passed) << r.report;
  EXPECT_NEAR(r.pdf_integral, 1.0, 3e-3);
}

}  // namespace

TEST(Emission, ImageEnvironment) {
  auto img = env_image(16, 8);
  // Flux with a rotated map; directions in an unrotated one, where the density's steps fall exactly
  // on the histogram's bin edges (rotated, rounding moves them into the bins and the numerical
  // integration of the expected counts subdivides without end).
  Mat4 rot = glm::rotate(Mat4(1.f), 0.7f, Vec3(0.3f, 1.f, 0.2f));
  EnvironmentMap env(img, Color(2.f), rot), env0(img, Color(2.f), Mat4(1.f));
  LightSet set;
  Light l;
  l.type = LightType::image_environment;
  l.env = &env;
  set.add(l);
  set.finalize(test_bounds());
  LightSet set0;
  l.env = &env0;
  set0.add(l);
  set0.finalize(test_bounds());
  const double r = set.scene_radius();
  expect_power(mean_flux(set, set[0], 40000), kPi * r * r * map_integral(*img, 2.0));
  auto s = set.sample_Le(set[0], Vec2(0.1f, 0.8f), Vec2(0.4f, 0.6f));
  ASSERT_TRUE(s);
  EXPECT_EQ(s->Le, env.eval(-s->dir));
  expect_env_directions(set0, set0[0], env0, Mat4(1.f));
  expect_disk_positions(set, set[0]);
}

TEST(Emission, PhysicalSkyAndSun) {
  SkySettings ss;
  ss.width = 64;
  ss.sun_elevation_deg = 30;
  Sky sky = make_sky(ss);
  Mat4 to_world = sky_to_world(Vec3(0, 1, 0), Vec3(0, 0, -1));
  EnvironmentMap env(sky.map, Color(1.f), to_world);
  LightSet set;
  Light l;
  l.type = LightType::image_environment;
  l.env = &env;
  set.add(l);
  Light sun;
  sun.type = LightType::directional;
  sun.axis = glm::normalize(Vec3(glm::mat3(to_world) * sky.sun_direction));
  sun.irradiance = sky.sun_irradiance;
  sun.cos_max = float(std::cos(glm::radians(kSunAngularDiameterDeg / 2)));
  set.add(sun);
  set.finalize(test_bounds());
  const double r = set.scene_radius();
  expect_power(mean_flux(set, set[0], 40000), kPi * r * r * map_integral(*sky.map, 1.0));
  expect_env_directions(set, set[0], env, to_world);
  const double c = sun.cos_max;
  expect_power(mean_flux(set, set[1], 20000), 2.0 * sky.sun_irradiance.r * kPi * r * r / (1.0 + c));
  // Every sun ray comes from within the disk.
  sampling::Pcg32 rng(9);
  for (int i = 0; i < 1000; ++i) {
    auto s = set.sample_Le(set[1], Vec2(rng.next_float(), rng.next_float()), Vec2(rng.next_float(), rng.next_float()));
    ASSERT_TRUE(s);
    EXPECT_GE(glm::dot(-s->dir, sun.axis), sun.cos_max - 1e-6f);
  }
}

TEST(Emission, OneSidedTriangle) {
  auto m = emitter(R"("e": {"type": "emission", "color": [4, 2, 1]})");
  LightSet set;
  set.add(triangle(&m, false));
  set.finalize(test_bounds());
  expect_power(mean_flux(set, set[0], 20000), kPi * 0.5 * 4.0);
  auto s = set.sample_Le(set[0], Vec2(0.2f, 0.3f), Vec2(0.6f, 0.1f));
  ASSERT_TRUE(s);
  EXPECT_EQ(s->n, Vec3(0, 0, 1));
  EXPECT_GT(s->dir.z, 0.f);
  EXPECT_EQ(s->Le, Color(4, 2, 1));
  // Directions: cosine-weighted about the normal, nothing behind it.
  expect_directions(set, set[0], s->p, s->n);
  float pp, pd;
  set.pdf_Le(set[0], s->p, s->n, Vec3(0, 0, -1), &pp, &pd);
  EXPECT_EQ(pd, 0.f);
  // Positions: uniform over the triangle, whose (x, y) fill the lower half of the unit square.
  sampling::Pcg32 rng(2);
  sampling::Chi2Options o;
  o.samples = 200000;
  o.theta_bins = o.phi_bins = 12;
  auto r = sampling::chi2_square(
      [&](Vec2 u, float) -> std::optional<Vec2> {
        auto e = set.sample_Le(set[0], u, Vec2(rng.next_float(), rng.next_float()));
        if (!e) return std::nullopt;
        EXPECT_EQ(e->p.z, 0.f);
        // The uv reported is the interpolated one (uv = (x, y) for this triangle).
        EXPECT_NEAR(e->uv.x, e->p.x, 1e-6f);
        return Vec2(e->p.x, e->p.y);
      },
      [&](const Vec2& q) {
        if (q.x + q.y > 1.f) return 0.0;
        float ppos, pdir;
        set.pdf_Le(set[0], Vec3(q, 0.f), Vec3(0, 0, 1), Vec3(0, 0, 1), &ppos, &pdir);
        return double(ppos);
      },
      o);
  EXPECT_TRUE(r.passed) << r.report;
  EXPECT_NEAR(r.pdf_integral, 1.0, 2e-3);
}

TEST(Emission, TwoSidedTriangleEmitsFromBothFaces) {
  auto m = emitter(R"("e": {"type": "emission", "color": 3, "two_sided": true})");
  LightSet set;
  set.add(triangle(&m, true));
  set.finalize(test_bounds());
  expect_power(mean_flux(set, set[0], 20000), 2.0 * kPi * 0.5 * 3.0);
  int back = 0;
  sampling::Pcg32 rng(4);
  for (int i = 0; i < 2000; ++i) {
    auto s = set.sample_Le(set[0], Vec2(0.3f), Vec2(rng.next_float(), rng.next_float()));
    ASSERT_TRUE(s);
    EXPECT_GT(glm::dot(s->n, s->dir), 0.f);
    back += s->n.z < 0.f;
  }
  EXPECT_NEAR(back, 1000, 4.5 * std::sqrt(500.0));  // binomial(2000, 1/2)
  expect_directions(set, set[0], Vec3(0.2f, 0.2f, 0.f), Vec3(0, 0, 1));
}

TEST(Emission, TexturedTriangleEvaluatesTheEmissionAtTheSampledUv) {
  // Strength = u: ∫ u dA over the triangle with uv = (x, y) is A / 3, so the power is π (A / 3) L.
  auto m = emitter(
      R"("e": {"type": "emission", "color": [6, 6, 6], "strength": "s"},
         "s": {"type": "separate", "input": "uv", "channel": "r"}, "uv": {"type": "uv"})");
  ASSERT_TRUE(m.has_textured_emission());
  LightSet set;
  set.add(triangle(&m, false));
  set.finalize(test_bounds());
  expect_power(mean_flux(set, set[0], 40000), kPi * (0.5 / 3.0) * 6.0);
  auto s = set.sample_Le(set[0], Vec2(0.7f, 0.2f), Vec2(0.5f));
  ASSERT_TRUE(s);
  EXPECT_NEAR(s->Le.r, 6.f * s->uv.x, 1e-5f);
}

TEST(Emission, LightChoiceByPowerGivesTheTotalPower) {
  // Choosing the light with choose() and dividing by its probability: the mean flux is the sum
  // of the powers.
  auto m = emitter(R"("e": {"type": "emission", "color": 2})");
  LightSet set;
  Light p;
  p.type = LightType::point;
  p.position = Vec3(1, 2, 3);
  p.intensity = Color(1.f);
  set.add(p);
  set.add(triangle(&m, false));
  set.finalize(test_bounds());
  sampling::Pcg32 rng(8);
  double sum = 0;
  const int n = 40000;
  for (int i = 0; i < n; ++i) {
    float pmf = 0;
    int k = set.choose(rng.next_float(), &pmf);
    auto s = set.sample_Le(set[size_t(k)], Vec2(rng.next_float(), rng.next_float()),
                           Vec2(rng.next_float(), rng.next_float()));
    if (!s) continue;
    float cos = glm::dot(s->n, s->n) == 0.f ? 1.f : std::abs(glm::dot(s->n, s->dir));
    sum += s->Le.r * cos / (s->pdf_pos * s->pdf_dir * pmf);
  }
  // Both lights are chosen in proportion to their power, so every sample's flux is exactly the
  // total (zero variance): the estimate is the total up to rounding.
  const double total = 4.0 * kPi + kPi * 0.5 * 2.0;
  EXPECT_NEAR(sum / n, total, 1e-4 * total);
}
