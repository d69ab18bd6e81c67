// sampling_test.cpp — warps against their densities (chi-square), inverses, distributions, the
// spherical conventions, and the statistical properties of the Sobol' sampler.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <set>
#include <vector>

#include "sampling/chi2.h"
#include "sampling/distribution.h"
#include "sampling/hash.h"
#include "sampling/sampler.h"
#include "sampling/spherical.h"
#include "sampling/warps.h"

namespace nytr::sampling {
namespace {

// Every chi-square test in this file belongs to one family (Šidák correction).
constexpr int kFamily = 30;
Chi2Options opts(uint64_t seed = 1) {
  Chi2Options o;
  o.test_count = kFamily;
  o.seed = seed;
  return o;
}

// ---- hash / PCG32 ------------------------------------------------------------------------------

TEST(Hash, Pcg32MatchesReferenceSequence) {
  // pcg32-demo of the reference C implementation: pcg32_srandom_r(&rng, 42u, 54u).
  Pcg32 rng(42u, 54u);
  const uint32_t expected[] = {0xa15c02b7u, 0x7b47f409u, 0xba1d3330u, 0x83d2f293u, 0xbfa4784bu, 0xcbed606eu};
  for (uint32_t e : expected) EXPECT_EQ(rng.next_u32(), e);
}

TEST(Hash, ReverseBitsAndUnitFloat) {
  EXPECT_EQ(reverse_bits32(1u), 0x80000000u);
  EXPECT_EQ(reverse_bits32(0x0000f00du), 0xb00f0000u);
  EXPECT_LT(bits_to_unit_float(0xffffffffu), 1.f);
  EXPECT_EQ(bits_to_unit_float(0u), 0.f);
  EXPECT_NE(hash(1, 2), hash(2, 1));
  EXPECT_NE(hash(0), hash(0, 0));
}

// ---- warps against their densities --------------------------------------------------------------

template <typename F>
auto sphere_warp(F f) {
  return [f](Vec2 u, float) { return std::optional<Vec3>(f(u)); };
}

TEST(Warps, UniformSphere) {
  auto r = chi2_sphere(
      sphere_warp(square_to_uniform_sphere), [](const Vec3&) { return double(uniform_sphere_pdf()); }, opts());
  EXPECT_TRUE(r.passed) << r.report;
  EXPECT_NEAR(r.pdf_integral, 1.0, 1e-4);
}

TEST(Warps, UniformHemisphere) {
  auto r = chi2_sphere(
      sphere_warp(square_to_uniform_hemisphere), [](const Vec3& w) { return double(uniform_hemisphere_pdf(w)); },
      opts());
  EXPECT_TRUE(r.passed) << r.report;
  EXPECT_NEAR(r.pdf_integral, 1.0, 1e-4);
}

TEST(Warps, CosineHemisphere) {
  auto r = chi2_sphere(
      sphere_warp(square_to_cosine_hemisphere), [](const Vec3& w) { return double(cosine_hemisphere_pdf(w)); }, opts());
  EXPECT_TRUE(r.passed) << r.report;
  EXPECT_NEAR(r.pdf_integral, 1.0, 1e-4);
}

TEST(Warps, PowerCosineHemisphere) {
  for (float n : {0.f, 1.f, 7.5f, 100.f}) {
    auto r = chi2_sphere([n](Vec2 u, float) { return std::optional(square_to_power_cosine_hemisphere(u, n)); },
                         [n](const Vec3& w) { return double(power_cosine_hemisphere_pdf(w, n)); }, opts());
    EXPECT_TRUE(r.passed) << "exponent " << n << ": " << r.report;
    EXPECT_NEAR(r.pdf_integral, 1.0, 1e-4) << "exponent " << n;
  }
}

TEST(Warps, UniformCone) {
  for (float cos_max : {-0.3f, 0.5f, 0.97f}) {
    Chi2Options o = opts();
    if (cos_max > 0.9f) o.theta_bins = 80;  // resolve the small cap
    auto r = chi2_sphere([=](Vec2 u, float) { return std::optional(square_to_uniform_cone(u, cos_max)); },
                         [=](const Vec3& w) { return double(uniform_cone_pdf(w, cos_max)); }, o);
    EXPECT_TRUE(r.passed) << "cos_max " << cos_max << ": " << r.report;
    EXPECT_NEAR(r.pdf_integral, 1.0, 1e-4) << "cos_max " << cos_max;
  }
}

TEST(Warps, EqualAreaSphere) {
  auto r = chi2_sphere(
      sphere_warp(square_to_equal_area_sphere), [](const Vec3&) { return double(equal_area_sphere_pdf()); }, opts());
  EXPECT_TRUE(r.passed) << r.report;
}

TEST(Warps, ConcentricDisk) {
  // Disk [-1,1]^2 -> unit square: the area density 1/pi becomes 4/pi.
  auto r = chi2_square([](Vec2 u, float) { return std::optional(0.5f * (square_to_concentric_disk(u) + 1.f)); },
                       [](const Vec2& q) { return 4.0 * concentric_disk_pdf(2.f * q - 1.f); }, opts());
  EXPECT_TRUE(r.passed) << r.report;
  EXPECT_NEAR(r.pdf_integral, 1.0, 1e-4);
}

TEST(Warps, UniformTriangle) {
  auto r = chi2_square(
      [](Vec2 u, float) {
        Vec3 b = square_to_uniform_triangle(u);
        return std::optional(Vec2(b.x, b.y));
      },
      [](const Vec2& b) { return double(uniform_triangle_pdf(b)); }, opts());
  EXPECT_TRUE(r.passed) << r.report;
  EXPECT_NEAR(r.pdf_integral, 1.0, 1e-4);
}

// A harness that cannot fail proves nothing: wrong densities must be rejected.
TEST(Warps, WrongPdfsFail) {
  auto cos_vs_uniform = chi2_sphere(
      sphere_warp(square_to_cosine_hemisphere), [](const Vec3& w) { return double(uniform_hemisphere_pdf(w)); },
      opts());
  EXPECT_FALSE(cos_vs_uniform.passed);
  EXPECT_NE(cos_vs_uniform.report.find("observed counts"), std::string::npos);
  // An off-by-one exponent in a Phong lobe.
  auto phong = chi2_sphere([](Vec2 u, float) { return std::optional(square_to_power_cosine_hemisphere(u, 20.f)); },
                           [](const Vec3& w) { return double(power_cosine_hemisphere_pdf(w, 21.f)); }, opts());
  EXPECT_FALSE(phong.passed);
  // The sqrt(u) cone mistake: cos(theta) uniform in the wrong variable.
  auto cone = chi2_sphere(
      [](Vec2 u, float) {
        float c = 1.f - std::sqrt(u.x) * 0.5f;
        float s = safe_sqrt(1 - c * c);
        return std::optional(Vec3(s * std::cos(2 * kPi * u.y), s * std::sin(2 * kPi * u.y), c));
      },
      [](const Vec3& w) { return double(uniform_cone_pdf(w, 0.5f)); }, opts());
  EXPECT_FALSE(cone.passed);
}

TEST(Warps, InversesRoundTrip) {
  Pcg32 rng(7);
  auto near_seam = [](Vec2 u) { return u.y < 1e-3f || u.y > 1 - 1e-3f; };
  for (int i = 0; i < 20000; ++i) {
    Vec2 u(rng.next_float(), rng.next_float());
    auto check = [&](const char* name, Vec2 back, float tol = 2e-4f) {
      EXPECT_NEAR(back.x, u.x, tol) << name << " u = " << u.x << ", " << u.y;
      EXPECT_NEAR(back.y, u.y, tol) << name << " u = " << u.x << ", " << u.y;
    };
    check("concentric disk", concentric_disk_to_square(square_to_concentric_disk(u)));
    check("cosine hemisphere", cosine_hemisphere_to_square(square_to_cosine_hemisphere(u)));
    check("triangle", uniform_triangle_to_square(square_to_uniform_triangle(u)));
    check("equal-area sphere", equal_area_sphere_to_square(square_to_equal_area_sphere(u)), 5e-4f);
    if (near_seam(u)) continue;  // phi = 0 and 2 pi are the same direction
    check("uniform sphere", uniform_sphere_to_square(square_to_uniform_sphere(u)));
    check("uniform hemisphere", uniform_hemisphere_to_square(square_to_uniform_hemisphere(u)));
    check("power cosine", power_cosine_hemisphere_to_square(square_to_power_cosine_hemisphere(u, 12.f), 12.f), 1e-3f);
    check("cone", uniform_cone_to_square(square_to_uniform_cone(u, 0.3f), 0.3f));
    check("tiny cone", uniform_cone_to_square(square_to_uniform_cone(u, 0.99999f), 0.99999f), 2e-3f);
  }
  // And the other way: direction -> square -> direction.
  for (int i = 0; i < 20000; ++i) {
    Vec3 w = square_to_uniform_sphere(Vec2(rng.next_float(), rng.next_float()));
    Vec3 back = square_to_equal_area_sphere(equal_area_sphere_to_square(w));
    EXPECT_LT(glm::length(back - w), 1e-3f) << w.x << " " << w.y << " " << w.z;
    Vec3 h(w.x, w.y, std::abs(w.z));
    EXPECT_LT(glm::length(square_to_cosine_hemisphere(cosine_hemisphere_to_square(h)) - h), 1e-3f);
  }
}

TEST(Warps, OutputsAreUnitAndInSupport) {
  Pcg32 rng(3);
  for (int i = 0; i < 100000; ++i) {
    Vec2 u(rng.next_float(), rng.next_float());
    for (Vec3 w :
         {square_to_uniform_sphere(u), square_to_uniform_hemisphere(u), square_to_cosine_hemisphere(u),
          square_to_power_cosine_hemisphere(u, 50.f), square_to_uniform_cone(u, 0.9f), square_to_equal_area_sphere(u)})
      ASSERT_NEAR(glm::length(w), 1.f, 1e-5f);
    ASSERT_GE(square_to_cosine_hemisphere(u).z, 0.f);
    ASSERT_GE(square_to_uniform_cone(u, 0.9f).z, 0.9f - 1e-6f);
    Vec3 b = square_to_uniform_triangle(u);
    ASSERT_GE(b.x, 0.f);
    ASSERT_GE(b.y, 0.f);
    ASSERT_GE(b.z, -1e-6f);
  }
  // The corners.
  for (Vec2 u : {Vec2(0, 0), Vec2(0, kOneMinusEpsilon), Vec2(kOneMinusEpsilon, 0), Vec2(kOneMinusEpsilon)}) {
    EXPECT_TRUE(is_finite(square_to_cosine_hemisphere(u)));
    EXPECT_TRUE(is_finite(square_to_equal_area_sphere(u)));
    EXPECT_TRUE(is_finite(square_to_uniform_cone(u, 1.f)));
  }
}

// ---- spherical conventions ----------------------------------------------------------------------

TEST(Spherical, LatLongConvention) {
  auto expect_dir = [](Vec2 uv, Vec3 w) {
    Vec3 d = latlong_to_direction(uv);
    EXPECT_LT(glm::length(d - w), 1e-5f) << uv.x << "," << uv.y << " -> " << d.x << " " << d.y << " " << d.z;
  };
  expect_dir(Vec2(0.5f, 0.5f), Vec3(0, 0, -1));  // image centre: -Z, in front of the default camera
  expect_dir(Vec2(0.75f, 0.5f), Vec3(1, 0, 0));  // to its right: +X
  expect_dir(Vec2(0.25f, 0.5f), Vec3(-1, 0, 0));
  expect_dir(Vec2(0.0f, 0.5f), Vec3(0, 0, 1));  // the seam: behind
  expect_dir(Vec2(0.3f, 0.0f), Vec3(0, 1, 0));  // top row: zenith +Y
  expect_dir(Vec2(0.3f, 1.0f), Vec3(0, -1, 0));
  Pcg32 rng(11);
  for (int i = 0; i < 10000; ++i) {
    Vec2 uv(rng.next_float(), 0.001f + 0.998f * rng.next_float());
    Vec2 back = direction_to_latlong(latlong_to_direction(uv));
    if (uv.x < 1e-4f || uv.x > 1 - 1e-4f) continue;
    EXPECT_NEAR(back.x, uv.x, 1e-4f);
    EXPECT_NEAR(back.y, uv.y, 1e-4f);
  }
  // The Jacobian integrates to the sphere's solid angle.
  double sum = 0;
  const int n = 4096;
  for (int j = 0; j < n; ++j) sum += latlong_jacobian((j + 0.5f) / n) / n;
  EXPECT_NEAR(sum, 4 * kPi, 1e-3);
  // Local frame.
  Vec3 w = spherical_direction(std::sin(0.7f), std::cos(0.7f), 4.f);
  EXPECT_NEAR(spherical_theta(w), 0.7f, 1e-5f);
  EXPECT_NEAR(spherical_phi(w), 4.f, 1e-5f);
}

TEST(Spherical, LatLongSamplingThroughDistribution2DMatchesSolidAngleDensity) {
  // A lat-long map weighted by sin(theta), sampled in uv and converted to solid angle: the
  // procedure documented in spherical.h, checked on the sphere.
  const int nu = 32, nv = 16;
  std::vector<float> w(nu * nv);
  for (int v = 0; v < nv; ++v)
    for (int u = 0; u < nu; ++u) {
      float radiance = 1.f + 4.f * float((u / 4 + v / 2) % 2);
      w[size_t(v * nu + u)] = radiance * std::sin((v + 0.5f) / nv * kPi);
    }
  Distribution2D d(w, nu, nv);
  // Directions in this test's world frame (+Y up) are rotated to the harness frame (z up).
  auto to_z_up = [](Vec3 v) { return Vec3(v.x, -v.z, v.y); };
  auto from_z_up = [](Vec3 v) { return Vec3(v.x, v.z, -v.y); };
  auto r = chi2_sphere(
      [&](Vec2 u, float) -> std::optional<Vec3> {
        float pdf;
        Vec2 uv = d.sample(u, &pdf);
        if (pdf == 0.f) return std::nullopt;
        return to_z_up(latlong_to_direction(uv));
      },
      [&](const Vec3& wz) {
        Vec3 wy = from_z_up(wz);
        Vec2 uv = direction_to_latlong(wy);
        float sin_theta = std::sqrt(std::max(0.f, 1.f - wy.y * wy.y));
        return double(latlong_pdf_to_solid_angle(d.pdf(uv), sin_theta));
      },
      opts());
  EXPECT_TRUE(r.passed) << r.report;
  EXPECT_NEAR(r.pdf_integral, 1.0, 1e-3);
}

// ---- distributions ------------------------------------------------------------------------------

TEST(Distribution1D, PmfPdfIntegral) {
  std::vector<float> w = {0.f, 1.f, 3.f, 0.f, 0.5f, 2.5f, 0.f};
  Distribution1D d(w);
  EXPECT_EQ(d.size(), 7u);
  EXPECT_NEAR(d.integral(), 7.f / 7.f, 1e-6f);
  double sum = 0;
  for (size_t i = 0; i < d.size(); ++i) sum += d.pmf(i);
  EXPECT_NEAR(sum, 1.0, 1e-6);
  EXPECT_NEAR(d.pmf(2), 3.f / 7.f, 1e-6f);
  EXPECT_NEAR(d.pdf(2.5f / 7.f), 3.f, 1e-5f);
  EXPECT_EQ(d.pdf(0.5f / 7.f), 0.f);
  // Zero-weight bins are never chosen, even at their exact CDF edges.
  for (float u : {0.f, 1.f / 7.f, 4.f / 7.f, 0.5f, kOneMinusEpsilon}) {
    int i;
    float pdf;
    float x = d.sample_continuous(u, &pdf, &i);
    EXPECT_GT(w[size_t(i)], 0.f) << u;
    EXPECT_EQ(pdf, d.pdf(x));
    EXPECT_LT(x, 1.f);
    EXPECT_GT(w[size_t(d.sample_discrete(u))], 0.f);
  }
}

TEST(Distribution1D, ContinuousAndDiscreteChi2) {
  std::vector<float> w = {0.f, 1.f, 3.f, 0.f, 0.5f, 2.5f, 0.f, 0.2f, 5.f};
  Distribution1D d(w);
  auto pdf = [&](const Vec2& p) { return double(d.pdf(p.x)); };  // y uniform
  auto cont = chi2_square(
      [&](Vec2 u, float) {
        float p;
        float x = d.sample_continuous(u.x, &p);
        return std::optional(Vec2(x, u.y));
      },
      pdf, opts());
  EXPECT_TRUE(cont.passed) << cont.report;
  EXPECT_NEAR(cont.pdf_integral, 1.0, 1e-4);
  // sample_discrete's index plus its remapped u must rebuild the same density.
  auto disc = chi2_square(
      [&](Vec2 u, float) {
        float pmf, ur;
        int i = d.sample_discrete(u.x, &pmf, &ur);
        EXPECT_EQ(pmf, d.pmf(size_t(i)));
        return std::optional(Vec2((float(i) + ur) / float(d.size()), u.y));
      },
      pdf, opts(2));
  EXPECT_TRUE(disc.passed) << disc.report;
  // And a wrong pmf is caught.
  std::vector<float> w2 = w;
  w2[8] = 4.f;
  Distribution1D d2(w2);
  auto wrong = chi2_square([&](Vec2 u, float) { return std::optional(Vec2(d.sample_continuous(u.x), u.y)); },
                           [&](const Vec2& p) { return double(d2.pdf(p.x)); }, opts());
  EXPECT_FALSE(wrong.passed);
}

TEST(Distribution1D, InvertAndDegenerate) {
  std::vector<float> w = {2.f, 0.f, 1.f, 4.f};
  Distribution1D d(w);
  Pcg32 rng(5);
  for (int i = 0; i < 10000; ++i) {
    float u = rng.next_float();
    EXPECT_NEAR(d.invert(d.sample_continuous(u)), u, 1e-5f);
  }
  // All zero (or negative / NaN): uniform, integral 0.
  std::vector<float> z = {0.f, -1.f, std::nanf(""), 0.f};
  Distribution1D dz(z);
  EXPECT_EQ(dz.integral(), 0.f);
  EXPECT_NEAR(dz.pmf(1), 0.25f, 1e-7f);
  EXPECT_EQ(dz.pdf(0.3f), 1.f);
  float pdf;
  EXPECT_NEAR(dz.sample_continuous(0.3f, &pdf), 0.3f, 1e-6f);
  EXPECT_EQ(pdf, 1.f);
  // A single bin.
  std::vector<float> one = {3.f};
  Distribution1D d1(one);
  EXPECT_NEAR(d1.sample_continuous(0.25f, &pdf), 0.25f, 1e-7f);
  EXPECT_EQ(pdf, 1.f);
}

TEST(Distribution2D, Chi2PdfAndInverse) {
  const int nu = 13, nv = 9;
  std::vector<float> w(nu * nv);
  for (int v = 0; v < nv; ++v)
    for (int u = 0; u < nu; ++u)
      w[size_t(v * nu + u)] = v == 4 ? 0.f : float(1 + (u * 7 + v * 3) % 5) * (u == 6 ? 0.f : 1.f) + 0.1f * v;
  Distribution2D d(w, nu, nv);
  EXPECT_EQ(d.nu(), nu);
  EXPECT_EQ(d.nv(), nv);
  auto r = chi2_square(
      [&](Vec2 u, float) {
        float pdf;
        Vec2 p = d.sample(u, &pdf);
        EXPECT_NEAR(pdf, d.pdf(p), 1e-4f * pdf);
        return std::optional(p);
      },
      [&](const Vec2& p) { return double(d.pdf(p)); }, opts());
  EXPECT_TRUE(r.passed) << r.report;
  EXPECT_NEAR(r.pdf_integral, 1.0, 1e-4);
  Pcg32 rng(9);
  for (int i = 0; i < 10000; ++i) {
    Vec2 u(rng.next_float(), rng.next_float());
    Vec2 p = d.sample(u);
    EXPECT_LT(p.x, 1.f);
    EXPECT_LT(p.y, 1.f);
    EXPECT_GT(d.pdf(p), 0.f);
    Vec2 back = d.invert(p);
    EXPECT_NEAR(back.x, u.x, 1e-4f);
    EXPECT_NEAR(back.y, u.y, 1e-4f);
  }
  // All black: uniform, pdf 1, integral 0.
  std::vector<float> black(12, 0.f);
  Distribution2D db(black, 4, 3);
  EXPECT_EQ(db.integral(), 0.f);
  EXPECT_EQ(db.pdf(Vec2(0.3f, 0.8f)), 1.f);
}

// ---- the sampler --------------------------------------------------------------------------------

TEST(Sampler, DeterministicAndIndependentOfOrder) {
  auto value = [](IVec2 p, uint32_t i, int dim_pairs) {
    Sampler s(1234, 16);
    s.start(p, i);
    Vec2 v;
    for (int d = 0; d <= dim_pairs; ++d) v = s.get_2d();
    return v;
  };
  // Evaluate a set of (pixel, sample) points in one order with one sampler object, then in reverse
  // order with another: identical bits.
  std::vector<std::tuple<IVec2, uint32_t>> work;
  for (int y = 0; y < 8; ++y)
    for (int x = 0; x < 8; ++x)
      for (uint32_t i = 0; i < 16; ++i) work.emplace_back(IVec2(x - 3, y * 1000), i);
  std::vector<Vec2> forward;
  Sampler s(1234, 16);
  for (auto [p, i] : work) {
    s.start(p, i);
    s.get_1d();
    s.get_2d();
    forward.push_back(s.get_2d());
  }
  Sampler t(1234, 16);
  for (size_t k = work.size(); k-- > 0;) {
    auto [p, i] = work[k];
    t.start(p, i, 3);  // skip the three dimensions directly
    Vec2 v = t.get_2d();
    EXPECT_EQ(v.x, forward[k].x);
    EXPECT_EQ(v.y, forward[k].y);
  }
  EXPECT_EQ(value(IVec2(5, 7), 3, 4), value(IVec2(5, 7), 3, 4));
  EXPECT_NE(value(IVec2(5, 7), 3, 4), value(IVec2(5, 8), 3, 4));
  Sampler a(1, 16), b(2, 16);
  a.start(IVec2(0), 0);
  b.start(IVec2(0), 0);
  EXPECT_NE(a.get_2d(), b.get_2d());
  // The pixel sample does not depend on when it is asked for, nor shift other dimensions.
  Sampler c(9, 16);
  c.start(IVec2(4, 4), 5);
  Vec2 p0 = c.get_pixel_2d();
  float d0 = c.get_1d();
  c.start(IVec2(4, 4), 5);
  float d0b = c.get_1d();
  EXPECT_EQ(d0, d0b);
  EXPECT_EQ(c.get_pixel_2d(), p0);
  EXPECT_EQ(c.samples_per_pixel(), 16u);
}

TEST(Sampler, ValuesInHalfOpenUnitInterval) {
  for (uint32_t spp : {1u, 3u, 64u, 100u}) {
    Sampler s(77, spp);
    for (int p = 0; p < 200; ++p)
      for (uint32_t i = 0; i < spp; ++i) {
        s.start(IVec2(p, -p), i);
        Vec2 px = s.get_pixel_2d();
        ASSERT_TRUE(px.x >= 0.f && px.x < 1.f && px.y >= 0.f && px.y < 1.f);
        for (int d = 0; d < 6; ++d) {
          float f = s.get_1d();
          Vec2 v = s.get_2d();
          ASSERT_TRUE(f >= 0.f && f < 1.f);
          ASSERT_TRUE(v.x >= 0.f && v.x < 1.f && v.y >= 0.f && v.y < 1.f);
        }
      }
  }
}

// One point per cell of every elementary-interval shape of area 1/n (a (0,m,2)-net).
bool is_net(const std::vector<Vec2>& pts) {
  int n = int(pts.size());
  int m = 0;
  while ((1 << m) < n) ++m;
  for (int k = 0; k <= m; ++k) {
    int nx = 1 << k, ny = 1 << (m - k);
    std::vector<int> count(size_t(n), 0);
    for (Vec2 p : pts) {
      int cell = int(p.y * ny) * nx + int(p.x * nx);
      if (++count[size_t(cell)] > 1) return false;
    }
  }
  return true;
}

TEST(Sampler, StratificationAtPowersOfTwo) {
  const uint32_t spp = 64;
  Sampler s(5, spp);
  for (int p = 0; p < 50; ++p) {
    for (int pair = 0; pair < 4; ++pair) {
      std::vector<Vec2> pts, px, prefix16;
      std::vector<float> ones;
      for (uint32_t i = 0; i < spp; ++i) {
        s.start(IVec2(p, 3 * p), i, uint32_t(2 * pair));
        Vec2 v = s.get_2d();
        pts.push_back(v);
        if (i < 16) prefix16.push_back(v);
        px.push_back(s.get_pixel_2d());
        s.start(IVec2(p, 3 * p), i, uint32_t(2 * pair));
        ones.push_back(s.get_1d());
      }
      // Exactly one point per 8x8 stratum (and per 1x64, 2x32, ... elementary interval).
      ASSERT_TRUE(is_net(pts)) << "pixel " << p << " pair " << pair;
      ASSERT_TRUE(is_net(px)) << "pixel " << p;
      ASSERT_TRUE(is_net(prefix16)) << "the first 16 samples are a 4x4-stratified net";
      std::set<int> strata;
      for (float f : ones) strata.insert(int(f * 64));
      ASSERT_EQ(strata.size(), 64u) << "1D: one sample per 1/64 interval";
    }
  }
}

// Integration error of a smooth function: Sobol' against independent random numbers.
double rms_error(uint32_t spp, bool sobol, int pixels) {
  // f(x, y) = sin(pi x) sin(pi y) (1 + x y), integral (2/pi)^2 + (1/pi)^2.
  auto f = [](Vec2 p) { return std::sin(kPi * p.x) * std::sin(kPi * p.y) * (1.0 + p.x * p.y); };
  const double exact = 4.0 / (kPi * kPi) + 1.0 / (kPi * kPi);
  Sampler s(2024, spp);
  Pcg32 rng(99);
  double se = 0;
  for (int p = 0; p < pixels; ++p) {
    double sum = 0;
    for (uint32_t i = 0; i < spp; ++i) {
      Vec2 u;
      if (sobol) {
        s.start(IVec2(p % 64, p / 64), i, 6);
        u = s.get_2d();
      } else {
        u = Vec2(rng.next_float(), rng.next_float());
      }
      sum += f(u);
    }
    double e = sum / spp - exact;
    se += e * e;
  }
  return std::sqrt(se / pixels);
}

TEST(Sampler, LowDiscrepancyBeatsRandom) {
  // Independent sampling has RMS error sigma/sqrt(spp); scrambled Sobol' on a smooth integrand
  // about spp^-1.5, so the ratio falls like 1/spp. Measured over seeds: 0.10-0.11 at 64 spp,
  // 0.15-0.17 at 100, 0.030-0.032 at 256; with 1024 pixels the ratio's own noise is ~3%.
  double ratio64 = rms_error(64, true, 1024) / rms_error(64, false, 1024);
  EXPECT_LT(ratio64, 0.15) << "spp 64";
  double ratio100 = rms_error(100, true, 1024) / rms_error(100, false, 1024);
  EXPECT_LT(ratio100, 0.25) << "spp 100 (not a power of two)";
  double ratio256 = rms_error(256, true, 1024) / rms_error(256, false, 1024);
  EXPECT_LT(ratio256 / ratio64, 0.5) << "the error must converge faster than random";
  double ratio1 = rms_error(1, true, 4096) / rms_error(1, false, 4096);
  EXPECT_NEAR(ratio1, 1.0, 0.1) << "one sample per pixel is plain random";
}

double correlation(const std::vector<double>& a, const std::vector<double>& b) {
  double n = double(a.size()), ma = 0, mb = 0;
  for (size_t i = 0; i < a.size(); ++i) ma += a[i], mb += b[i];
  ma /= n, mb /= n;
  double sab = 0, saa = 0, sbb = 0;
  for (size_t i = 0; i < a.size(); ++i) {
    sab += (a[i] - ma) * (b[i] - mb);
    saa += (a[i] - ma) * (a[i] - ma);
    sbb += (b[i] - mb) * (b[i] - mb);
  }
  return sab / std::sqrt(saa * sbb);
}

TEST(Sampler, DimensionsAreUncorrelated) {
  const uint32_t spp = 16;
  Sampler s(3, spp);
  std::vector<double> d0, d1, d2, d3, px;
  for (int p = 0; p < 4096; ++p)
    for (uint32_t i = 0; i < spp; ++i) {
      s.start(IVec2(p % 64, p / 64), i);
      px.push_back(s.get_pixel_2d().x);
      d0.push_back(s.get_1d());
      d1.push_back(s.get_1d());
      Vec2 v = s.get_2d();
      d2.push_back(v.x);
      d3.push_back(v.y);
    }
  // Under independence r ~ N(0, 1/N): 5 sigma.
  const double bound = 5.0 / std::sqrt(double(d0.size()));
  EXPECT_LT(std::abs(correlation(d0, d2)), bound);
  EXPECT_LT(std::abs(correlation(d0, d1)), bound);
  EXPECT_LT(std::abs(correlation(d1, d2)), bound);
  EXPECT_LT(std::abs(correlation(d2, d3)), bound);
  EXPECT_LT(std::abs(correlation(px, d0)), bound);
  // Neighbouring pixels are decorrelated too (no visible structure across the image). The samples
  // of one pixel share its scramble, so compare one (pixel, sample) pair per pixel to keep the
  // pairs independent.
  std::vector<double> a, b;
  for (int p = 0; p < 65536; ++p) {
    uint32_t i = uint32_t(p) % spp;
    s.start(IVec2(p % 256, p / 256), i);
    a.push_back(s.get_1d());
    s.start(IVec2(p % 256 + 1, p / 256), i);
    b.push_back(s.get_1d());
  }
  EXPECT_LT(std::abs(correlation(a, b)), 5.0 / std::sqrt(double(a.size())));
}

TEST(Sampler, Chi2UniformOverManyPixels) {
  // Pooled over pixels the sampler must be uniform on the square (a scramble bug shows as a bias).
  uint64_t k = 0;
  Sampler s(8, 32);
  auto r = chi2_square(
      [&](Vec2, float) {
        uint64_t j = k++;
        s.start(IVec2(int(j / 32) % 1000, int(j / 32000)), uint32_t(j % 32), 4);
        return std::optional(s.get_2d());
      },
      [](const Vec2&) { return 1.0; }, opts());
  EXPECT_TRUE(r.passed) << r.report;
}

}  // namespace
}  // namespace nytr::sampling

