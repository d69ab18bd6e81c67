// Irradiance cache: records against Monte-Carlo, gradients against finite differences, the octree
// against a linear scan, deterministic baking, and the renderer converging as the cache is refined.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <random>

#include "core/error.h"
#include "film/film.h"
#include "integrators/irrcache/irradiance_cache.h"
#include "integrators/photon/photon_map.h"
#include "integrators/pt/path_tracer.h"
#include "integrators/splat.h"
#include "nytr_test.h"
#include "sampling/warps.h"
#include "scene/scene.h"

namespace nytr::integrators::irrcache {
namespace {

using test::ScratchDir;

// A white floor (y = 0, [-2, 2]²) beside a red wall (x = 1, facing -x) under a point light: the
// floor's indirect irradiance comes mostly from the wall and changes quickly towards it.
std::unique_ptr<world::World> wall_scene(
    const ScratchDir& dir, int size = 32,
    const std::string& light = R"({"type": "point", "position": [0, 1.5, 0], "intensity": [12, 12, 12]})") {
  geometry::write_geometry(dir / "floor.nyg", test::plane_y(-2, 2, -2, 2, 0, test::lambert_tree(0.7, 0.7, 0.7)));
  geometry::write_geometry(dir / "wall.nyg", test::plane_y(0, 2, -2, 2, 0, test::lambert_tree(0.8, 0.15, 0.1)));
  const std::string text = R"({
    "camera": {"position": [-1.5, 2.5, 0], "look_at": [0.5, 0, 0], "fov": 60},
    "film": {"width": )" + std::to_string(size) +
                           R"(, "height": )" + std::to_string(size) + R"(, "spp": 4},
    "lights": [)" + light + R"(],
    "objects": [{"geometry": "floor.nyg"},
                {"geometry": "wall.nyg",
                 "transform": [{"rotate": {"axis": [0, 0, 1], "angle": 90}}, {"translate": [1, 0, 0]}]}]
  })";
  scene::SceneDesc desc =
      scene::parse_scene(scene::parse_json_text(text, dir / "scene.json"), dir / "scene.json", dir.path());
  return world::build_world(std::move(desc));
}

CacheSettings fine_settings() {
  CacheSettings s;
  s.theta_samples = 24;
  s.estimator_samples = 2;
  s.min_spacing_px = 0.f;
  s.max_spacing_px = 1e6f;
  return s;
}

}  // namespace

TEST(IrradianceCache, RecordIrradianceAgreesWithMonteCarlo) {
  ScratchDir dir;
  auto w = wall_scene(dir);
  PathTraceEstimator est(1);
  const Vec3 p(0.4f, 0.f, 0.3f), n(0.f, 1.f, 0.f);
  uint64_t rays = 0;
  CacheSettings s = fine_settings();
  // Independent estimates (different record numbers): their spread is the estimator's noise.
  std::vector<Record> recs;
  for (uint32_t i = 0; i < 6; ++i) recs.push_back(compute_record(*w, est, p, n, 0.01f, 1000 + i, s, rays));
  // Plain Monte Carlo: cosine-weighted directions, E = π mean(L).
  std::mt19937 rng(17);
  std::uniform_real_distribution<float> u(0.f, 1.f);
  const int kN = 20000;
  double sum = 0, sum2 = 0;
  Frame f(n);
  for (int i = 0; i < kN; ++i) {
    Vec3 d = f.to_world(sampling::square_to_cosine_hemisphere(Vec2(u(rng), u(rng))));
    float dist;
    double v = kPi * luminance(est.incident(*w, w->spawn(p, n, d), uint32_t(5000000 + i), &dist, rays));
    sum += v;
    sum2 += v * v;
  }
  const double mc = sum / kN, mc_se = std::sqrt((sum2 / kN - mc * mc) / kN);
  double rm = 0, rm2 = 0;
  for (const Record& r : recs) {
    rm += luminance(r.irradiance());
    rm2 += sqr(luminance(r.irradiance()));
  }
  rm /= recs.size();
  const double rec_se = std::sqrt(std::max(0.0, rm2 / recs.size() - rm * rm) / (recs.size() - 1));
  ASSERT_GT(mc, 0.05);  // the wall lights the floor
  EXPECT_NEAR(rm, mc, 4.0 * std::sqrt(mc_se * mc_se + rec_se * rec_se)) << "mc se " << mc_se << " rec se " << rec_se;
}

