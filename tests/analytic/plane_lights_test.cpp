// A Lambert plane (albedo ρ) under one delta light, seen from straight above, through the real
// nytr-render binary. With nothing but the plane there is no indirect light, and the radiance
// leaving a point P of the plane is in closed form:
//   point light, intensity I at Lp:           L(P) = ρ/π · I cosθ / d²
//   directional, irradiance E, travelling D:  L(P) = ρ/π · E · max(0, -D·n)
//   spot on axis, inside the inner cone:      L(P) = ρ/π · I cosθ / d²;  outside the outer cone: 0
// (d = |Lp - P|, cosθ = n·(Lp - P)/d, n = +y).
//
// A pixel's value is the mean of L over its samples' hit points, and the P channel is the mean of
// those points. Expanding L about the mean point P̄:
//   mean L = L(P̄) + ½ tr(H Σ) + O(Δ³)
// with H the Hessian of L and Σ the covariance of the hit points over the pixel footprint, which
// for a footprint spanned by ex, ez (from the neighbours' P) is (ex exᵀ + ez ezᵀ)/12. So each pixel
// is compared with L(P̄) + B, B = ½ tr(H Σ), allowing |B| for the uncertainty of that correction,
// t standard errors of the residual measured over K seeds, and float rounding; t is the Student
// quantile (K - 1 degrees of freedom) at a family-wise false-alarm rate of 1e-3 over all compared
// pixel-channels (Bonferroni), as in the furnace tests. The mean residual over the image is held to
// 4 of its standard errors: the sharper test of a bias.
//
// Every test runs for every unbiased integrator of the registry, and for lt, which converges here
// (the camera sees nothing but the diffuse plane): a delta light is reached by pt's and bdpt's
// light samples and by lt's (and bdpt's t = 1) splats of the light subpath's first vertex.
#include <algorithm>
#include <array>
#include <cmath>
#include <functional>

#include "integrators/integrator.h"
#include "integrators_under_test.h"
#include "nytr_test.h"

