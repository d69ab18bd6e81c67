// Photon maps: the radiance estimate against the closed form of a plane under a point light, the
// stored power against the light's power through the plane's solid angle, caustics through a glass
// sphere against the path tracer, and shooting that does not depend on the thread count.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstring>

#include "core/error.h"
#include "film/film.h"
#include "integrators/photon/photon_map.h"
#include "integrators/pt/path_tracer.h"
#include "integrators/splat.h"
#include "nytr_test.h"
#include "scene/scene.h"

namespace nytr::integrators::photon {
namespace {

using test::ScratchDir;

constexpr double kRho = 0.6, kI = 20.0, kH = 1.0, kA = 2.0;  // albedo, intensity, light height, half side

std::unique_ptr<world::World> plane_scene(const ScratchDir& dir, const std::string& extra_objects = "",
                                          const std::string& lights = "") {
  geometry::write_geometry(dir / "plane.nyg", test::plane_y(-kA, kA, -kA, kA, 0, test::lambert_tree(kRho, kRho, kRho)));
  const std::string I = std::to_string(kI);
  const std::string light = lights.empty() ? R"({"type": "point", "position": [0, )" + std::to_string(kH) +
                                                 R"(, 0], "intensity": [)" + I + ", " + I + ", " + I + "]}"
                                           : lights;
  const std::string text = R"({
    "camera": {"position": [0, 3, -3], "look_at": [0, 0, 0], "fov": 50},
    "film": {"width": 24, "height": 24, "spp": 4},
    "lights": [)" + light + R"(],
    "objects": [{"geometry": "plane.nyg"})" +
                           extra_objects + R"(]
  })";
  return world::build_world(
      scene::parse_scene(scene::parse_json_text(text, dir / "scene.json"), dir / "scene.json", dir.path()));
}

// The plane's BSDF: a Lambert lobe of albedo kRho facing +y.
pbs::BSDF plane_bsdf() {
  pbs::BSDF bsdf(Frame(Vec3(0, 1, 0)), Vec3(0, 1, 0));
  pbs::Lobe lobe;
  lobe.type = pbs::LobeType::lambert;
  lobe.lambert.R = Color(float(kRho));
  bsdf.add(lobe, Color(1.f));
  return bsdf;
}

}  // namespace

// L(P) = ρ/π · I cosθ / d² for the photons that arrive directly (the plane sees nothing else). A
// k-nearest estimate has relative noise 1/√k (Poisson counts) and a bias from the curvature of L over
// the disc, (r²/8)·∇²L/L; both are allowed for, the noise at 4 standard errors.
TEST(PhotonMap, RadianceEstimateMatchesTheClosedForm) {
  ScratchDir dir;
  auto w = plane_scene(dir);
  ShootSettings s;
  s.global_photons = 200000;
  s.caustic_photons = 0;
  std::vector<Photon> g, c;
  ShootStats st;
  shoot(*w, s, 0, &g, &c, &st);
  ASSERT_GE(g.size(), s.global_photons);
  EXPECT_TRUE(c.empty());
  PhotonTree tree(g.data(), g.size());
  const int k = 400;
  const pbs::BSDF bsdf = plane_bsdf();
  for (float x : {0.f, 0.3f, -0.5f, 0.8f}) {
    const Vec3 p(x, 0.f, 0.2f);
    const double d2 = double(x) * x + 0.04 + kH * kH, cos_t = kH / std::sqrt(d2);
    const double truth = kRho / kPi * kI * cos_t / d2;
    std::vector<photons::Neighbour> nb;
    tree.k_nearest(p, k, kInfinity, nb);
    const double r2 = nb.back().dist2;
    // ∇²E/E for E = I h / d³ at the point: (12 h² − 3 d²)... bounded by 12/d² near the axis.
    const double curvature = 12.0 / d2 * r2 / 8.0;
    const double est =
        radiance_estimate(tree, p, Vec3(0, 1, 0), glm::normalize(Vec3(0, 1, -1)), bsdf, k, 10.f, false).r;
    EXPECT_NEAR(est, truth, truth * (4.0 / std::sqrt(double(k)) + curvature)) << "x = " << x;
  }
}