// Inside a closed Lambert sphere (albedo ρ, radius R) lit by a point light of intensity I at its
// centre, every wall point gets E_d = I / R² and sees every other point with the same form factor,
// so the radiosity B is uniform, B = ρ (E_d + B), and the indirect irradiance is exactly
// E = ρ E_d / (1 − ρ). Both terminal estimators must give it:
// * path: unbiased (Russian roulette, no depth cut that matters: ρ^1024);
// * photons (box filter, k nearest): on a sphere the wall points within 3D distance r of a wall
//   point cover a cap of area exactly π r² (Archimedes), every photon carries the same flux (roulette
//   by the grey albedo), so the photons within r are Poisson with mean λ π r² and the k-nearest
//   estimate k / (π r_k²) has mean λ k / (k − 1) (π r_k² λ is Gamma(k, 1)): the expected record is
//   E k / (k − 1).
// Each estimator makes 6 independent records (photons: 6 maps of their own seeds); the tolerance is
// 4 standard errors of their mean plus the tessellation's share (rings = 64: the facets lie within
// R (1 − cos(π/64)) of the sphere, 0.12 % in distance, twice that in irradiance: 0.5 % allowed).
TEST(IrradianceCache, PhotonAndPathEstimatorsMatchTheClosedSphere) {
  ScratchDir dir;
  const double rho = 0.5, I = 4.0, R = 1.0;
  geometry::write_geometry(dir / "sphere.nyg", test::uv_sphere(0, 0, 0, R, 64, 128, test::lambert_tree(rho, rho, rho)));
  auto world_with_seed = [&](int seed) {
    const std::string text = R"({
      "camera": {"position": [0, 0, 0.5], "look_at": [0, 0, -1], "fov": 60},
      "film": {"width": 16, "height": 16, "spp": 1}, "seed": )" +
                             std::to_string(seed) + R"(,
      "lights": [{"type": "point", "position": [0, 0, 0], "intensity": [4, 4, 4]}],
      "objects": [{"geometry": "sphere.nyg"}]
    })";
    return world::build_world(
        scene::parse_scene(scene::parse_json_text(text, dir / "scene.json"), dir / "scene.json", dir.path()));
  };
  const double expect_E = rho * (I / (R * R)) / (1.0 - rho);
  auto wall_point = [](const world::World& w, Vec3* p, Vec3* n) {
    intersect::Ray ray;
    ray.o = Vec3(0.f);
    ray.d = glm::normalize(Vec3(0.3f, -0.5f, 0.8f));
    intersect::Hit hit;
    ASSERT_TRUE(w.intersector->intersect(ray, hit));
    world::SurfaceInteraction si = w.interaction(ray, hit);
    *p = si.P;
    *n = glm::dot(si.N, ray.d) < 0.f ? si.N : -si.N;  // towards the centre
  };
  auto mean_se = [](const std::vector<double>& v, double* se) {
    double m = 0, m2 = 0;
    for (double x : v) m += x;
    m /= double(v.size());
    for (double x : v) m2 += (x - m) * (x - m);
    *se = std::sqrt(m2 / double(v.size() - 1) / double(v.size()));
    return m;
  };
  CacheSettings s;
  s.theta_samples = 8;
  s.min_spacing_px = 0.f;
  s.max_spacing_px = 1e6f;
  uint64_t rays = 0;
  std::vector<double> path_E, photon_E;
  auto w0 = world_with_seed(1);
  Vec3 p, n;
  wall_point(*w0, &p, &n);
  PathTraceEstimator path(4);  // 4 paths per gather ray: the paths' roulette is the noisy part
  for (uint32_t i = 0; i < 6; ++i)
    path_E.push_back(luminance(compute_record(*w0, path, p, n, 0.01f, 100 + i, s, rays).irradiance()));
  CacheSettings ps = s;
  ps.estimator = "photons";
  ps.global_photons = 60000;
  ps.k = 100;
  ps.max_radius = 0.4f;
  ps.cone = false;
  for (int seed = 0; seed < 6; ++seed) {
    auto w = world_with_seed(10 + seed);
    auto est = make_estimator(*w, ps, 0);
    ASSERT_EQ(est->name(), "photons");
    photon_E.push_back(luminance(compute_record(*w, *est, p, n, 0.01f, 7, ps, rays).irradiance()));
  }
  double path_se, photon_se;
  const double path_m = mean_se(path_E, &path_se), photon_m = mean_se(photon_E, &photon_se);
  const double k = ps.k;
  std::printf("closed %.4f path %.4f (se %.4f) photons %.4f (se %.4f)\n", expect_E, path_m, path_se, photon_m,
              photon_se);
  EXPECT_NEAR(path_m, expect_E, 4.0 * path_se + 0.005 * expect_E) << "se " << path_se;
  EXPECT_NEAR(photon_m, expect_E * k / (k - 1.0), 4.0 * photon_se + 0.005 * expect_E) << "se " << photon_se;
  // The two agree with each other within their joint noise (the k/(k − 1) bias removed).
  EXPECT_NEAR(photon_m * (k - 1.0) / k, path_m, 4.0 * std::hypot(path_se, photon_se) + 0.005 * expect_E);
  // And the noise is small enough for the test to mean something (1 % of E or better).
  EXPECT_LT(path_se, 0.01 * expect_E);
  EXPECT_LT(photon_se, 0.01 * expect_E);
}