TEST(SamplerTables, ByteTablesEqualTheBitLoop) {
  // The table-driven second Sobol' dimension equals the definition (xor of generator columns).
  for (uint32_t i : {0u, 1u, 2u, 3u, 255u, 256u, 12345u, 0x80000000u, 0xdeadbeefu, 0xffffffffu}) {
    uint32_t r = 0;
    for (int b = 0; b < 32; ++b)
      if (i & (1u << b)) r ^= nytr::sampling::detail::kSobolDim1.v[b];
    EXPECT_EQ(nytr::sampling::detail::sobol1(i), r) << i;
    EXPECT_EQ(nytr::sampling::detail::sobol1_reversed(i), nytr::sampling::reverse_bits32(r)) << i;
  }
}

TEST(Warps, PolynomialSinCosMatchesLibm) {
  // The concentric map's cos/sin polynomial, over its whole range [-pi/4, pi/4].
  for (int i = -1000; i <= 1000; ++i) {
    float t = float(i) / 1000.f * nytr::kPi / 4.f;
    nytr::Vec2 cs = nytr::sampling::detail::cos_sin_quarter(t);
    EXPECT_NEAR(cs.x, std::cos(double(t)), 2e-7) << t;
    EXPECT_NEAR(cs.y, std::sin(double(t)), 2e-7) << t;
  }
}