// The estimate is consistent: with k growing as √N, the mean squared relative error over the plane
// against the closed form falls as the photon count N grows (noise ∝ 1/k, bias ∝ r⁴ ∝ k²/N²). For
// Poisson counts it would halve per 4× photons; the photons leave the light by a stratified
// sampler, so at small k their count noise is well under Poisson's and the falls are smaller
// (measured 0.0044, 0.0033, 0.0024, 0.0016 for 5k .. 320k). 196 points away from the edges
// (where the disc is cut off) make each MSE good to about 10 %: every 4× step must lower it, and
// the whole 64× must at least halve it.
TEST(PhotonMap, RadianceEstimateConvergesAsPhotonsGrow) {
  ScratchDir dir;
  auto w = plane_scene(dir);
  const pbs::BSDF bsdf = plane_bsdf();
  std::vector<double> mse;
  for (uint32_t n : {5000u, 20000u, 80000u, 320000u}) {
    ShootSettings s;
    s.global_photons = n;
    s.caustic_photons = 0;
    std::vector<Photon> g, c;
    ShootStats st;
    shoot(*w, s, 0, &g, &c, &st);
    PhotonTree tree(g.data(), g.size());
    const int k = int(std::lround(0.5 * std::sqrt(double(n))));
    double sum = 0, bias_sum = 0;
    int points = 0;
    for (int i = 0; i < 14; ++i)
      for (int j = 0; j < 14; ++j) {
        const float x = -1.3f + 2.6f * float(i) / 13.f, z = -1.3f + 2.6f * float(j) / 13.f;
        const Vec3 p(x, 0.f, z);
        const double d2 = double(x) * x + double(z) * z + kH * kH;
        const double truth = kRho / kPi * kI * (kH / std::sqrt(d2)) / d2;
        const double est =
            radiance_estimate(tree, p, Vec3(0, 1, 0), glm::normalize(Vec3(0, 1, -1)), bsdf, k, 10.f, false).r;
        sum += (est - truth) * (est - truth) / (truth * truth);
        bias_sum += (est - truth) / truth;
        ++points;
      }
    mse.push_back(sum / points);
    std::printf("[photon convergence] %u photons, k = %d: relative MSE %.4g, mean relative error %.4g\n", n, k,
                mse.back(), bias_sum / points);
  }
  for (size_t i = 1; i < mse.size(); ++i) EXPECT_LT(mse[i], mse[i - 1]) << "step " << i;
  EXPECT_LT(mse.back(), mse.front() / 2.0);
}

// The photons stored at their first hit carry the power the light sends into the plane's solid
// angle, Ω = 4 asin(a² / (a² + h²)) for a square of half side a seen from height h over its centre.
TEST(PhotonMap, FirstBouncePowerIsTheLightsPowerThroughThePlane) {
  ScratchDir dir;
  auto w = plane_scene(dir);
  ShootSettings s;
  s.global_photons = 100000;
  s.caustic_photons = 0;
  std::vector<Photon> g, c;
  ShootStats st;
  shoot(*w, s, 0, &g, &c, &st);
  double power = 0;
  size_t first = 0;
  for (const Photon& p : g)
    if (p.bounces() == 1) {
      power += p.power[0];
      ++first;
    }
  const double omega = 4.0 * std::asin(kA * kA / (kA * kA + kH * kH));
  const double truth = kI * omega, frac = omega / (4.0 * kPi);
  // Binomial count of the N emitted paths that hit the plane, each with the same power.
  const double se = truth * std::sqrt((1.0 - frac) / (double(st.emitted_global) * frac));
  EXPECT_NEAR(power, truth, 4.0 * se);
  EXPECT_GT(first, g.size() / 2);
}

TEST(PhotonMap, ShootingIsTheSameForAnyThreadCount) {
  ScratchDir dir;
  auto w = plane_scene(dir);
  ShootSettings s;
  s.global_photons = 20000;
  s.caustic_photons = 100;
  s.paths_per_batch = 512;
  std::vector<Photon> g1, c1, g2, c2;
  ShootStats a, b;
  shoot(*w, s, 1, &g1, &c1, &a);
  shoot(*w, s, 2, &g2, &c2, &b);
  ASSERT_EQ(g1.size(), g2.size());
  EXPECT_EQ(std::memcmp(g1.data(), g2.data(), g1.size() * sizeof(Photon)), 0);
  EXPECT_EQ(a.emitted_global, b.emitted_global);
  // A plane alone has no caustics: the caustic map stays empty after its emission limit.
  EXPECT_TRUE(c1.empty());
  EXPECT_GT(a.emitted_caustic, 0u);
}