// A photon map shot in another scene is refused (InputError: exit 3 in the tools), and so is a
// file that is not one.
TEST(IrradianceCache, PhotonFileOfAnotherSceneIsRefused) {
  ScratchDir dir;
  auto w = wall_scene(dir, 16);
  auto other = wall_scene(dir, 16, R"({"type": "point", "position": [0, 1.2, 0], "intensity": [12, 12, 12]})");
  std::vector<photons::Photon> global, caustic;
  photon::ShootSettings shoot;
  shoot.global_photons = 2000;
  shoot.caustic_photons = 0;
  photon::ShootStats st;
  photon::shoot(*other, shoot, 1, &global, &caustic, &st);
  photons::PhotonMapInfo info;
  info.scene_key = scene_key(*other);
  info.emitted_global = st.emitted_global;
  photons::write_photon_map(dir / "other.nyp", global, caustic, info);
  CacheSettings s;
  s.estimator = "photons";
  s.photons = dir / "other.nyp";
  EXPECT_THROW(make_estimator(*w, s), nytr::InputError);
  EXPECT_EQ(make_estimator(*other, s)->name(), "photons");  // its own scene reads it
  test::write_text(dir / "junk.nyp", "not a photon map");
  s.photons = dir / "junk.nyp";
  EXPECT_THROW(make_estimator(*w, s), nytr::InputError);
  // Settings: a photon file chooses the estimator; naming another one with it is an error.
  EXPECT_EQ(parse_cache_settings({{"photons", "p.nyp"}}, "s.json", "/i").estimator, "photons");
  EXPECT_THROW(parse_cache_settings({{"photons", "p.nyp"}, {"estimator", "path"}}, "s.json", "/i"), nytr::InputError);
  EXPECT_THROW(parse_cache_settings({{"density_filter", "gauss"}}, "s.json", "/i"), nytr::InputError);
}

TEST(IrradianceCache, TranslationalGradientPredictsNeighbours) {
  ScratchDir dir;
  auto w = wall_scene(dir);
  PathTraceEstimator est(2);
  CacheSettings s = fine_settings();
  const Vec3 n(0.f, 1.f, 0.f), p(0.3f, 0.f, 0.2f);
  uint64_t rays = 0;
  // The same record number everywhere: common random numbers, so differences are not noise.
  const Record r0 = compute_record(*w, est, p, n, 0.01f, 7, s, rays);
  int better = 0, total = 0;
  for (Vec3 delta : {Vec3(0.08f, 0, 0), Vec3(-0.08f, 0, 0), Vec3(0, 0, 0.08f), Vec3(0.05f, 0, -0.05f)}) {
    const Record r1 = compute_record(*w, est, p + delta, n, 0.01f, 7, s, rays);
    const float truth = luminance(r1.irradiance());
    const float alone = std::abs(luminance(r0.irradiance()) - truth);
    const float pred = std::abs(luminance(extrapolate(r0, p + delta, n)) - truth);
    EXPECT_LT(pred, alone) << "delta " << delta.x << "," << delta.z;
    better += pred < 0.5f * alone;
    ++total;
  }
  EXPECT_GE(better, total - 1);  // most predictions remove at least half of the change
  // The finite difference towards the wall, against the gradient's x component.
  const float h = 0.04f;
  const Record a = compute_record(*w, est, p + Vec3(h, 0, 0), n, 0.01f, 7, s, rays);
  const Record b = compute_record(*w, est, p - Vec3(h, 0, 0), n, 0.01f, 7, s, rays);
  const float fd = (luminance(a.irradiance()) - luminance(b.irradiance())) / (2.f * h);
  const float g = 0.2126f * r0.trans[0][0] + 0.7152f * r0.trans[1][0] + 0.0722f * r0.trans[2][0];
  EXPECT_GT(fd, 0.f);  // brighter towards the wall
  EXPECT_NEAR(g, fd, 0.3f * std::abs(fd));
}

TEST(IrradianceCache, RotationalGradientPredictsTiltedNormals) {
  ScratchDir dir;
  auto w = wall_scene(dir);
  PathTraceEstimator est(2);
  CacheSettings s = fine_settings();
  const Vec3 p(0.3f, 0.f, 0.2f), n(0.f, 1.f, 0.f);
  uint64_t rays = 0;
  const Record r0 = compute_record(*w, est, p, n, 0.01f, 11, s, rays);
  for (float deg : {8.f, -8.f}) {
    const float a = glm::radians(deg);
    const Vec3 n1(std::sin(a), std::cos(a), 0.f);  // tilted towards (+) or away from (-) the wall
    const Record r1 = compute_record(*w, est, p, n1, 0.01f, 11, s, rays);
    const float truth = luminance(r1.irradiance());
    const float alone = std::abs(luminance(r0.irradiance()) - truth);
    const float pred = std::abs(luminance(extrapolate(r0, p, n1)) - truth);
    EXPECT_LT(pred, 0.5f * alone) << deg;
  }
}