namespace nytr::test {
namespace {

// lt's and bdpt's splats make a pixel's value a random count of light-subpath hits (relative
// standard deviation 0.1-0.9 at 16 spp): the standard error must come from enough seeds to be a
// measure (with 3 degrees of freedom, 5 standard errors are exceeded by 1.5 % of the pixels).
constexpr int kSize = 48, kSpp = 16, kSeeds = 16;
constexpr double kPi = 3.14159265358979323846;
const std::array<double, 3> kRho = {0.8, 0.5, 0.3};
constexpr double kHalf = 1.5;       // the plane is [-1.5, 1.5]² at y = 0
constexpr double kFloatEps = 1e-5;  // relative rounding of a float32 evaluation of L and of P

using Radiance = std::function<std::array<double, 3>(double x, double z)>;

struct Img {
  std::vector<film::ExrImage> seeds;
};

Img render_plane(const ScratchDir& dir, const std::string& light_json, const std::string& integrator) {
  geometry::write_geometry(dir / "plane.nyg",
                           plane_y(-kHalf, kHalf, -kHalf, kHalf, 0.0, lambert_tree(kRho[0], kRho[1], kRho[2])));
  write_text(dir / "scene.json", R"({
    "camera": {"position": [0, 3, 0], "look_at": [0, 0, 0], "up": [0, 0, -1], "fov": 60},
    "film": {"width": )" + std::to_string(kSize) +
                                     R"(, "height": )" + std::to_string(kSize) + R"(, "spp": )" + std::to_string(kSpp) +
                                     R"(},
    "lights": [)" + light_json + R"(],
    "objects": [{"geometry": "plane.nyg"}]
  })");
  Img img;
  for (int k = 0; k < kSeeds; ++k) {
    std::string out = dir / ("plane-" + std::to_string(k) + ".exr");
    ToolRun t = render({dir / "scene.json", "-o", out, "--seed", std::to_string(k + 7), "--integrator", integrator,
                        "--no-preview", "-q"});
    EXPECT_EQ(t.code, 0) << t.err;
    EXPECT_EQ(t.err, "");
    img.seeds.push_back(film::read_exr(out));
  }
  return img;
}

struct Vec {
  double x, y, z;
};

Vec P_at(const film::ExrImage& im, int x, int y) {
  size_t i = size_t(y) * im.width + x;
  return {channel(im, "P.X")[i], channel(im, "P.Y")[i], channel(im, "P.Z")[i]};
}

// The camera's ray through the centre of pixel (x, y) meets the plane at (SPEC: vertical fov, pixel
// (0, 0) top-left, image right = forward x up; here forward = -y, up = -z, so right = +x).
Vec pixel_centre_on_plane(int x, int y) {
  double t = std::tan(60.0 * kPi / 360.0);
  double sx = (2.0 * (x + 0.5) / kSize - 1.0) * t, sy = (1.0 - 2.0 * (y + 0.5) / kSize) * t;
  return {3.0 * sx, 0.0, -3.0 * sy};
}

struct Checked {
  int compared = 0, zero = 0;
  double max_rel_err = 0, max_bias_rel = 0, max_se_rel = 0, max_t = 0, mean_z[3] = {0, 0, 0};
};

// One pixel-channel's residual (rendered - closed form, averaged over the seeds).
struct Residual {
  int x, y, ch;
  double m, se, bias_bound, expect_mean;
};

// `inside(x, z)`: where the closed form `L` holds; `dark(x, z)`: where the radiance is exactly 0.
// A pixel is compared only when its whole 3x3 neighbourhood is on the plane (the footprint lies
// within its neighbours' centres) and, for `inside`/`dark`, when all nine neighbours satisfy it.
Checked compare(const Img& img, const Radiance& L, const std::function<bool(double, double)>& inside,
                const std::function<bool(double, double)>& dark) {
  Checked out;
  std::vector<Residual> residuals;
  const char* rgb[3] = {"R", "G", "B"};
  for (int y = 1; y + 1 < kSize; ++y)
    for (int x = 1; x + 1 < kSize; ++x) {
      bool on_plane = true, all_inside = true, all_dark = true;
      for (const auto& im : img.seeds)
        for (int dy = -1; dy <= 1; ++dy)
          for (int dx = -1; dx <= 1; ++dx) {
            size_t j = size_t(y + dy) * kSize + x + dx;
            if (channel(im, "A")[j] != 1.f) on_plane = false;
            Vec q = P_at(im, x + dx, y + dy);
            all_inside = all_inside && inside(q.x, q.z);
            all_dark = all_dark && dark(q.x, q.z);
          }
      if (!on_plane) continue;
      size_t i = size_t(y) * kSize + x;
      // The P channel: on the plane, and the mean hit point is the pixel centre's (the mapping
      // from film to plane is linear for a plane facing the camera).
      Vec c = pixel_centre_on_plane(x, y);
      double pixel = 2.0 * kHalf / kSize;  // an upper bound of the footprint edge (fov shows < plane)
      for (const auto& im : img.seeds) {
        Vec p = P_at(im, x, y);
        EXPECT_NEAR(p.y, 0.0, 1e-6);
        EXPECT_NEAR(p.x, c.x, 0.1 * pixel) << "pixel " << x << "," << y;
        EXPECT_NEAR(p.z, c.z, 0.1 * pixel) << "pixel " << x << "," << y;
      }
      if (all_dark) {
        ++out.zero;
        for (const auto& im : img.seeds)
          for (const char* ch : rgb) EXPECT_EQ(channel(im, ch)[i], 0.f) << "pixel " << x << "," << y << " must be dark";
        continue;
      }
      if (!all_inside) continue;
      ++out.compared;
      for (int ch = 0; ch < 3; ++ch) {
        std::vector<double> res;
        double expect_mean = 0, bias_bound = 0;
        for (const auto& im : img.seeds) {
          Vec p = P_at(im, x, y);
          Vec pr = P_at(im, x + 1, y), pl = P_at(im, x - 1, y), pd = P_at(im, x, y + 1), pu = P_at(im, x, y - 1);
          double ex[2] = {(pr.x - pl.x) / 2, (pr.z - pl.z) / 2}, ez[2] = {(pd.x - pu.x) / 2, (pd.z - pu.z) / 2};
          // Hessian of L by central differences (h small against the footprint, large against float).
          const double h = 1e-3;
          auto f = [&](double a, double b) { return L(a, b)[size_t(ch)]; };
          double f0 = f(p.x, p.z);
          double fxx = (f(p.x + h, p.z) - 2 * f0 + f(p.x - h, p.z)) / (h * h);
          double fzz = (f(p.x, p.z + h) - 2 * f0 + f(p.x, p.z - h)) / (h * h);
          double fxz =
              (f(p.x + h, p.z + h) - f(p.x + h, p.z - h) - f(p.x - h, p.z + h) + f(p.x - h, p.z - h)) / (4 * h * h);
          auto quad = [&](const double* e) { return fxx * e[0] * e[0] + 2 * fxz * e[0] * e[1] + fzz * e[1] * e[1]; };
          double B = 0.5 * (quad(ex) + quad(ez)) / 12.0;
          double expected = f0 + B;
          res.push_back(channel(im, rgb[ch])[i] - expected);
          expect_mean += expected / kSeeds;
          bias_bound = std::max(bias_bound, std::abs(B));
        }
        double m = 0, v = 0;
        for (double r : res) m += r / kSeeds;
        for (double r : res) v += (r - m) * (r - m);
        double se = std::sqrt(v / (kSeeds - 1) / kSeeds);
        residuals.push_back({x, y, ch, m, se, bias_bound, expect_mean});
      }
    }
  const double t_every = student_t_two_sided_quantile(1e-3 / double(std::max<size_t>(residuals.size(), 1)), kSeeds - 1);
  double sum[3] = {0, 0, 0}, var[3] = {0, 0, 0}, bias[3] = {0, 0, 0};
  for (const Residual& r : residuals) {
    const double tol = r.bias_bound + t_every * r.se + kFloatEps * std::abs(r.expect_mean);
    EXPECT_LE(std::abs(r.m), tol) << "pixel " << r.x << "," << r.y << " channel " << r.ch << ": rendered "
                                  << r.m + r.expect_mean << ", closed form " << r.expect_mean << " (bias bound "
                                  << r.bias_bound << ", standard error " << r.se << ", t bound " << t_every << ")";
    sum[r.ch] += r.m;
    var[r.ch] += r.se * r.se;
    bias[r.ch] += r.bias_bound + kFloatEps * std::abs(r.expect_mean);
    if (r.se > 0) out.max_t = std::max(out.max_t, std::abs(r.m) / r.se);
    if (r.expect_mean > 0) {
      out.max_rel_err = std::max(out.max_rel_err, std::abs(r.m) / r.expect_mean);
      out.max_bias_rel = std::max(out.max_bias_rel, r.bias_bound / r.expect_mean);
      out.max_se_rel = std::max(out.max_se_rel, r.se / r.expect_mean);
    }
  }
  for (int ch = 0; ch < 3 && out.compared > 0; ++ch) {
    const double n = out.compared, mean = sum[ch] / n, sigma = std::sqrt(var[ch]) / n, b = bias[ch] / n;
    out.mean_z[ch] = sigma > 0 ? mean / sigma : 0;
    EXPECT_LE(std::abs(mean), b + 4 * sigma) << "channel " << ch << ": mean residual over the compared pixels " << mean
                                             << ", σ " << sigma << ", bias bound " << b;
  }
  return out;
}

void report(const char* what, const Checked& c) {
  std::printf(
      "[%s] %d pixels compared, %d dark; max relative error %.3g, max relative bias bound %.3g, "
      "max relative standard error %.3g, max |t| %.2f, image-mean z %.2f %.2f %.2f\n",
      what, c.compared, c.zero, c.max_rel_err, c.max_bias_rel, c.max_se_rel, c.max_t, c.mean_z[0], c.mean_z[1],
      c.mean_z[2]);
}

class PlaneLights : public ::testing::TestWithParam<std::string> {};

TEST_P(PlaneLights, PointLight) {
  const std::array<double, 3> I = {5.0, 3.0, 1.0};
  const Vec Lp = {0.3, 1.0, -0.2};
  ScratchDir dir;
  Img img = render_plane(dir, R"({"type": "point", "position": [0.3, 1.0, -0.2], "intensity": [5, 3, 1]})", GetParam());
  Radiance L = [&](double x, double z) {
    double dx = Lp.x - x, dy = Lp.y, dz = Lp.z - z, d2 = dx * dx + dy * dy + dz * dz, d = std::sqrt(d2);
    std::array<double, 3> r;
    for (int c = 0; c < 3; ++c) r[size_t(c)] = kRho[size_t(c)] / kPi * I[size_t(c)] * (dy / d) / d2;
    return r;
  };
  Checked c = compare(
      img, L, [](double, double) { return true; }, [](double, double) { return false; });
  report(("point light, " + GetParam()).c_str(), c);
  EXPECT_GT(c.compared, kSize * kSize / 2);
}

TEST_P(PlaneLights, DirectionalLightOfZeroSize) {
  const std::array<double, 3> E = {2.0, 1.5, 4.0};
  double D[3] = {0.3, -1.0, 0.2}, len = std::sqrt(D[0] * D[0] + D[1] * D[1] + D[2] * D[2]);
  ScratchDir dir;
  Img img = render_plane(
      dir,
      R"({"type": "directional", "direction": [0.3, -1.0, 0.2], "irradiance": [2, 1.5, 4], "angular_diameter": 0})",
      GetParam());
  Radiance L = [&](double, double) {
    std::array<double, 3> r;
    for (int c = 0; c < 3; ++c) r[size_t(c)] = kRho[size_t(c)] / kPi * E[size_t(c)] * (-D[1] / len);
    return r;
  };
  Checked c = compare(
      img, L, [](double, double) { return true; }, [](double, double) { return false; });
  report(("directional light, " + GetParam()).c_str(), c);
  EXPECT_GT(c.compared, kSize * kSize / 2);
  // A constant integrand: pt's every sample (its light sample of the delta light) is the same
  // number, so its pixels agree to float rounding. lt and bdpt add splats of light subpaths, whose
  // count per pixel is random: for them the statistical comparison above is the test.
  if (GetParam() == "pt") {
    EXPECT_LE(c.max_rel_err, kFloatEps);
  }
}

// A sun of angular diameter 20° straight overhead: a uniform disk of radiance E / (π sin²θmax)
// gives irradiance exactly E on a facing surface, so every pixel on the plane has the expectation
// ρE/π. All pixels are identically distributed (and independent), so the spread over the image is
// the per-pixel standard deviation: the image mean within 4 standard errors of ρE/π, and 99% of
// the pixels within 4σ (a normal law leaves 0.006% outside; the per-pixel law of a 16-spp estimate
// is not quite normal, so no bound on the single worst pixel).
TEST_P(PlaneLights, DirectionalLightWithAngularSize) {
  const std::array<double, 3> E = {2.0, 1.5, 4.0};
  ScratchDir dir;
  Img img = render_plane(
      dir, R"({"type": "directional", "direction": [0, -1, 0], "irradiance": [2, 1.5, 4], "angular_diameter": 20})",
      GetParam());
  const char* rgb[3] = {"R", "G", "B"};
  for (int c = 0; c < 3; ++c) {
    const double expected = kRho[size_t(c)] / kPi * E[size_t(c)];
    std::vector<double> v;
    for (const auto& im : img.seeds)
      for (int y = 1; y + 1 < kSize; ++y)
        for (int x = 1; x + 1 < kSize; ++x) {
          bool on_plane = true;
          for (int dy = -1; dy <= 1; ++dy)
            for (int dx = -1; dx <= 1; ++dx)
              on_plane = on_plane && channel(im, "A")[size_t(y + dy) * kSize + x + dx] == 1.f;
          if (on_plane) v.push_back(channel(im, rgb[c])[size_t(y) * kSize + x]);
        }
    ASSERT_GT(v.size(), size_t(kSize * kSize));
    double m = 0, var = 0;
    for (double a : v) m += a / double(v.size());
    for (double a : v) var += (a - m) * (a - m) / double(v.size() - 1);
    double sd = std::sqrt(var), se = sd / std::sqrt(double(v.size()));
    EXPECT_LE(std::abs(m - expected), 4 * se + kFloatEps * expected)
        << "channel " << c << ": image mean " << m << " vs ρE/π = " << expected << ", standard error " << se;
    double worst = 0;
    size_t within4 = 0;
    for (double a : v) {
      worst = std::max(worst, std::abs(a - expected));
      within4 += std::abs(a - expected) <= 4 * sd;
    }
    EXPECT_GE(double(within4) / double(v.size()), 0.99) << "channel " << c;
    std::printf(
        "[sun 20°, %s, channel %d] %zu pixels: mean %.6f vs %.6f (z = %.2f), per-pixel σ %.3g (%.2g relative), worst "
        "%.2f "
        "σ\n",
        GetParam().c_str(), c, v.size(), m, expected, (m - expected) / se, sd, sd / expected, worst / sd);
  }
}

TEST_P(PlaneLights, SpotLightOnAxis) {
  const double I = 4.0, h = 1.2, cone = 40.0, falloff = 10.0;
  ScratchDir dir;
  Img img = render_plane(dir, R"({"type": "spot", "position": [0, 1.2, 0], "direction": [0, -1, 0], "intensity": 4,
                                  "cone_angle": 40, "cone_falloff": 10})",
                         GetParam());
  auto angle = [&](double x, double z) { return std::atan2(std::sqrt(x * x + z * z), h) * 180.0 / kPi; };
  Radiance L = [&](double x, double z) {
    double d2 = x * x + z * z + h * h, d = std::sqrt(d2);
    std::array<double, 3> r;
    for (int c = 0; c < 3; ++c) r[size_t(c)] = kRho[size_t(c)] / kPi * I * (h / d) / d2;
    return r;
  };
  Checked c = compare(
      img, L, [&](double x, double z) { return angle(x, z) < cone - falloff; },
      [&](double x, double z) { return angle(x, z) > cone; });
  report(("spot light, " + GetParam()).c_str(), c);
  EXPECT_GT(c.compared, 100);
  EXPECT_GT(c.zero, 100);
}

INSTANTIATE_TEST_SUITE_P(Unbiased, PlaneLights, ::testing::ValuesIn(converging_integrators()), integrator_param_name);

}  // namespace
}  // namespace nytr::test
