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

#include "nytr_test.h"

namespace nytr::test {
namespace {

constexpr int kSize = 32, kSpp = 64, kSeeds = 40;

struct FurnaceResult {
  int W = kSize, H = kSize;
  std::vector<double> mean, se, alpha;  // per pixel, residual averaged over seeds (R G B interleaved)
  std::vector<film::ExrImage> imgs;
};

FurnaceResult render_furnace(const ScratchDir& dir, double albedo) {
  geometry::write_geometry(dir / "sphere.nyg", uv_sphere(0, 0, 0, 1.0, 64, 128, lambert_tree(albedo, albedo, albedo)));
  write_text(dir / "scene.json", R"({
    "camera": {"position": [0, 0, -4], "look_at": [0, 0, 0], "up": [0, 1, 0], "fov": 40},
    "film": {"width": )" + std::to_string(kSize) + R"(, "height": )" + std::to_string(kSize) +
                                     R"(, "spp": )" + std::to_string(kSpp) + R"(},
    "lights": [{"type": "environment", "radiance": 1}],
    "objects": [{"geometry": "sphere.nyg"}]
  })");
  FurnaceResult r;
  const size_t n = size_t(kSize) * kSize;
  std::vector<std::vector<double>> residuals;
  r.alpha.assign(n, 0.0);
  for (int k = 0; k < kSeeds; ++k) {
    std::string out = dir / ("furnace-" + std::to_string(k) + ".exr");
    ToolRun t = render({dir / "scene.json", "-o", out, "--seed", std::to_string(k + 1), "--no-preview", "-q"});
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

// The per-pixel standard error pooled over the 3x3 neighbourhood (9 (K-1) degrees of freedom
// instead of K-1, so a 5σ bound is not at the mercy of one pixel's small-sample variance).
double pooled_se(const FurnaceResult& r, int x, int y, int c) {
  double v = 0;
  int m = 0;
  for (int dy = -1; dy <= 1; ++dy)
    for (int dx = -1; dx <= 1; ++dx) {
      int xx = x + dx, yy = y + dy;
      if (xx < 0 || yy < 0 || xx >= r.W || yy >= r.H) continue;
      double s = r.se[3 * (size_t(yy) * r.W + xx) + c];
      v += s * s;
      ++m;
    }
  return std::sqrt(v / m);
}

// Float rounding of one sample's radiance through the path (a few dozen float operations).
constexpr double kFloatEps = 1e-5;

void check_furnace(double albedo) {
  ScratchDir dir;
  FurnaceResult r = render_furnace(dir, albedo);
  const size_t n = size_t(r.W) * r.H;
  int sphere_pixels = 0, background = 0, within4 = 0, checked = 0;
  double sum_res[3] = {0, 0, 0}, sum_var[3] = {0, 0, 0}, max_z = 0, se_sum = 0;
  for (int y = 0; y < r.H; ++y)
    for (int x = 0; x < r.W; ++x) {
      size_t i = size_t(y) * r.W + x;
      bool any_hit = false;
      for (const auto& im : r.imgs) any_hit = any_hit || channel(im, "A")[i] > 0.f;
      if (!any_hit) {
        // Every sample escaped and carries exactly Le = 1: zero variance, only rounding.
        ++background;
        for (const auto& im : r.imgs)
          for (const char* c : {"R", "G", "B"}) ASSERT_NEAR(channel(im, c)[i], 1.0, kFloatEps) << "background pixel " << x << "," << y;
        continue;
      }
      ++sphere_pixels;
      for (int c = 0; c < 3; ++c) {
        double m = r.mean[3 * i + c], se = r.se[3 * i + c], pse = pooled_se(r, x, y, c);
        ++checked;
        if (std::abs(m) <= 4 * se + kFloatEps) ++within4;
        max_z = std::max(max_z, std::abs(m) / (pse + kFloatEps));
        if (std::getenv("NYTR_TEST_VERBOSE") && std::abs(m) > 3 * pse)
          std::printf("  pixel %d,%d c%d alpha %.3f residual %.5f se %.5f pooled %.5f\n", x, y, c, r.alpha[i], m, se, pse);
        EXPECT_LE(std::abs(m), 5.5 * pse + kFloatEps)
            << "pixel " << x << "," << y << " channel " << c << ": mean " << m + 1.0 << " vs the closed form, alpha "
            << r.alpha[i] << ", pooled standard error " << pse;
        sum_res[c] += m;
        sum_var[c] += se * se;
        se_sum += se;
      }
    }
  ASSERT_GT(sphere_pixels, n / 8) << "the sphere should cover a good part of the image";
  ASSERT_GT(background, n / 4);
  // The mean residual over the sphere: the sharpest test of a bias (an energy loss of 0.1 % shows).
  for (int c = 0; c < 3; ++c) {
    double mean = sum_res[c] / sphere_pixels, sigma = std::sqrt(sum_var[c]) / sphere_pixels;
    EXPECT_LE(std::abs(mean), 4 * sigma + kFloatEps)
        << "albedo " << albedo << ", channel " << c << ": mean residual over the sphere " << mean << ", σ " << sigma;
  }
  // Fraction of pixel-channels within 4 of their own standard errors (t with K-1 = 7 dof: 0.5 %
  // expected outside).
  double frac = double(within4) / checked;
  EXPECT_GE(frac, 0.98);
  std::printf("[furnace albedo %.2f] %d sphere pixels, mean per-pixel standard error %.4g, %.2f%% within 4σ, max |z| (pooled) %.2f\n",
              albedo, sphere_pixels, se_sum / checked, 100 * frac, max_z);
}

TEST(Furnace, WhiteSphereIsOneEverywhere) { check_furnace(1.0); }

TEST(Furnace, GreySphereIsAlbedoTimesEnvironment) { check_furnace(0.5); }

}  // namespace
}  // namespace nytr::test