// The grid against a linear scan: built for accuracies 2 and 0.5, queried at accuracies below and
// above the grid's (a linear scan then) and at points beyond the records' bounds (clamped cells).
TEST(IrradianceCache, GridLookupEqualsLinearScan) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> u(-1.f, 1.f);
  std::vector<Record> recs;
  for (int i = 0; i < 400; ++i) {
    Record r{};
    Vec3 n = glm::normalize(Vec3(0.3f * u(rng), 1.f, 0.3f * u(rng)));
    for (int k = 0; k < 3; ++k) {
      r.p[k] = 5.f * u(rng);
      r.n[k] = n[k];
      r.E[k] = 1.f + 0.5f * u(rng);
      r.trans[0][k] = 0.1f * u(rng);
    }
    r.radius = i % 50 == 0 ? 4.f : 0.05f + 0.5f * (u(rng) + 1.f);  // a few large ones span many cells
    recs.push_back(r);
  }
  for (float built : {2.f, 0.5f}) {
    IrradianceCache cache(recs, built);
    int found_count = 0;
    for (int q = 0; q < 600; ++q) {
      const float span = q % 3 == 0 ? 8.f : 5.f;  // a third of the points lie beyond the records' bounds
      Vec3 p(span * u(rng), span * u(rng), span * u(rng)), n = glm::normalize(Vec3(0.2f * u(rng), 1.f, 0.f));
      for (float a : {0.2f, 0.5f, 1.f}) {
        Color sum(0.f);
        float wsum = 0.f;
        for (const Record& r : recs) {
          float wgt = ward_weight(r, p, n);
          if (wgt > 1.f / a) {
            sum += wgt * extrapolate(r, p, n);
            wsum += wgt;
          }
        }
        Color E(0.f);
        float got_w = 0.f;
        bool found = cache.interpolate(p, n, a, true, &E, &got_w);
        found_count += found;
        EXPECT_EQ(found, wsum > 0.f) << "built for " << built << ", a " << a;
        EXPECT_NEAR(got_w, wsum, 1e-3f * wsum);
        if (found) {
          EXPECT_NEAR(E.r, sum.r / wsum, 1e-4f);
        }
      }
    }
    EXPECT_GT(found_count, 200);
  }
}

// Neighbour clamping through the grid equals the pairwise rule applied in index order.
TEST(IrradianceCache, NeighbourClampingEqualsPairwiseRule) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<float> u(0.f, 1.f);
  std::vector<Record> recs;
  for (int i = 0; i < 300; ++i) {
    Record r{};
    r.p[0] = 4.f * u(rng);
    r.p[2] = 4.f * u(rng);
    r.n[1] = 1.f;
    r.radius = 0.02f + (i % 7 == 0 ? 2.f : 0.3f) * u(rng);
    recs.push_back(r);
  }
  for (float a : {0.25f, 1.f}) {
    std::vector<Record> want = recs;
    for (size_t i = 0; i < want.size(); ++i) {
      float R = want[i].radius;
      for (size_t j = 0; j < want.size(); ++j) {
        if (j == i) continue;
        const float d = glm::length(want[j].position() - want[i].position());
        if (d <= a * (want[i].radius + want[j].radius)) R = std::min(R, want[j].radius + d);
      }
      want[i].radius = R;
    }
    IrradianceCache cache(recs, 0.5f);  // a = 1 is beyond the grid's accuracy: the pairwise path
    cache.clamp_neighbours(a);
    int clamped = 0;
    for (size_t i = 0; i < want.size(); ++i) {
      EXPECT_EQ(cache.records()[i].radius, want[i].radius) << i;
      clamped += want[i].radius < recs[i].radius;
    }
    EXPECT_GT(clamped, 10);
  }
}

TEST(IrradianceCache, WardWeightProperties) {
  Record r{};
  r.n[1] = 1.f;
  r.radius = 1.f;
  r.E[0] = r.E[1] = r.E[2] = 1.f;
  EXPECT_TRUE(std::isinf(ward_weight(r, Vec3(0.f), Vec3(0, 1, 0))));
  EXPECT_NEAR(ward_weight(r, Vec3(0.5f, 0, 0), Vec3(0, 1, 0)), 2.f, 1e-5f);
  EXPECT_EQ(ward_weight(r, Vec3(0.f), Vec3(0, -1, 0)), 0.f);         // facing away
  EXPECT_EQ(ward_weight(r, Vec3(0, -0.5f, 0), Vec3(0, 1, 0)), 0.f);  // the record is in front
  EXPECT_GT(ward_weight(r, Vec3(0.1f, 0, 0), Vec3(0, 1, 0)), ward_weight(r, Vec3(0.2f, 0, 0), Vec3(0, 1, 0)));
  // Neighbour clamping: a large record beside a small one is limited to R_small + distance.
  Record big = r, small = r;
  big.radius = 10.f;
  small.radius = 0.1f;
  small.p[0] = 0.5f;
  IrradianceCache c({big, small});
  c.clamp_neighbours(0.5f);
  EXPECT_NEAR(c.records()[0].radius, 0.6f, 1e-5f);
  EXPECT_NEAR(c.records()[1].radius, 0.1f, 1e-6f);
}

