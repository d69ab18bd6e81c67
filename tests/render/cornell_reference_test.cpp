// The Cornell box against a converged reference: a real, failable statistical test.
//
// tests/render/ref/cornell-64.exr is the box at 64x64, 16384 spp (make_reference.sh regenerates it
// with exactly the command line of kRenderArgs). The test renders the same view K times at 256 spp
// with independent seeds, measures each pixel's standard error from those K renders, adds the
// reference's own (smaller) variance, and asserts
//   * at least 99% of pixel-channels lie within 4σ of the reference (t with K-1 = 7 dof: ~0.5%
//     expected outside), and none beyond a Bonferroni bound at a 1e-3 family-wise rate;
//   * the image mean (per channel) lies within 4σ of the reference's, σ from the per-pixel
//     variances (pixels are independent: the sampler hashes the pixel);
// and checks that it has power: the same statistics reject the reference scaled by 1% (pt, 256
// spp) or 3% (the other unbiased integrators of the registry, at 64 spp: lt and bdpt are slower per
// sample and noisier on this diffuse scene). Parameterised over every unbiased integrator.
#include <algorithm>
#include <cctype>
#include <cmath>

#include "integrators/integrator.h"
#include "integrators_under_test.h"
#include "nytr_test.h"

namespace nytr::test {
namespace {

constexpr int kSeeds = 8, kSpp = 256, kSize = 64;

std::vector<std::string> render_args_of(const std::string& nyg, const std::string& out, int seed, int spp,
                                        const std::string& integrator) {
  return {nyg,
          "--camera-pos",
          "278,273,-800",
          "--camera-look",
          "278,273,0",
          "--camera-up",
          "0,1,0",
          "--fov",
          "39.3077",
          "--size",
          "64x64",
          "--spp",
          std::to_string(spp),
          "--integrator",
          integrator,
          "--seed",
          std::to_string(seed),
          "--no-preview",
          "-q",
          "-o",
          out};
}

// An integrator under test: its name, then optional ":key=value" settings of its `integrator` object
// ("bdpt:light_paths=0.3": bdpt tracing a light subpath for 30% of the camera samples).
std::vector<std::string> render_args(const std::string& nyg, const std::string& out, int seed, int spp,
                                     const std::string& spec) {
  std::vector<std::string> sets;
  std::string integrator = spec;
  if (size_t colon = spec.find(':'); colon != std::string::npos) {
    integrator = spec.substr(0, colon);
    for (size_t b = colon + 1; b <= spec.size();) {
      size_t e = std::min(spec.find(':', b), spec.size());
      sets.push_back("--set");
      sets.push_back("integrator." + spec.substr(b, e - b));
      b = e + 1;
    }
  }
  std::vector<std::string> args = render_args_of(nyg, out, seed, spp, integrator);
  args.insert(args.end(), sets.begin(), sets.end());
  return args;
}

class CornellReference : public ::testing::TestWithParam<std::string> {};

TEST_P(CornellReference, MatchesConvergedReferenceWithinNoise) {
  const std::string integrator = GetParam();
  const int spp = integrator == "pt" ? kSpp : 64;
  const double power_scale = integrator == "pt" ? 1.01 : 1.03;  // bdpt's variants as bdpt
  const std::string ref_path = source_dir() + "/tests/render/ref/cornell-64.exr";
  ASSERT_TRUE(fs::exists(ref_path)) << ref_path << " is missing: run tests/render/make_reference.sh BUILD_DIR";
  film::ExrImage ref = film::read_exr(ref_path);
  ASSERT_EQ(ref.width, kSize);
  ASSERT_EQ(ref.height, kSize);
  const double ref_spp = std::stod(ref.attributes.at("nytr/spp"));
  ASSERT_GE(ref_spp, 16.0 * spp) << "the reference must be far better converged than the test";
  // The reference must not share samples with the test renders.
  ASSERT_GT(std::stoi(ref.attributes.at("nytr/seed")), kSeeds);

  ScratchDir dir;
  build_cornell(dir / "cornell.nyg");
  std::vector<film::ExrImage> imgs;
  for (int k = 1; k <= kSeeds; ++k) {
    std::string out = dir / ("seed" + std::to_string(k) + ".exr");
    ToolRun r = render(render_args(dir / "cornell.nyg", out, k, spp, integrator));
    ASSERT_EQ(r.code, 0) << r.err;
    EXPECT_EQ(r.err, "");
    imgs.push_back(film::read_exr(out));
  }

  const size_t n = size_t(kSize) * kSize;
  const double t_every = student_t_two_sided_quantile(1e-3 / double(3 * n), kSeeds - 1);
  size_t checked = 0, within4 = 0, exact = 0;
  double max_t = 0, sum_rel_sigma = 0;
  std::vector<double> sigmas;
  for (const char* c : {"R", "G", "B"}) {
    SeedStats s = seed_stats(imgs, c);
    const auto& rv = channel(ref, c);
    const auto& ref_alpha = channel(ref, "A");
    double sum_diff = 0, sum_var = 0, sum_diff_scaled = 0, sum_ref = 0;
    size_t within4_scaled = 0;
    for (size_t i = 0; i < n; ++i) {
      // Variance of the test mean, plus the reference's: one seed's variance is se²·K at kSpp, so
      // at ref_spp it is se²·K·kSpp/ref_spp (an overestimate for a low-discrepancy sampler).
      double var = s.stderr_[i] * s.stderr_[i] * (1.0 + kSeeds * spp / ref_spp);
      double sigma = std::sqrt(var), diff = s.mean[i] - rv[i];
      sum_diff += diff;
      sum_var += var;
      sum_ref += rv[i];
      sum_diff_scaled += s.mean[i] - power_scale * rv[i];
      ++checked;
      if (sigma == 0) {
        // No variance at all (a pixel seeing only the black outside): exact agreement.
        ++exact;
        ++within4;
        ++within4_scaled;
        if (ref_alpha[i] >= 0.02f) {
          EXPECT_NEAR(s.mean[i], rv[i], 1e-6) << "pixel " << i % kSize << "," << i / kSize;
        }
        continue;
      }
      sigmas.push_back(sigma);
      sum_rel_sigma += rv[i] > 0 ? sigma / rv[i] : 0;
      double t = std::abs(diff) / sigma;
      max_t = std::max(max_t, t);
      within4 += t <= 4;
      within4_scaled += std::abs(s.mean[i] - power_scale * rv[i]) <= 4 * sigma;
      // The per-pixel bound assumes a near-normal mean over the seeds; a pixel the box covers by a
      // sliver (reference alpha under 2 %) gets its light from rare hits, or for integrators that
      // splat from rare light-path vertices seen in it, and its seed-to-seed σ is no measure of
      // its error. Such pixels still count in the 4σ fraction and the image means.
      if (ref_alpha[i] < 0.02f) continue;
      EXPECT_LE(t, t_every) << "pixel " << i % kSize << "," << i / kSize << " channel " << c << ": " << s.mean[i]
                            << " vs reference " << rv[i] << ", σ " << sigma;
    }
    double sigma_mean = std::sqrt(sum_var) / double(n), z = sum_diff / double(n) / sigma_mean;
    EXPECT_LE(std::abs(z), 4.0) << "channel " << c << ": image mean " << sum_diff / double(n) + sum_ref / double(n)
                                << " vs reference " << sum_ref / double(n) << ", σ " << sigma_mean;
    // Power: a 1% (3%) brighter reference is rejected by the image-mean criterion.
    double z_scaled = sum_diff_scaled / double(n) / sigma_mean;
    EXPECT_GT(std::abs(z_scaled), 4.0) << "the test cannot see a " << (power_scale - 1) * 100 << "% error in channel "
                                       << c;
    std::printf(
        "[cornell %s %s] image mean %.5f vs reference %.5f: z = %.2f (σ of the mean %.3g, %.3g relative); "
        "a %.0f%% error would give z = %.1f and %.1f%% of pixels within 4σ\n",
        integrator.c_str(), c, sum_diff / double(n) + sum_ref / double(n), sum_ref / double(n), z, sigma_mean,
        sigma_mean / (sum_ref / double(n)), (power_scale - 1) * 100, z_scaled,
        100.0 * double(within4_scaled) / double(n));
  }
  double frac = double(within4) / double(checked);
  EXPECT_GE(frac, 0.99) << "fraction of pixel-channels within 4σ of the reference";
  std::sort(sigmas.begin(), sigmas.end());
  std::printf(
      "[cornell %s] %zu pixel-channels, %zu without variance; per-pixel σ median %.4g (mean relative %.3g); "
      "%.2f%% within 4σ; max |t| %.2f (bound %.2f)\n",
      integrator.c_str(), checked, exact, sigmas.empty() ? 0.0 : sigmas[sigmas.size() / 2],
      sum_rel_sigma / double(std::max<size_t>(1, sigmas.size())), 100 * frac, max_t, t_every);
}

INSTANTIATE_TEST_SUITE_P(Unbiased, CornellReference, ::testing::ValuesIn(converging_integrators()),
                         integrator_param_name);
// bdpt taking its light subpaths and inner connections for a part of the camera samples only: the
// estimates of the strategies taken less often are scaled, and MIS weighs them by their counts.
INSTANTIATE_TEST_SUITE_P(Counted, CornellReference,
                         ::testing::Values("bdpt:light_paths=0.3:connections=0.4", "bdpt:connections=0.25"),
                         [](const ::testing::TestParamInfo<std::string>& i) {
                           std::string n;
                           for (char c : i.param) n += std::isalnum(static_cast<unsigned char>(c)) ? c : '_';
                           return n;
                         });

}  // namespace
}  // namespace nytr::test