// A glass sphere under a small area light focuses it into a caustic on the plane (the path tracer
// finds it through the glass: the light has an area). The photon_map image mean and the path
// tracer's agree within 4 standard errors of their difference, both measured over seeds: a
// photon_map render is noisy twice, by its camera samples and by the photons its seed shot, and a
// single render says little. (Measured, 8 seeds each: photon_map 0.2955 ± 0.0016 at 256 spp, PT
// 0.2954 at 8192 spp; one 16-spp photon_map render spreads over 0.282 .. 0.310, and seed 9 gave
// 0.2797, which once read as a caustic a third too dim against a tolerance that counted only the
// path tracer's noise.) The caustic map's share of the mean, about 0.037, must be resolved: the
// tolerance is asserted to be under a third of it.
TEST(PhotonMap, CausticUnderAGlassSphereMatchesThePathTracer) {
  ScratchDir dir;
  geometry::write_geometry(dir / "ball.nyg",
                           test::uv_sphere(0, 0.45, 0, 0.3, 24, 48,
                                           R"({"nodes": {"g": {"type": "dielectric", "ior": 1.5}}, "output": "g"})"));
  geometry::MeshData lamp =
      test::plane_y(-0.15, 0.15, -0.15, 0.15, 0,
                    R"({"nodes": {"e": {"type": "emission", "color": [1, 1, 1], "strength": 150}}, "output": "e"})");
  geometry::write_geometry(dir / "lamp.nyg", lamp);
  auto w = plane_scene(
      dir,
      R"(, {"geometry": "ball.nyg"}, {"geometry": "lamp.nyg", "transform": [{"rotate": {"axis": [1, 0, 0], "angle": 180}}, {"translate": [0, 1.2, 0]}]})",
      R"({"type": "point", "position": [0, 5, 0], "intensity": [0.001, 0.001, 0.001]})");
  world::World& mw = const_cast<world::World&>(*w);
  const int W = 24, H = 24;
  auto render = [&](const Integrator& integ, uint32_t spp, uint32_t seed) {
    mw.desc.seed = seed;
    mw.desc.film.spp = int(spp);  // the integrators size their samplers by it
    film::Film f(film::FilmLayout{W, H, w->light_group_names, false});
    TileStats st;
    Splats splats;
    TileOutput out{f, splats, st};
    integ.render_tile(*w, Tile{0, 0, W, H, 0, spp}, out);
    double sum = 0;
    for (int y = 0; y < H; ++y)
      for (int x = 0; x < W; ++x) sum += luminance(f.beauty(x, y));
    return sum / (W * H);
  };
  auto mean_se = [](const std::vector<double>& v) {
    double m = 0, var = 0;
    for (double r : v) m += r / double(v.size());
    for (double r : v) var += (r - m) * (r - m) / double(v.size() - 1);
    return std::pair{m, std::sqrt(var / double(v.size()))};
  };
  std::unique_ptr<Integrator> pt_made = configure(w->desc);  // the scene's default: pt
  std::vector<double> ref, got, dark;
  for (uint32_t seed = 1; seed <= 4; ++seed) ref.push_back(render(*pt_made, 1024, seed));
  PhotonMapSettings s;
  s.shoot.global_photons = 20000;
  s.shoot.caustic_photons = 50000;
  s.gather_rays = 4;
  s.k = 100;
  for (uint32_t seed = 11; seed <= 18; ++seed) {
    mw.desc.seed = seed;  // the photons of each render are shot with its seed
    std::vector<Photon> g, c;
    ShootStats st;
    shoot(*w, s.shoot, 0, &g, &c, &st);
    ASSERT_GT(c.size(), 1000u);  // the sphere focuses light onto the plane
    PhotonMapIntegrator pm(*w, g, c, s);
    got.push_back(render(pm, 64, seed));
    if (seed == 11) dark.push_back(render(PhotonMapIntegrator(*w, g, {}, s), 64, seed));
  }
  const auto [m_pt, se_pt] = mean_se(ref);
  const auto [m_pm, se_pm] = mean_se(got);
  const double caustic = got[0] - dark[0], tol = 4.0 * std::hypot(se_pt, se_pm);
  EXPECT_LT(tol, caustic / 3.0) << "the test cannot tell a caustic a third too dim";
  EXPECT_NEAR(m_pm, m_pt, tol) << "pt " << m_pt << " ± " << se_pt << ", photon_map " << m_pm << " ± " << se_pm
                               << ", of which caustics " << caustic;
}