TEST(IrradianceCache, BakingIsTheSameForAnyThreadCount) {
  ScratchDir dir;
  auto w = wall_scene(dir, 24);
  CacheSettings s;
  s.theta_samples = 6;
  s.coarse_step_px = 8;
  s.fine_step_px = 2;
  BakeStats a, b;
  std::vector<Record> one = bake(*w, s, 1, &a), two = bake(*w, s, 2, &b);
  ASSERT_GT(one.size(), 4u);
  ASSERT_EQ(one.size(), two.size());
  EXPECT_EQ(std::memcmp(one.data(), two.data(), one.size() * sizeof(Record)), 0);
  EXPECT_EQ(a.passes, 3);
  EXPECT_GT(a.rays, 0u);
  // Every camera-visible floor point the last pass looked at is covered.
  IrradianceCache cache(one);
  int covered = 0, looked = 0;
  for (int y = 1; y < 24; y += 2)
    for (int x = 1; x < 24; x += 2) {
      intersect::Ray ray = w->camera.generate(Vec2(x + 0.5f, y + 0.5f));
      intersect::Hit hit;
      if (!w->intersector->intersect(ray, hit)) continue;
      world::SurfaceInteraction si = w->interaction(ray, hit);
      Vec3 n = glm::dot(si.N, ray.d) < 0.f ? si.N : -si.N;
      Color E;
      ++looked;
      covered += cache.interpolate(si.P, n, s.accuracy, false, &E);
    }
  EXPECT_EQ(covered, looked);
}

TEST(IrradianceCache, SceneKeyIgnoresTheViewButNotTheScene) {
  ScratchDir dir;
  auto w = wall_scene(dir, 16);
  auto v = wall_scene(dir, 32);  // another film size
  EXPECT_EQ(scene_key(*w), scene_key(*v));
  EXPECT_EQ(scene_key(*w).size(), 16u);
  nlohmann::json doc = w->desc.document;
  doc["lights"][0]["intensity"] = {1, 1, 1};
  scene::SceneDesc d2 = scene::parse_scene(doc, dir / "scene.json", dir.path());
  auto w2 = world::build_world(std::move(d2));
  EXPECT_NE(scene_key(*w), scene_key(*w2));
  // A scene material counts by the nodes its light depends on: an effect node beside them (path C
  // re-tunes it) leaves the key, a changed light-integration node does not.
  auto with_material = [&](const nlohmann::json& m) {
    nlohmann::json d = w->desc.document;
    d["materials"]["floor"] = m;
    d["objects"][0]["material"] = "floor";
    return scene_key(*world::build_world(scene::parse_scene(d, dir / "scene.json", dir.path())));
  };
  const nlohmann::json lambert = {{"nodes", {{"d", {{"type", "lambert"}, {"color", 0.5}}}}}, {"output", "d"}};
  nlohmann::json with_effect = lambert;
  with_effect["nodes"]["t"] = {{"type", "toon_ramp"}, {"input", "d"}, {"bands", 3}};
  nlohmann::json retuned = with_effect;
  retuned["nodes"]["t"]["bands"] = 5;
  nlohmann::json darker = lambert;
  darker["nodes"]["d"]["color"] = 0.4;
  const std::string k = with_material(lambert);
  EXPECT_NE(k, scene_key(*w));
  EXPECT_EQ(with_material(with_effect), k);
  EXPECT_EQ(with_material(retuned), k);
  EXPECT_NE(with_material(darker), k);
}

TEST(IrradianceCache, SettingsAreCheckedWithTheirJsonPath) {
  EXPECT_EQ(parse_cache_settings(nullptr, "s.json", "/integrator/indirect").accuracy, CacheSettings().accuracy);
  CacheSettings s = parse_cache_settings({{"type", "irradiance_cache"}, {"accuracy", 0.1}, {"theta_samples", 8}},
                                         "s.json", "/integrator/indirect");
  EXPECT_FLOAT_EQ(s.accuracy, 0.1f);
  EXPECT_EQ(s.theta_samples, 8);
  try {
    parse_cache_settings({{"accuracy", -1}}, "s.json", "/integrator/indirect");
    ADD_FAILURE();
  } catch (const nytr::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("/integrator/indirect/accuracy"), std::string::npos) << e.what();
  }
  EXPECT_THROW(parse_cache_settings({{"estimator", "magic"}}, "s.json", "/i"), nytr::InputError);
  EXPECT_THROW(parse_cache_settings({{"type", "path"}}, "s.json", "/i"), nytr::InputError);
}

