// White furnace and its grey variant, through the real nytr-render binary.
//
// A convex Lambert object inside a constant environment of radiance Le only ever sees the
// environment, so its outgoing radiance is exactly ρ·Le everywhere (pbrt-v4 integrators_test: the
// Kd = 0.5 sphere in a uniform environment); with ρ = 1 every pixel, sphere and background, is Le.
// Each pixel is a mixture of hit samples (ρ·Le) and escaped samples (exactly Le), and alpha is the
// hit fraction of the very same samples, so per render
//     E[beauty] = alpha·ρ·Le + (1 - alpha)·Le        (exact, no footprint term).
// The residual beauty - that is rendered with K independent seeds; its per-pixel standard error is
// measured from the K renders, and every tolerance below is a multiple of it.
#include <algorithm>
#include <cmath>

#include "integrators/integrator.h"
#include "integrators_under_test.h"
#include "nytr_test.h"

namespace nytr::test {
namespace {

// Each nytr-render run costs ~0.5 s of start-up, so K is a compromise: 15 degrees of freedom
// per pixel standard error.
constexpr int kSize = 32, kSpp = 32, kSeeds = 16;

struct FurnaceResult {
  int W = kSize, H = kSize;
  std::vector<double> mean, se, alpha;  // per pixel, residual averaged over seeds (R G B interleaved)
  std::vector<film::ExrImage> imgs;
};

FurnaceResult render_furnace(const ScratchDir& dir, double albedo, const std::string& integrator) {
  geometry::write_geometry(dir / "sphere.nyg", uv_sphere(0, 0, 0, 1.0, 64, 128, lambert_tree(albedo, albedo, albedo)));
  write_text(dir / "scene.json", R"({
    "camera": {"position": [0, 0, -4], "look_at": [0, 0, 0], "up": [0, 1, 0], "fov": 40},
    "film": {"width": )" + std::to_string(kSize) +
                                     R"(, "height": )" + std::to_string(kSize) + R"(, "spp": )" + std::to_string(kSpp) +
                                     R"(},
    "lights": [{"type": "environment", "radiance": 1}],
    "objects": [{"geometry": "sphere.nyg"}]
  })");
  FurnaceResult r;
  const size_t n = size_t(kSize) * kSize;
  std::vector<std::vector<double>> residuals;
  r.alpha.assign(n, 0.0);
  for (int k = 0; k < kSeeds; ++k) {
    std::string out = dir / ("furnace-" + std::to_string(k) + ".exr");
    ToolRun t = render({dir / "scene.json", "-o", out, "--seed", std::to_string(k + 1), "--integrator", integrator,
                        "--no-preview", "-q"});
    EXPECT_EQ(t.code, 0) << t.err;
    EXPECT_EQ(t.err, "");
    r.imgs.push_back(film::read_exr(out));
    const auto& im = r.imgs.back();
    const auto& A = channel(im, "A");
    std::vector<double> res(3 * n);
    const char* rgb[3] = {"R", "G", "B"};
    for (int c = 0; c < 3; ++c) {
      const auto& L = channel(im, rgb[c]);
      for (size_t i = 0; i < n; ++i) res[3 * i + c] = L[i] - (A[i] * albedo + (1.0 - A[i]) * 1.0);
    }
    for (size_t i = 0; i < n; ++i) r.alpha[i] += A[i] / kSeeds;
    residuals.push_back(std::move(res));
  }
  r.mean.assign(3 * n, 0.0);
  r.se.assign(3 * n, 0.0);
  for (const auto& res : residuals)
    for (size_t i = 0; i < 3 * n; ++i) r.mean[i] += res[i] / kSeeds;
  for (const auto& res : residuals)
    for (size_t i = 0; i < 3 * n; ++i) r.se[i] += (res[i] - r.mean[i]) * (res[i] - r.mean[i]);
  for (size_t i = 0; i < 3 * n; ++i) r.se[i] = std::sqrt(r.se[i] / (kSeeds - 1) / kSeeds);
  return r;
}

// Float rounding of one sample's radiance through the path (a few dozen float operations).
constexpr double kFloatEps = 1e-5;

void check_furnace(double albedo, const std::string& integrator) {
  ScratchDir dir;
  FurnaceResult r = render_furnace(dir, albedo, integrator);
  const size_t n = size_t(r.W) * r.H;
  // Every pixel: its t statistic against the closed form, at a family-wise false-alarm rate of
  // 1e-3 over all pixel-channels (Bonferroni), with K-1 degrees of freedom.
  const double t_every = student_t_two_sided_quantile(1e-3 / double(3 * n), kSeeds - 1);
  int sphere_pixels = 0, background = 0, within4 = 0, checked = 0;
  double sum_res[3] = {0, 0, 0}, sum_var[3] = {0, 0, 0}, max_t = 0, se_sum = 0;
  for (int y = 0; y < r.H; ++y)
    for (int x = 0; x < r.W; ++x) {
      size_t i = size_t(y) * r.W + x;
      bool any_hit = false;
      // Within a pixel of the silhouette a pixel whose samples all escaped may still be partly
      // covered: integrators that splat (lt, bdpt) then add light from the sphere there, so only
      // pixels away from it are exactly Le; the others go through the statistical test.
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) {
          const int xx = std::clamp(x + dx, 0, r.W - 1), yy = std::clamp(y + dy, 0, r.H - 1);
          for (const auto& im : r.imgs) any_hit = any_hit || channel(im, "A")[size_t(yy) * r.W + xx] > 0.f;
        }
      if (!any_hit) {
        // Every sample escaped and carries exactly Le = 1: zero variance, only rounding.
        ++background;
        for (const auto& im : r.imgs)
          for (const char* c : {"R", "G", "B"})
            ASSERT_NEAR(channel(im, c)[i], 1.0, kFloatEps) << "background pixel " << x << "," << y;
        continue;
      }
      ++sphere_pixels;
      for (int c = 0; c < 3; ++c) {
        double m = r.mean[3 * i + c], se = r.se[3 * i + c];
        ++checked;
        if (std::abs(m) <= 4 * se + kFloatEps) ++within4;
        max_t = std::max(max_t, std::abs(m) / (se + kFloatEps));
        EXPECT_LE(std::abs(m), t_every * se + kFloatEps)
            << "pixel " << x << "," << y << " channel " << c << ": mean " << m + 1.0 - (1.0 - albedo) * r.alpha[i]
            << " vs the closed form " << 1.0 - (1.0 - albedo) * r.alpha[i] << ", alpha " << r.alpha[i]
            << ", standard error " << se;
        sum_res[c] += m;
        sum_var[c] += se * se;
        se_sum += se;
      }
    }
  ASSERT_GT(sphere_pixels, n / 8) << "the sphere should cover a good part of the image";
  ASSERT_GT(background, n / 4);
  // The mean residual over the sphere: the sharpest test of a bias (an energy loss of 0.1 % shows).
  double worst_mean_z = 0;
  for (int c = 0; c < 3; ++c) {
    double mean = sum_res[c] / sphere_pixels, sigma = std::sqrt(sum_var[c]) / sphere_pixels;
    worst_mean_z = std::max(worst_mean_z, std::abs(mean) / sigma);
    EXPECT_LE(std::abs(mean), 4 * sigma + kFloatEps)
        << "albedo " << albedo << ", channel " << c << ": mean residual over the sphere " << mean << ", σ " << sigma;
  }
  // Fraction of pixel-channels within 4 of their own standard errors (t with 15 dof: 0.1 %
  // expected outside).
  double frac = double(within4) / checked;
  EXPECT_GE(frac, 0.99);
  std::printf(
      "[furnace %s albedo %.2f] %d sphere pixels, mean per-pixel standard error %.4g (%d seeds x %d spp), "
      "%.2f%% within 4σ, max |t| %.2f (bound %.2f), sphere-mean |z| %.2f\n",
      integrator.c_str(), albedo, sphere_pixels, se_sum / checked, kSeeds, kSpp, 100 * frac, max_t, t_every,
      worst_mean_z);
}

TEST(StudentT, KnownValues) {
  EXPECT_NEAR(student_t_two_sided_p(1.0, 1.0), 0.5, 1e-9);                         // Cauchy
  EXPECT_NEAR(student_t_two_sided_p(2.0, 2.0), 1.0 - 2.0 / std::sqrt(6.0), 1e-9);  // closed form for 2 dof
  EXPECT_NEAR(student_t_two_sided_p(4.0, 1e7), 6.334248e-5, 1e-9);                 // normal limit
  EXPECT_NEAR(student_t_two_sided_quantile(0.05, 1e7), 1.959964, 1e-5);
}

// Every unbiased integrator of the registry.
class Furnace : public ::testing::TestWithParam<std::string> {};

TEST_P(Furnace, WhiteSphereIsOneEverywhere) { check_furnace(1.0, GetParam()); }

TEST_P(Furnace, GreySphereIsAlbedoTimesEnvironment) { check_furnace(0.5, GetParam()); }

INSTANTIATE_TEST_SUITE_P(Unbiased, Furnace, ::testing::ValuesIn(converging_integrators()), integrator_param_name);

}  // namespace
}  // namespace nytr::test