// Precomputed irradiance (Christensen 1999). At a record's own position, with its normal, the record
// is the density estimate itself: ρ/π · E equals radiance_estimate with a Lambert BSDF (float
// summation order aside). Away from the records, the nearest record stands in for the point: against
// the closed form of the plane, the tolerance of RadianceEstimateMatchesTheClosedForm plus the
// first-order change of L over the distance δ to the record used, |∇L| δ with |∇L|/L = 3 ρ_xz / d²
// for L ∝ h / d³ (ρ_xz the distance from the axis); k nearest photons with k = 400 and 200000 photons.
TEST(PhotonMap, PrecomputedIrradianceMatchesTheDensityEstimate) {
  ScratchDir dir;
  auto w = plane_scene(dir);
  ShootSettings s;
  s.global_photons = 200000;
  s.caustic_photons = 0;
  std::vector<Photon> g, c;
  ShootStats st;
  shoot(*w, s, 0, &g, &c, &st);
  PhotonTree tree(g.data(), g.size());
  const int k = 400;
  const float max_radius = 10.f;
  std::vector<Photon> irr = precompute_irradiance(*w, tree, 4, k, max_radius, false, 0);
  // Every 4th photon gets a record: the normal is found again for each one (the plane is the only
  // surface, and every photon on it arrived from above).
  EXPECT_EQ(irr.size(), (g.size() + 3) / 4);
  PhotonTree records(irr.data(), irr.size());
  const pbs::BSDF bsdf = plane_bsdf();
  const Vec3 wo = glm::normalize(Vec3(0, 1, -1));
  for (size_t i = 0; i < irr.size(); i += irr.size() / 16) {
    const Photon& r = irr[i];
    EXPECT_NEAR(r.direction().y, 1.f, 1e-5f);  // the plane's normal, on the lit side
    const double direct = radiance_estimate(tree, r.position(), Vec3(0, 1, 0), wo, bsdf, k, max_radius, false).r;
    EXPECT_NEAR(kRho / kPi * r.power[0], direct, 1e-5 * direct);
  }
  for (float x : {0.f, 0.3f, -0.5f, 0.8f}) {
    const Vec3 p(x, 0.f, 0.2f);
    const double d2 = double(x) * x + 0.04 + kH * kH, cos_t = kH / std::sqrt(d2);
    const double truth = kRho / kPi * kI * cos_t / d2;
    const Photon* rec = find_irradiance(records, p, Vec3(0, 1, 0), max_radius);
    ASSERT_NE(rec, nullptr);
    EXPECT_EQ(find_irradiance(records, p, Vec3(0, -1, 0), max_radius), nullptr);  // the unlit side has none
    const double delta = glm::length(rec->position() - p);
    std::vector<photons::Neighbour> nb;
    tree.k_nearest(rec->position(), k, kInfinity, nb);
    const double curvature = 12.0 / d2 * nb.back().dist2 / 8.0;
    const double slope = 3.0 * std::sqrt(double(x) * x + 0.04) / d2 * delta;
    const double est = kRho / kPi * rec->power[0];
    EXPECT_NEAR(est, truth, truth * (4.0 / std::sqrt(double(k)) + curvature + slope)) << "x = " << x;
    EXPECT_LT(delta, 0.05);  // 50000 records over 16 m²: the nearest is a few centimetres away
  }
}