// The image converges to the path tracer's as the cache is refined (smaller a, more rays per
// record). Both render with the same seeds, so the camera rays (pixel positions) and the point
// light's direct term are the same: the per-pixel difference d = irrcache − pt is the cache's error
// plus the path tracer's indirect noise. The noise is measured from two seeds (the spread of d) and
// subtracted: the bias² = mean(d̄²) − mean(s²) must fall, by more than its standard error.
TEST(IrradianceCache, RenderConvergesAsTheCacheIsRefined) {
  ScratchDir dir;
  // A directional light: no 1/r² hot spot on the wall, so the path tracer's noise is well behaved.
  auto w = wall_scene(dir, 24, R"({"type": "directional", "direction": [0.6, -0.8, 0], "irradiance": [3, 3, 3]})");
  const int W = 24, H = 24;
  constexpr uint32_t kSpp = 256;
  auto render = [&](const Integrator& integ, uint32_t seed) {
    world::World& mw = const_cast<world::World&>(*w);
    mw.desc.seed = seed;
    mw.desc.film.spp = int(kSpp);  // the sampler draws its sample sets for the tile's sample range
    film::Film f(film::FilmLayout{W, H, w->light_group_names, false});
    TileStats st;
    Splats splats;
    TileOutput out{f, splats, st};
    integ.render_tile(*w, Tile{0, 0, W, H, 0, kSpp}, out);
    std::vector<double> px(size_t(W) * H);
    for (int y = 0; y < H; ++y)
      for (int x = 0; x < W; ++x) px[size_t(y) * W + x] = luminance(f.beauty(x, y));
    return px;
  };
  std::unique_ptr<Integrator> pt_made = configure(w->desc);  // the scene's default: pt
  const Integrator& pt = *pt_made;
  const auto pt1 = render(pt, 1), pt2 = render(pt, 2);
  std::vector<double> bias2, bias2_se;
  for (auto [a, m] : {std::pair{2.f, 2}, std::pair{0.5f, 6}, std::pair{0.1f, 24}}) {
    CacheSettings s;
    s.accuracy = a;
    s.theta_samples = m;
    s.coarse_step_px = 8;
    s.fine_step_px = 1;
    s.min_spacing_px = 0.f;
    const_cast<world::World&>(*w).desc.seed = 0;
    IrradianceCacheIntegrator ic(*w, IrradianceCache(bake(*w, s, 0, nullptr)), s);
    const auto ic1 = render(ic, 1), ic2 = render(ic, 2);
    std::vector<double> terms;
    for (size_t i = 0; i < ic1.size(); ++i) {
      const double d1 = ic1[i] - pt1[i], d2 = ic2[i] - pt2[i];
      const double mean = 0.5 * (d1 + d2), half = 0.5 * (d1 - d2);
      terms.push_back(mean * mean - half * half);  // unbiased for the squared bias of the pixel
    }
    double sum = 0, sum2 = 0;
    for (double t : terms) {
      sum += t;
      sum2 += t * t;
    }
    const double n = double(terms.size()), mean = sum / n;
    bias2.push_back(mean);
    bias2_se.push_back(std::sqrt(std::max(0.0, sum2 / n - mean * mean) / (n - 1)));
  }
  auto report = [&] {
    std::string r;
    for (size_t i = 0; i < bias2.size(); ++i)
      r += std::to_string(bias2[i]) + " ± " + std::to_string(bias2_se[i]) + "; ";
    return r;
  };
  // The error falls from the coarsest cache to the next, and from there to the finest...
  EXPECT_GT(bias2[0] - bias2[1], 3.0 * std::hypot(bias2_se[0], bias2_se[1])) << report();
  EXPECT_GT(bias2[1] - bias2[2], -3.0 * std::hypot(bias2_se[1], bias2_se[2])) << report();
  // ... where it is the path tracer's image within its noise.
  EXPECT_LT(std::abs(bias2[2]), 3.0 * bias2_se[2]) << report();
  std::printf("bias² by refinement: %s\n", report().c_str());
}

}  // namespace nytr::integrators::irrcache

namespace nytr::integrators::irrcache {
namespace {

// A floor of Lambert mixed with rough silver (diffuse and glossy lobes), a red wall beside it
// (indirect light; 0.7 high), a grey sphere over the floor, two suns of 8°: one lights the wall, the other
// comes towards the camera (the floor's glossy highlight, the sphere's soft shadow in view).
std::unique_ptr<world::World> breakdown_scene(const ScratchDir& dir, int size, int spp) {
  const std::string floor = R"({"nodes": {"d": {"type": "lambert", "color": 0.6},
      "g": {"type": "rough_conductor", "preset": "silver", "roughness": 0.25},
      "m": {"type": "mix", "a": "d", "b": "g", "factor": 0.35}}, "output": "m"})";
  geometry::write_geometry(dir / "floor.nyg", test::plane_y(-2, 2, -2, 2, 0, floor));
  geometry::write_geometry(dir / "wall.nyg", test::plane_y(0, 0.7, -2, 2, 0, test::lambert_tree(0.8, 0.15, 0.1)));
  geometry::write_geometry(dir / "ball.nyg",
                           test::uv_sphere(-0.2, 0.45, 0.2, 0.35, 24, 48, test::lambert_tree(0.5, 0.5, 0.5)));
  const std::string text = R"({
    "camera": {"position": [-1.5, 2.5, 0], "look_at": [0.5, 0, 0], "fov": 60},
    "film": {"width": )" + std::to_string(size) +
                           R"(, "height": )" + std::to_string(size) + R"(, "spp": )" + std::to_string(spp) + R"(},
    "lights": [{"type": "directional", "direction": [0.6, -0.8, 0], "irradiance": [3, 3, 3], "angular_diameter": 8},
               {"type": "directional", "direction": [-0.6, -0.8, 0.1], "irradiance": [1.5, 1.5, 1.5],
                "angular_diameter": 8}],
    "objects": [{"geometry": "floor.nyg"}, {"geometry": "ball.nyg"},
                {"geometry": "wall.nyg",
                 "transform": [{"rotate": {"axis": [0, 0, 1], "angle": 90}}, {"translate": [1, 0, 0]}]}]
  })";
  scene::SceneDesc desc =
      scene::parse_scene(scene::parse_json_text(text, dir / "scene.json"), dir / "scene.json", dir.path());
  desc.film.effect_channels = true;
  return world::build_world(std::move(desc));
}

}  // namespace

