// sampling/chi2.cpp — the chi-square harness (see chi2.h).
#include "sampling/chi2.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numbers>
#include <numeric>
#include <vector>

#include "sampling/hash.h"

namespace nytr::sampling {

// ---- incomplete gamma (series for x < a + 1, Legendre's continued fraction otherwise) ----------

namespace {

constexpr double kGammaEps = 1e-15;
constexpr int kGammaMaxIter = 100000;

// P(a, x) = e^-x x^a / Gamma(a) * sum_n x^n / (a (a+1) ... (a+n)).
double gamma_p_series(double a, double x) {
  double term = 1.0 / a, sum = term;
  for (int n = 1; n < kGammaMaxIter; ++n) {
    term *= x / (a + n);
    sum += term;
    if (std::abs(term) < std::abs(sum) * kGammaEps) break;
  }
  return sum * std::exp(-x + a * std::log(x) - std::lgamma(a));
}

// Q(a, x) = e^-x x^a / Gamma(a) * 1/(x+1-a- 1(1-a)/(x+3-a- 2(2-a)/(x+5-a- ...))), evaluated with
// the modified Lentz method.
double gamma_q_continued_fraction(double a, double x) {
  constexpr double tiny = 1e-300;
  double b = x + 1.0 - a;
  double c = 1.0 / tiny;
  double d = 1.0 / b;
  double h = d;
  for (int i = 1; i < kGammaMaxIter; ++i) {
    double an = -i * (i - a);
    b += 2.0;
    d = an * d + b;
    if (std::abs(d) < tiny) d = tiny;
    c = b + an / c;
    if (std::abs(c) < tiny) c = tiny;
    d = 1.0 / d;
    double delta = d * c;
    h *= delta;
    if (std::abs(delta - 1.0) < kGammaEps) break;
  }
  return std::exp(-x + a * std::log(x) - std::lgamma(a)) * h;
}

}  // namespace

double regularized_gamma_q(double a, double x) {
  if (!(a > 0.0) || std::isnan(x)) return std::numeric_limits<double>::quiet_NaN();
  if (x <= 0.0) return 1.0;
  if (x == std::numeric_limits<double>::infinity()) return 0.0;
  if (x < a + 1.0) return std::clamp(1.0 - gamma_p_series(a, x), 0.0, 1.0);
  return std::clamp(gamma_q_continued_fraction(a, x), 0.0, 1.0);
}

double chi2_p_value(double chi2, int dof) {
  if (dof <= 0) return 1.0;
  return regularized_gamma_q(0.5 * dof, 0.5 * chi2);
}

// ---- numerical integration ---------------------------------------------------------------------

namespace {

// Adaptive Simpson (Kuncir 1962, Lyness 1969) with Richardson extrapolation; min_depth forces an
// initial subdivision so that a narrow lobe between the first five nodes is not missed.
template <typename F>
double simpson(F& f, double a, double b, double fa, double fm, double fb, double whole, double eps, int depth,
               int min_depth) {
  double m = 0.5 * (a + b), lm = 0.5 * (a + m), rm = 0.5 * (m + b);
  double flm = f(lm), frm = f(rm);
  double left = (m - a) / 6.0 * (fa + 4.0 * flm + fm);
  double right = (b - m) / 6.0 * (fm + 4.0 * frm + fb);
  double delta = left + right - whole;
  if (depth <= 0 || (min_depth <= 0 && std::abs(delta) <= 15.0 * eps)) return left + right + delta / 15.0;
  return simpson(f, a, m, fa, flm, fm, left, 0.5 * eps, depth - 1, min_depth - 1) +
         simpson(f, m, b, fm, frm, fb, right, 0.5 * eps, depth - 1, min_depth - 1);
}

template <typename F>
double integrate_1d(F&& f, double a, double b, double eps, int max_depth = 18, int min_depth = 3) {
  double fa = f(a), fm = f(0.5 * (a + b)), fb = f(b);
  double whole = (b - a) / 6.0 * (fa + 4.0 * fm + fb);
  return simpson(f, a, b, fa, fm, fb, whole, eps, max_depth, min_depth);
}

// Integral of f(a, b) over [a0,a1] x [b0,b1], nested; f has the absolute tolerance eps overall.
template <typename F>
double integrate_2d(F&& f, double a0, double a1, double b0, double b1, double eps) {
  double inner_eps = 0.25 * eps / (a1 - a0);
  auto g = [&](double a) { return integrate_1d([&](double b) { return f(a, b); }, b0, b1, inner_eps); };
  return integrate_1d(g, a0, a1, 0.5 * eps);
}

// ---- the test ----------------------------------------------------------------------------------

struct Domain {
  int rows, cols;
  // Integral of the pdf over bin (row, col); sets *bad if the pdf was not finite or negative.
  std::function<double(int, int, double eps, bool* bad)> integrate_bin;
};

std::string format_grid(const std::vector<double>& v, int rows, int cols, const char* title, const char* fmt) {
  std::string s = std::string(title) + "\n";
  char buf[64];
  for (int r = 0; r < rows; ++r) {
    for (int c = 0; c < cols; ++c) {
      std::snprintf(buf, sizeof buf, fmt, v[size_t(r) * cols + c]);
      s += buf;
    }
    s += "\n";
  }
  return s;
}

Chi2Result run_test(const Domain& dom, const std::function<int(Pcg32&, bool* absorbed, std::string* invalid)>& draw,
                    const Chi2Options& o, const char* row_name, const char* col_name) {
  Chi2Result res;
  const int nbins = dom.rows * dom.cols;
  const double n = double(o.samples);
  char buf[512];

  // Expected probabilities.
  std::vector<double> prob(size_t(nbins), 0.0);
  bool bad_pdf = false;
  for (int r = 0; r < dom.rows; ++r)
    for (int c = 0; c < dom.cols; ++c) {
      // Coarse estimate first, for a relative tolerance; the absolute floor keeps the error in an
      // expected count below 1e-3.
      double coarse = dom.integrate_bin(r, c, -1.0, &bad_pdf);
      double eps = 1e-5 * std::abs(coarse) + 1e-3 / n;
      prob[size_t(r) * dom.cols + c] = dom.integrate_bin(r, c, eps, &bad_pdf);
    }
  res.pdf_integral = std::accumulate(prob.begin(), prob.end(), 0.0);

  // Observed counts.
  std::vector<double> obs(size_t(nbins), 0.0);
  Pcg32 rng(o.seed, 0x5851f42d4c957f2dULL ^ o.seed);
  uint64_t accepted = 0;
  std::string invalid;
  for (uint64_t i = 0; i < o.samples; ++i) {
    bool absorbed = false;
    int b = draw(rng, &absorbed, &invalid);
    if (absorbed) continue;
    if (b < 0) break;
    ++accepted;
    obs[size_t(b)] += 1.0;
  }
  res.sample_fraction = o.samples ? double(accepted) / n : 0.0;
  std::vector<double> expected(prob);
  for (double& e : expected) e *= n;

  auto fail_with_histograms = [&](const std::string& why) {
    res.passed = false;
    res.report = why;
    std::snprintf(buf, sizeof buf, "\n(rows: %d %s bins, columns: %d %s bins; %llu samples)\n", dom.rows, row_name,
                  dom.cols, col_name, (unsigned long long)o.samples);
    res.report += buf;
    res.report += format_grid(obs, dom.rows, dom.cols, "observed counts:", "%8.0f");
    res.report += format_grid(expected, dom.rows, dom.cols, "expected counts:", "%8.1f");
    std::vector<double> z(static_cast<size_t>(nbins));
    for (int i = 0; i < nbins; ++i)
      z[size_t(i)] = expected[size_t(i)] > 0 ? (obs[size_t(i)] - expected[size_t(i)]) / std::sqrt(expected[size_t(i)])
                                             : (obs[size_t(i)] > 0 ? 99.0 : 0.0);
    res.report += format_grid(z, dom.rows, dom.cols, "(observed - expected) / sqrt(expected):", "%8.2f");
    return res;
  };

  if (!invalid.empty()) return fail_with_histograms("invalid sample: " + invalid);
  if (bad_pdf) return fail_with_histograms("the pdf returned a negative or non-finite value");

  // Categories: the bins, plus "absorbed" when the pdf clearly claims absorption.
  std::vector<std::pair<double, double>> cats;  // (expected, observed)
  cats.reserve(size_t(nbins) + 1);
  for (int i = 0; i < nbins; ++i) cats.emplace_back(expected[size_t(i)], obs[size_t(i)]);
  double absorbed_expected = n * (1.0 - res.pdf_integral);
  if (1.0 - res.pdf_integral > 1e-3 && absorbed_expected >= o.min_expected)
    cats.emplace_back(absorbed_expected, n - double(accepted));

  // Pearson's statistic with pooling of the low-expectation categories (as Mitsuba's chi2.py).
  std::sort(cats.begin(), cats.end());
  double chi2 = 0, pool_e = 0, pool_o = 0;
  int ncat = 0;
  for (auto [e, ob] : cats) {
    if (e <= 0.0) {
      if (ob > 0.0) {
        std::snprintf(buf, sizeof buf, "%.0f samples fell in bins where the pdf integrates to 0", ob);
        return fail_with_histograms(buf);
      }
      continue;
    }
    if (e < o.min_expected) {
      pool_e += e;
      pool_o += ob;
      if (pool_e >= o.min_expected) {
        chi2 += (pool_o - pool_e) * (pool_o - pool_e) / pool_e;
        ++ncat;
        pool_e = pool_o = 0;
      }
      continue;
    }
    chi2 += (ob - e) * (ob - e) / e;
    ++ncat;
  }
  if (pool_e > 0.0) {
    chi2 += (pool_o - pool_e) * (pool_o - pool_e) / pool_e;
    ++ncat;
  }
  res.chi2 = chi2;
  res.dof = ncat - 1;
  res.p_value = chi2_p_value(chi2, res.dof);
  double threshold = 1.0 - std::pow(1.0 - o.significance, 1.0 / std::max(1, o.test_count));
  res.passed = res.p_value >= threshold;
  std::snprintf(buf, sizeof buf,
                "chi2 = %.3f, dof = %d, p = %.4g (fail below %.4g); pdf integral = %.6f, sample fraction = %.6f", chi2,
                res.dof, res.p_value, threshold, res.pdf_integral, res.sample_fraction);
  if (!res.passed) return fail_with_histograms(std::string("chi-square test rejected the pdf: ") + buf);
  res.report = buf;
  return res;
}

}  // namespace

Chi2Result chi2_sphere(const std::function<std::optional<Vec3>(Vec2, float)>& sample,
                       const std::function<double(const Vec3&)>& pdf, const Chi2Options& o) {
  const int rows = std::max(1, o.theta_bins), cols = std::max(1, o.phi_bins);
  const double dc = 2.0 / rows, dphi = 2.0 * std::numbers::pi / cols;
  Domain dom{rows, cols, nullptr};
  dom.integrate_bin = [&](int r, int c, double eps, bool* bad) {
    // d(omega) = d(cos theta) d(phi).
    auto f = [&](double z, double phi) {
      double s = std::sqrt(std::max(0.0, 1.0 - z * z));
      double p = pdf(Vec3(float(s * std::cos(phi)), float(s * std::sin(phi)), float(z)));
      if (!std::isfinite(p) || p < 0.0) {
        *bad = true;
        return 0.0;
      }
      return p;
    };
    double z0 = -1.0 + r * dc, z1 = r + 1 == rows ? 1.0 : -1.0 + (r + 1) * dc;
    double p0 = c * dphi, p1 = (c + 1) * dphi;
    if (eps < 0.0) {  // coarse: 5 x 5 midpoint rule
      double s = 0;
      for (int i = 0; i < 5; ++i)
        for (int j = 0; j < 5; ++j) s += f(z0 + (i + 0.5) * (z1 - z0) / 5, p0 + (j + 0.5) * (p1 - p0) / 5);
      return s * (z1 - z0) * (p1 - p0) / 25.0;
    }
    return integrate_2d(f, z0, z1, p0, p1, eps);
  };
  auto draw = [&](Pcg32& rng, bool* absorbed, std::string* invalid) -> int {
    Vec2 u2(rng.next_float(), rng.next_float());
    float u1 = rng.next_float();
    std::optional<Vec3> w = sample(u2, u1);
    if (!w) {
      *absorbed = true;
      return 0;
    }
    float len = glm::length(*w);
    if (!is_finite(*w) || std::abs(len - 1.f) > 1e-3f) {
      char buf[256];
      std::snprintf(buf, sizeof buf, "sample(u = (%.9g, %.9g), %.9g) returned (%g, %g, %g), length %g", u2.x, u2.y, u1,
                    w->x, w->y, w->z, len);
      *invalid = buf;
      return -1;
    }
    double z = std::clamp(double(w->z) / len, -1.0, 1.0);
    double phi = std::atan2(double(w->y), double(w->x));
    if (phi < 0.0) phi += 2.0 * std::numbers::pi;
    int r = std::clamp(int((z + 1.0) / dc), 0, rows - 1);
    int c = std::clamp(int(phi / dphi), 0, cols - 1);
    return r * cols + c;
  };
  return run_test(dom, draw, o, "cos(theta)", "phi");
}

Chi2Result chi2_square(const std::function<std::optional<Vec2>(Vec2, float)>& sample,
                       const std::function<double(const Vec2&)>& pdf, const Chi2Options& o) {
  const int rows = std::max(1, o.theta_bins), cols = std::max(1, o.phi_bins);
  Domain dom{rows, cols, nullptr};
  dom.integrate_bin = [&](int r, int c, double eps, bool* bad) {
    auto f = [&](double y, double x) {
      double p = pdf(Vec2(float(x), float(y)));
      if (!std::isfinite(p) || p < 0.0) {
        *bad = true;
        return 0.0;
      }
      return p;
    };
    double y0 = double(r) / rows, y1 = double(r + 1) / rows, x0 = double(c) / cols, x1 = double(c + 1) / cols;
    if (eps < 0.0) {
      double s = 0;
      for (int i = 0; i < 5; ++i)
        for (int j = 0; j < 5; ++j) s += f(y0 + (i + 0.5) * (y1 - y0) / 5, x0 + (j + 0.5) * (x1 - x0) / 5);
      return s * (y1 - y0) * (x1 - x0) / 25.0;
    }
    return integrate_2d(f, y0, y1, x0, x1, eps);
  };
  auto draw = [&](Pcg32& rng, bool* absorbed, std::string* invalid) -> int {
    Vec2 u2(rng.next_float(), rng.next_float());
    float u1 = rng.next_float();
    std::optional<Vec2> p = sample(u2, u1);
    if (!p) {
      *absorbed = true;
      return 0;
    }
    if (!std::isfinite(p->x) || !std::isfinite(p->y) || p->x < 0.f || p->x > 1.f || p->y < 0.f || p->y > 1.f) {
      char buf[256];
      std::snprintf(buf, sizeof buf, "sample(u = (%.9g, %.9g), %.9g) returned (%g, %g), outside [0,1]^2", u2.x, u2.y,
                    u1, p->x, p->y);
      *invalid = buf;
      return -1;
    }
    int r = std::clamp(int(double(p->y) * rows), 0, rows - 1);
    int c = std::clamp(int(double(p->x) * cols), 0, cols - 1);
    return r * cols + c;
  };
  return run_test(dom, draw, o, "y", "x");
}

}  // namespace nytr::sampling