// Inside a closed Lambert sphere (irrcache_test's PhotonAndPathEstimatorsMatchTheClosedSphere: every
// wall point has the indirect irradiance E = ρ (I / R²) / (1 − ρ) and direct I / R², so the photons
// carry E_total = I / (R² (1 − ρ))) the photons within distance r of a wall point cover a cap of area
// π r² exactly, and each photon has the same power (roulette by the grey albedo). A record sits *on*
// a photon, which is its own nearest neighbour: were the photons a Poisson process, the other k − 1
// would make π r² λ Gamma(k − 1, 1) and the box estimate k / (π r²) would have the mean
// E_total k / (k − 2). The photons are more even than Poisson (the sampler's low-discrepancy
// points stratify the direct photons), which shrinks that bias towards 0: the records' mean lies in
// [E_total, E_total k / (k − 2)] (k = 50: 4.2 %), widened by 4 standard errors of the spread over 6
// maps (their own seeds) and the tessellation's 0.5 % (as in irrcache_test). Measured: 1.026 E_total.
TEST(PhotonMap, PrecomputedIrradianceMatchesTheClosedSphere) {
  ScratchDir dir;
  const double rho = 0.5, I = 4.0, R = 1.0;
  geometry::write_geometry(dir / "sphere.nyg", test::uv_sphere(0, 0, 0, R, 64, 128, test::lambert_tree(rho, rho, rho)));
  const int k = 50;
  std::vector<double> means;
  for (int seed = 0; seed < 6; ++seed) {
    const std::string text = R"({
      "camera": {"position": [0, 0, 0.5], "look_at": [0, 0, -1], "fov": 60},
      "film": {"width": 16, "height": 16, "spp": 1}, "seed": )" +
                             std::to_string(20 + seed) + R"(,
      "lights": [{"type": "point", "position": [0, 0, 0], "intensity": [4, 4, 4]}],
      "objects": [{"geometry": "sphere.nyg"}]
    })";
    auto w = world::build_world(
        scene::parse_scene(scene::parse_json_text(text, dir / "scene.json"), dir / "scene.json", dir.path()));
    ShootSettings s;
    s.global_photons = 60000;
    s.caustic_photons = 0;
    std::vector<Photon> g, c;
    ShootStats st;
    shoot(*w, s, 0, &g, &c, &st);
    PhotonTree tree(g.data(), g.size());
    std::vector<Photon> irr = precompute_irradiance(*w, tree, 8, k, 0.5f, false, 0);
    ASSERT_EQ(irr.size(), (g.size() + 7) / 8);
    double sum = 0;
    for (const Photon& r : irr) {
      EXPECT_LT(glm::dot(r.direction(), r.position()), 0.f);  // the normal faces the centre
      sum += r.power[0];
    }
    means.push_back(sum / double(irr.size()));
  }
  double m = 0, var = 0;
  for (double v : means) m += v / double(means.size());
  for (double v : means) var += (v - m) * (v - m) / double(means.size() - 1);
  const double se = std::sqrt(var / double(means.size()));
  const double E_total = I / (R * R) / (1.0 - rho), poisson = E_total * k / (k - 2.0);
  const double tol = 4.0 * se + 0.005 * E_total;
  std::printf("closed sphere: records %.4f, closed form %.4f, Poisson bias %.4f, se %.4f\n", m, E_total, poisson, se);
  EXPECT_GT(m, E_total - tol) << "se " << se;
  EXPECT_LT(m, poisson + tol) << "se " << se;
  EXPECT_LT(se, 0.005 * E_total);  // the window is the bias's, not the noise's
}

// The records are a pure function of the photons: the same bytes for 1 and 2 threads, and so is a
// render that uses them.
TEST(PhotonMap, PrecomputedIrradianceIsTheSameForAnyThreadCount) {
  ScratchDir dir;
  auto w = plane_scene(dir);
  ShootSettings s;
  s.global_photons = 20000;
  s.caustic_photons = 0;
  std::vector<Photon> g, c;
  ShootStats st;
  shoot(*w, s, 1, &g, &c, &st);
  PhotonTree tree(g.data(), g.size());
  std::vector<Photon> a = precompute_irradiance(*w, tree, 4, 50, 0.3f, true, 1);
  std::vector<Photon> b = precompute_irradiance(*w, tree, 4, 50, 0.3f, true, 2);
  ASSERT_EQ(a.size(), b.size());
  ASSERT_GT(a.size(), 4000u);
  EXPECT_EQ(std::memcmp(a.data(), b.data(), a.size() * sizeof(Photon)), 0);
  auto image = [&](int threads) {
    PhotonMapSettings ps;
    ps.precomputed_irradiance = true;
    ps.gather_rays = 2;
    ps.threads = threads;
    PhotonMapIntegrator pm(*w, g, c, ps);
    film::Film f(film::FilmLayout{24, 24, w->light_group_names, false});
    TileStats ts;
    Splats splats;
    TileOutput out{f, splats, ts};
    pm.render_tile(*w, Tile{0, 0, 24, 24, 0, 2}, out);
    std::vector<float> px;
    for (int y = 0; y < 24; ++y)
      for (int x = 0; x < 24; ++x) {
        const Color v = f.beauty(x, y);
        px.insert(px.end(), {v.r, v.g, v.b});
      }
    return px;
  };
  const std::vector<float> i1 = image(1), i2 = image(2);
  EXPECT_EQ(std::memcmp(i1.data(), i2.data(), i1.size() * sizeof(float)), 0);
}