// irrcache writes the light breakdown by pt's definitions: its fx channels are pt's but for the
// cache's bias, which only the indirect parts carry. Both integrators render each of two seeds;
// per pixel and channel, d = irrcache − pt of each seed gives an unbiased estimate of the squared
// bias, mean(d̄²) − mean(s²) (the noise of both renderers measured by the spread of the two seeds
// and subtracted), with its standard error over the pixels.
// * Direct light (its diffuse and glossy parts, unshadowed) and the diffuse albedo are unbiased in
//   both: their squared bias is zero within 3 standard errors.
// * The indirect parts may be as wrong as the cache is: the allowance is the squared bias of the
//   film's indirect channel (the cache's own measured error against pt: all of its bias is there,
//   without the direct light's noise; the beauty's is printed beside it) plus 3 standard errors.
//   Light counted in the wrong part (the cache's light as glossy, the recursion's as diffuse) errs
//   by that part's whole mean square, which is checked to exceed the allowance.
// And on every pixel the parts sum to the film's direct and indirect channels.
TEST(IrradianceCache, LightBreakdownAgreesWithThePathTracer) {
  ScratchDir dir;
  const int W = 24, H = 24;
  constexpr uint32_t kSpp = 256;
  auto w = breakdown_scene(dir, W, int(kSpp));
  const std::vector<std::string> names = {"indirect",  "fx.direct_diffuse",   "fx.direct_specular",   "fx.unshadowed",
                                          "fx.albedo", "fx.indirect_diffuse", "fx.indirect_specular", "beauty"};
  constexpr size_t kUnbiased = 5, kParts = 7;       // names[1..4]: unbiased; [5..6] carry the cache's bias
  using Planes = std::vector<std::vector<double>>;  // per channel, per pixel: luminance
  auto render = [&](const Integrator& integ, uint32_t seed) {
    world::World& mw = const_cast<world::World&>(*w);
    mw.desc.seed = seed;
    film::Film f(film::FilmLayout{W, H, w->light_group_names, true});
    TileStats st;
    Splats splats;
    TileOutput out{f, splats, st};
    integ.render_tile(*w, Tile{0, 0, W, H, 0, kSpp}, out);
    Planes planes(names.size(), std::vector<double>(size_t(W) * H));
    int checked = 0;
    for (int y = 0; y < H; ++y)
      for (int x = 0; x < W; ++x) {
        for (size_t c = 0; c < names.size(); ++c) planes[c][size_t(y) * W + x] = luminance(f.channel(names[c], x, y));
        // The parts sum to the film's direct and indirect light (float sums of the same terms).
        for (const char* part : {"direct", "indirect"}) {
          const Color whole = f.channel(part, x, y);
          const Color sum = f.channel(std::string("fx.") + part + "_diffuse", x, y) +
                            f.channel(std::string("fx.") + part + "_specular", x, y);
          for (int i = 0; i < 3; ++i)
            EXPECT_NEAR(sum[i], whole[i], 1e-5f * (1.f + whole[i]))
                << integ.name() << " " << part << " " << x << "," << y;
        }
        ++checked;
      }
    EXPECT_EQ(checked, W * H);
    return planes;
  };
  std::unique_ptr<Integrator> pt = configure(w->desc);  // the scene's default: pt
  CacheSettings s;
  s.accuracy = 0.15f;
  s.theta_samples = 16;
  s.coarse_step_px = 8;
  s.fine_step_px = 1;
  s.min_spacing_px = 0.f;
  const_cast<world::World&>(*w).desc.seed = 0;
  IrradianceCacheIntegrator ic(*w, IrradianceCache(bake(*w, s, 0, nullptr)), s);
  const Planes pt1 = render(*pt, 1), pt2 = render(*pt, 2), ic1 = render(ic, 1), ic2 = render(ic, 2);

  std::vector<double> bias2(names.size()), se(names.size()), power(names.size());
  for (size_t c = 0; c < names.size(); ++c) {
    double sum = 0, sum2 = 0, p = 0;
    const size_t n = pt1[c].size();
    for (size_t i = 0; i < n; ++i) {
      const double d1 = ic1[c][i] - pt1[c][i], d2 = ic2[c][i] - pt2[c][i];
      const double t = sqr(0.5 * (d1 + d2)) - sqr(0.5 * (d1 - d2));
      sum += t;
      sum2 += t * t;
      p += 0.5 * (sqr(pt1[c][i]) + sqr(pt2[c][i]));
    }
    bias2[c] = sum / double(n);
    se[c] = std::sqrt(std::max(0.0, sum2 / double(n) - sqr(bias2[c])) / double(n - 1));
    power[c] = p / double(n);
  }
  auto fmt = [](double v) {
    char b[32];
    std::snprintf(b, sizeof b, "%.3g", v);
    return std::string(b);
  };
  std::string report;
  for (size_t c = 0; c < names.size(); ++c)
    report += names[c] + ": bias² " + fmt(bias2[c]) + " ± " + fmt(se[c]) + " (mean square " + fmt(power[c]) + "); ";
  std::printf("%s\n", report.c_str());
  for (size_t c = 1; c < kParts; ++c) {
    const double allowance = c < kUnbiased ? 3.0 * se[c] : bias2[0] + 3.0 * std::hypot(se[0], se[c]);
    EXPECT_LE(std::abs(bias2[c]), allowance) << names[c] << ": " << report;
    // Not vacuous: a part written black (or its light counted in another part) would err by its
    // whole mean square, which exceeds the allowance.
    EXPECT_GT(power[c], allowance) << names[c] << ": " << report;
  }
  // Shadows (the sphere's, the wall's): unshadowed light exceeds the direct light there.
  double shadowed = 0, lit = 0;
  for (size_t i = 0; i < ic1[0].size(); ++i) {
    shadowed += ic1[3][i] - ic1[1][i] - ic1[2][i];
    lit += ic1[3][i];
  }
  EXPECT_GT(shadowed, 0.02 * lit);
}

}  // namespace nytr::integrators::irrcache

