// sampling/chi2.h — the chi-square goodness-of-fit harness shared by every sampled thing in nytr:
// warps, distributions, BSDF lobes, lights (DESIGN.md §2; in the spirit of Mitsuba's chi2.py and
// pbrt-v4's bsdfs_test.cpp). Library nytr::chi2, for tests only.
//
// The sampler is called `samples` times with independent uniform numbers (PCG32 seeded by
// options.seed); the results are histogrammed; the expected count of every bin is the numerical
// integral of the claimed pdf over it (nested adaptive Simpson, relative accuracy ~1e-5) times
// `samples`. Bins expected to hold fewer than min_expected samples are pooled; Pearson's statistic
// gives a p-value from the regularized upper incomplete gamma function; the test fails if
// p < 1 - (1 - significance)^(1 / test_count) (Šidák's correction, so that a family of test_count
// tests together has false-alarm rate `significance`). A sample in a bin where the pdf integrates
// to 0, or a non-finite / non-unit / out-of-domain sample, fails the test outright.
//
// Resolution limit: the pdf is evaluated at float directions, whose cos(theta) is quantised to
// ~6e-8 near the poles, so lobes or cones narrower than ~1e-4 in cos(theta) (1 - cos_max < 1e-4,
// Phong exponents above ~1e4) cannot be integrated to better than 1e-3; test those in a rotated
// frame or in the square domain of their warp.
//
//   auto r = chi2_sphere([](Vec2 u, float) { return std::optional(square_to_cosine_hemisphere(u)); },
//                        [](const Vec3& w) { return double(cosine_hemisphere_pdf(w)); });
//   EXPECT_TRUE(r.passed) << r.report;
//   EXPECT_NEAR(r.pdf_integral, 1.0, 1e-3);
#pragma once

#include <cstdint>
#include <functional>
#include <optional>
#include <string>

#include "core/math.h"

namespace nytr::sampling {

struct Chi2Options {
  int theta_bins = 10;  // sphere: bins in cos(theta) over [-1, 1]; square: rows in y
  int phi_bins = 20;    // sphere: bins in phi over [0, 2 pi);   square: columns in x
  uint64_t samples = 1'000'000;
  double significance = 0.01;
  int test_count = 1;  // size of the family of tests, for the Šidák correction
  uint64_t seed = 1;
  int min_expected = 5;  // bins expected to hold fewer samples are pooled
};

struct Chi2Result {
  bool passed = false;
  double p_value = 0;
  double chi2 = 0;
  int dof = 0;
  double pdf_integral = 0;     // integral of pdf over the whole domain
  double sample_fraction = 0;  // share of sample calls that returned a value
  std::string report;          // one-line summary; on failure also the observed / expected histograms
};

// Directions on the unit sphere; theta is measured from +z (the local shading frame). sample(u2, u1)
// returns a unit vector or nullopt (absorbed: no sample). pdf(w) is the solid-angle density of the
// sampler INCLUDING the absorption, so the integral of pdf is the expected sample_fraction.
Chi2Result chi2_sphere(const std::function<std::optional<Vec3>(Vec2, float)>& sample,
                       const std::function<double(const Vec3&)>& pdf, const Chi2Options& o = {});

// Points in the unit square [0,1]^2 (warps to square domains, distributions); pdf w.r.t. area.
Chi2Result chi2_square(const std::function<std::optional<Vec2>(Vec2, float)>& sample,
                       const std::function<double(const Vec2&)>& pdf, const Chi2Options& o = {});

// Regularized upper incomplete gamma function Q(a, x) = Gamma(a, x) / Gamma(a); the chi-square
// survival function with k degrees of freedom is Q(k/2, x/2).
double regularized_gamma_q(double a, double x);
// P-value of Pearson's statistic `chi2` with `dof` degrees of freedom.
double chi2_p_value(double chi2, int dof);

}  // namespace nytr::sampling
