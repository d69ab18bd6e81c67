// chi2_test.cpp — the harness itself: the incomplete gamma function, pooling, absorption, and
// that it accepts correct densities at the advertised rate and rejects wrong ones.
#include "sampling/chi2.h"

#include <gtest/gtest.h>

#include <cmath>

#include "sampling/warps.h"

namespace nytr::sampling {
namespace {

TEST(Chi2, IncompleteGamma) {
  // Q(1, x) = e^-x; Q(1/2, x) = erfc(sqrt x); Q(n, x) = e^-x sum_{k<n} x^k / k!.
  for (double x : {0.01, 0.5, 1.0, 2.0, 7.5, 30.0, 200.0}) {
    EXPECT_NEAR(regularized_gamma_q(1.0, x), std::exp(-x), 1e-13 + 1e-11 * std::exp(-x)) << x;
    EXPECT_NEAR(regularized_gamma_q(0.5, x), std::erfc(std::sqrt(x)), 1e-13 + 1e-10 * std::erfc(std::sqrt(x))) << x;
    double s = 0, t = 1;
    for (int k = 0; k < 5; ++k) s += t, t *= x / (k + 1);
    EXPECT_NEAR(regularized_gamma_q(5.0, x), std::exp(-x) * s, 1e-12) << x;
  }
  EXPECT_EQ(regularized_gamma_q(3.0, 0.0), 1.0);
  // Chi-square critical values from the tables.
  EXPECT_NEAR(chi2_p_value(3.841459, 1), 0.05, 1e-6);
  EXPECT_NEAR(chi2_p_value(18.307038, 10), 0.05, 1e-6);
  EXPECT_NEAR(chi2_p_value(6.634897, 1), 0.01, 1e-6);
  EXPECT_NEAR(chi2_p_value(249.4452, 199), 0.009, 2e-3);
  EXPECT_NEAR(chi2_p_value(1000.0, 1000), 0.4941, 1e-3);  // median of chi2_k is about k (1 - 2/(9k))^3
  EXPECT_EQ(chi2_p_value(5.0, 0), 1.0);
}

TEST(Chi2, CorrectDensityPassesAtTheAdvertisedRate) {
  // Under a correct pdf the p-value is uniform: about 10% of runs below 0.1.
  int below = 0;
  const int runs = 40;
  for (int seed = 1; seed <= runs; ++seed) {
    Chi2Options o;
    o.samples = 100'000;
    o.seed = uint64_t(seed);
    auto r = chi2_sphere([](Vec2 u, float) { return std::optional(square_to_cosine_hemisphere(u)); },
                         [](const Vec3& w) { return double(cosine_hemisphere_pdf(w)); }, o);
    below += r.p_value < 0.1;
  }
  // Binomial(40, 0.1): mean 4, P(X >= 13) < 1e-4.
  EXPECT_LE(below, 12);
}

TEST(Chi2, RejectsWrongDensitiesWithHistograms) {
  auto r = chi2_sphere([](Vec2 u, float) { return std::optional(square_to_uniform_sphere(u)); },
                       [](const Vec3& w) { return double(uniform_hemisphere_pdf(w)) * 0.5 + 0.25 * kInv2Pi; });
  EXPECT_FALSE(r.passed);
  EXPECT_LT(r.p_value, 1e-6);
  EXPECT_NE(r.report.find("observed counts"), std::string::npos);
  EXPECT_NE(r.report.find("expected counts"), std::string::npos);
  // Samples where the pdf is 0 are an outright failure.
  auto z = chi2_sphere([](Vec2 u, float) { return std::optional(square_to_uniform_sphere(u)); },
                       [](const Vec3& w) { return double(uniform_hemisphere_pdf(w)); });
  EXPECT_FALSE(z.passed);
  EXPECT_NEAR(z.pdf_integral, 1.0, 1e-6);
  EXPECT_NE(z.report.find("integrates to 0"), std::string::npos);
}

TEST(Chi2, Absorption) {
  // A sampler that absorbs a third of its samples (using u1, as a lobe choice would).
  auto sample = [](Vec2 u, float u1) -> std::optional<Vec3> {
    if (u1 < 1.f / 3.f) return std::nullopt;
    return square_to_cosine_hemisphere(u);
  };
  auto ok = chi2_sphere(sample, [](const Vec3& w) { return 2.0 / 3.0 * cosine_hemisphere_pdf(w); });
  EXPECT_TRUE(ok.passed) << ok.report;
  EXPECT_NEAR(ok.pdf_integral, 2.0 / 3.0, 1e-4);
  EXPECT_NEAR(ok.sample_fraction, 2.0 / 3.0, 3e-3);
  // Forgetting the absorption in the pdf is caught.
  auto bad = chi2_sphere(sample, [](const Vec3& w) { return double(cosine_hemisphere_pdf(w)); });
  EXPECT_FALSE(bad.passed);
  // Claiming absorption the sampler does not do is caught.
  auto bad2 = chi2_sphere([](Vec2 u, float) { return std::optional(square_to_cosine_hemisphere(u)); },
                          [](const Vec3& w) { return 0.9 * cosine_hemisphere_pdf(w); });
  EXPECT_FALSE(bad2.passed);
}

TEST(Chi2, InvalidSamplesFail) {
  auto r = chi2_sphere([](Vec2 u, float) { return std::optional(2.f * square_to_uniform_sphere(u)); },
                       [](const Vec3&) { return double(kInv4Pi); });
  EXPECT_FALSE(r.passed);
  EXPECT_NE(r.report.find("invalid sample"), std::string::npos);
  auto s =
      chi2_square([](Vec2 u, float) { return std::optional(Vec2(u.x * 1.5f, u.y)); }, [](const Vec2&) { return 1.0; });
  EXPECT_FALSE(s.passed);
  auto nan = chi2_square([](Vec2 u, float) { return std::optional(u); }, [](const Vec2&) { return std::nan(""); });
  EXPECT_FALSE(nan.passed);
}

TEST(Chi2, SquareAndPooling) {
  // Density 2x on the square: pdf integral 1; many sparse bins get pooled.
  Chi2Options o;
  o.theta_bins = 40;
  o.phi_bins = 40;
  o.samples = 20'000;  // about 12 per bin, the low ones pooled
  auto r = chi2_square([](Vec2 u, float) { return std::optional(Vec2(std::sqrt(u.x), u.y)); },
                       [](const Vec2& p) { return 2.0 * p.x; }, o);
  EXPECT_TRUE(r.passed) << r.report;
  EXPECT_NEAR(r.pdf_integral, 1.0, 1e-6);
  EXPECT_LT(r.dof, 40 * 40 - 1);  // pooled
  EXPECT_GT(r.dof, 100);
  auto wrong = chi2_square([](Vec2 u, float) { return std::optional(Vec2(std::sqrt(u.x), u.y)); },
                           [](const Vec2& p) { return 3.0 * p.x * p.x; }, o);
  EXPECT_FALSE(wrong.passed);
}

TEST(Chi2, SidakThreshold) {
  // A mildly wrong density whose p-value falls between the single-test threshold (0.01) and the
  // threshold of a family of 1000 tests (1 - 0.99^(1/1000) = 1.005e-5): rejected alone, accepted
  // as one of the family.
  EXPECT_NEAR(1.0 - std::pow(1.0 - 0.01, 1.0 / 1000), 1.005e-5, 1e-8);
  Chi2Options o;
  o.samples = 200'000;
  auto run = [&](double eps) {
    return chi2_square([](Vec2 u, float) { return std::optional(u); },
                       [eps](const Vec2& q) { return 1.0 + eps * (q.x < 0.5 ? 1.0 : -1.0); }, o);
  };
  double chosen = -1;
  Chi2Result r;
  for (double eps : {0.004, 0.006, 0.008, 0.01, 0.012, 0.015, 0.02}) {
    r = run(eps);
    if (r.p_value > 1e-5 && r.p_value < 0.01) {
      chosen = eps;
      break;
    }
  }
  ASSERT_GT(chosen, 0) << "no eps gave a p-value in range; last " << r.p_value;
  EXPECT_FALSE(r.passed);
  o.test_count = 1000;
  Chi2Result fam = run(chosen);
  EXPECT_EQ(fam.p_value, r.p_value);
  EXPECT_TRUE(fam.passed) << fam.report;
}

}  // namespace
}  // namespace nytr::sampling