namespace nytr::integrators::irrcache {

// The integrator's radiance queries (path C live asks them at surfaces seen in mirrors) answer as
// its camera paths do, from its cache: at a Lambert floor point covered by records the indirect
// light of a query is f_diffuse × E of the cache there, the same for every query number and
// sample count (no path is traced for it), and its breakdown is all indirect_diffuse; the direct
// part is a light sample, as in the image. A path tracer's answer varies from query to query.
TEST(IrradianceCache, RadianceQueriesAnswerFromTheCache) {
  ScratchDir dir;
  auto w = wall_scene(dir, 24);
  CacheSettings s;
  s.coarse_step_px = 8;
  s.fine_step_px = 1;
  IrradianceCacheIntegrator ic(*w, IrradianceCache(bake(*w, s, 0, nullptr)), s);
  std::unique_ptr<RadianceQuery> q = ic.radiance_query(*w);
  ASSERT_NE(q, nullptr);
  std::unique_ptr<RadianceQuery> pt = make_path_tracer_query(*w);
  // From the camera towards a floor point the records cover (the camera looks at it).
  const Vec3 o = w->camera.generate(Vec2(12.f, 12.f)).o, p(0.2f, 0.f, 0.1f);
  const Vec3 d = glm::normalize(p - o);
  Color E(0.f);
  ASSERT_TRUE(ic.cache().interpolate(p, Vec3(0, 1, 0), s.accuracy, s.gradients, &E));
  const RadianceEstimate a = q->radiance(o, d, 0.f, 0.f, 7, 4), b = q->radiance(o, d, 0.f, 0.f, 8, 1);
  ASSERT_TRUE(a.hit);
  EXPECT_GT(luminance(a.indirect), 0.f);
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(a.indirect[i], 0.7f / kPi * E[i], 1e-3f * E[i]) << i;  // the floor's f_diffuse = 0.7 / π
    EXPECT_EQ(a.indirect[i], b.indirect[i]) << i;
    EXPECT_EQ(a.indirect_diffuse[i], a.indirect[i]) << i;
    EXPECT_EQ(a.indirect_specular[i], 0.f) << i;
    EXPECT_NEAR(a.direct_diffuse[i] + a.direct_specular[i], a.direct[i], 1e-6f) << i;
    EXPECT_NEAR(a.diffuse_albedo[i], 0.7f, 1e-6f) << i;
  }
  // A point light: the direct light is exact, the same for both.
  EXPECT_NEAR(luminance(a.direct), luminance(pt->radiance(o, d, 0.f, 0.f, 7, 4).direct), 1e-4f);
  const RadianceEstimate c = pt->radiance(o, d, 0.f, 0.f, 7, 4), e = pt->radiance(o, d, 0.f, 0.f, 8, 4);
  EXPECT_NE(luminance(c.indirect), luminance(e.indirect));
  // Irradiance on the floor (cosine-weighted rays, each answered as a camera path would be): the
  // path tracer's within 4 standard errors of the two means (the cache's bias is far below them).
  auto stats = [&](const RadianceQuery& rq, double* mean, double* se) {
    constexpr int kN = 2000;
    double sum = 0, sum2 = 0;
    for (int i = 0; i < kN; ++i) {
      const double v = luminance(rq.irradiance(p, Vec3(0, 1, 0), uint32_t(100 + i), 1).L);
      sum += v;
      sum2 += v * v;
    }
    *mean = sum / kN;
    *se = std::sqrt(std::max(0.0, sum2 / kN - sqr(*mean)) / (kN - 1));
  };
  double m_ic, se_ic, m_pt, se_pt;
  stats(*q, &m_ic, &se_ic);
  stats(*pt, &m_pt, &se_pt);
  ASSERT_GT(m_pt, 0.1);
  EXPECT_NEAR(m_ic, m_pt, 4.0 * std::hypot(se_ic, se_pt)) << "se " << se_ic << ", " << se_pt;
  std::printf("floor irradiance: cache query %.4f ± %.4f, pt %.4f ± %.4f\n", m_ic, se_ic, m_pt, se_pt);
}

}  // namespace nytr::integrators::irrcache