// A render with precomputed irradiance has the image mean of one without (same photons, same camera
// samples, so the two differ only in how a gather hit is answered). A floor beside a red wall under a
// point light: the floor's indirect light is the wall's. What may differ: a record sits on a photon,
// which biases its estimate up by at most k / (k − 2) against k / (k − 1) at a gather hit (Poisson
// photons; the closed-sphere test above), 1/(k − 2) of the indirect light; the nearest record's
// offset from the hit, whose first-order change averages out over the hits; and the noise of the
// difference, 4 standard errors of the per-pixel differences (taken as independent).
TEST(PhotonMap, PrecomputedIrradianceKeepsTheImageMean) {
  ScratchDir dir;
  geometry::write_geometry(dir / "wall.nyg", test::plane_y(0, 2, -2, 2, 0, test::lambert_tree(0.8, 0.15, 0.1)));
  auto w = plane_scene(
      dir,
      R"(, {"geometry": "wall.nyg", "transform": [{"rotate": {"axis": [0, 0, 1], "angle": 90}}, {"translate": [1, 0, 0]}]})");
  ShootSettings shoot;
  shoot.global_photons = 100000;
  shoot.caustic_photons = 0;
  std::vector<Photon> g, c;
  ShootStats st;
  nytr::integrators::photon::shoot(*w, shoot, 0, &g, &c, &st);
  w->desc.film.spp = 16;  // the integrator sizes its sampler by it: the 16 samples rendered below
  const int W = 24, H = 24;
  auto render = [&](const PhotonMapIntegrator& pm) {
    film::Film f(film::FilmLayout{W, H, w->light_group_names, false});
    TileStats ts;
    Splats splats;
    TileOutput out{f, splats, ts};
    pm.render_tile(*w, Tile{0, 0, W, H, 0, 16}, out);
    std::vector<double> px;
    for (int y = 0; y < H; ++y)
      for (int x = 0; x < W; ++x) px.push_back(luminance(f.beauty(x, y)));
    return px;
  };
  PhotonMapSettings s;
  s.gather_rays = 8;
  s.k = 100;
  const std::vector<double> off = render(PhotonMapIntegrator(*w, g, c, s));
  const std::vector<double> dark = render(PhotonMapIntegrator(*w, {}, c, s));
  s.precomputed_irradiance = true;
  const std::vector<double> on = render(PhotonMapIntegrator(*w, g, c, s));
  double m_off = 0, m_on = 0, m_dark = 0, m_d = 0, v_d = 0;
  const double n = double(off.size());
  for (size_t i = 0; i < off.size(); ++i) {
    m_off += off[i] / n;
    m_on += on[i] / n;
    m_dark += dark[i] / n;
    m_d += (on[i] - off[i]) / n;
  }
  for (size_t i = 0; i < off.size(); ++i) v_d += sqr(on[i] - off[i] - m_d) / (n - 1);
  const double indirect = m_off - m_dark, se = std::sqrt(v_d / n);
  std::printf("image mean: off %.5f, on %.5f, indirect %.5f, se of the difference %.5f\n", m_off, m_on, indirect, se);
  ASSERT_GT(indirect, 0.05 * m_off);  // the gather carries a share of the image (measured: 9.5 %)
  EXPECT_NEAR(m_on, m_off, indirect / (s.k - 2.0) + 4.0 * se);
  EXPECT_LT(se, 0.01 * indirect);
}

TEST(PhotonMap, SettingsAreCheckedWithTheirJsonPath) {
  PhotonMapSettings s =
      parse_photon_map_settings({{"photons", "p.nyp"}, {"gather_rays", 4}, {"k", 50}}, "s.json", "/integrator");
  EXPECT_EQ(s.file, "p.nyp");
  EXPECT_EQ(s.gather_rays, 4);
  EXPECT_EQ(s.k, 50);
  try {
    parse_photon_map_settings({{"gather_rays", 0}}, "s.json", "/integrator");
    ADD_FAILURE();
  } catch (const nytr::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("/integrator/gather_rays"), std::string::npos) << e.what();
  }
  EXPECT_THROW(parse_photon_map_settings({{"density_filter", "gauss"}}, "s.json", "/integrator"), nytr::InputError);
  PhotonMapSettings pi =
      parse_photon_map_settings({{"precomputed_irradiance", true}, {"irradiance_stride", 8}}, "s.json", "/integrator");
  EXPECT_TRUE(pi.precomputed_irradiance);
  EXPECT_EQ(pi.irradiance_stride, 8);
  EXPECT_FALSE(parse_photon_map_settings({{"k", 5}}, "s.json", "/integrator").precomputed_irradiance);
  EXPECT_THROW(parse_photon_map_settings({{"irradiance_stride", 0}}, "s.json", "/integrator"), nytr::InputError);
}

}  // namespace nytr::integrators::photon
