// sppm: settings checked with their JSON path, the image the same bits for any thread count, and
// consistency: the error against a converged path-traced reference falls as the passes grow, by
// more than the noise measured over seeds allows by chance. Scenes run through the real tile
// driver (render::render), preparation passes and all.
#include "integrators/sppm/sppm.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <optional>
#include <tuple>

#include "core/error.h"
#include "film/film.h"
#include "integrators/pt/path_tracer.h"
#include "nytr_test.h"
#include "pbs/material.h"
#include "render/render.h"
#include "scene/params.h"
#include "scene/scene.h"
#include "world/world.h"

namespace nytr::integrators::sppm {
namespace {

using test::ScratchDir;

// The caustic scene of photon_test: a Lambert plane, a glass sphere over it and a small area light
// above the sphere, which focuses it into a caustic on the plane.
std::unique_ptr<world::World> caustic_scene(const ScratchDir& dir, int size) {
  geometry::write_geometry(dir / "plane.nyg", test::plane_y(-2, 2, -2, 2, 0, test::lambert_tree(0.6, 0.6, 0.6)));
  geometry::write_geometry(dir / "ball.nyg",
                           test::uv_sphere(0, 0.45, 0, 0.3, 24, 48,
                                           R"({"nodes": {"g": {"type": "dielectric", "ior": 1.5}}, "output": "g"})"));
  geometry::write_geometry(
      dir / "lamp.nyg",
      test::plane_y(-0.15, 0.15, -0.15, 0.15, 0,
                    R"({"nodes": {"e": {"type": "emission", "color": [1, 1, 1], "strength": 150}}, "output": "e"})"));
  const std::string n = std::to_string(size);
  const std::string text = R"({
    "camera": {"position": [0, 3, -3], "look_at": [0, 0, 0], "fov": 50},
    "film": {"width": )" + n +
                           R"(, "height": )" + n + R"(, "spp": 1},
    "objects": [{"geometry": "plane.nyg"}, {"geometry": "ball.nyg"},
                {"geometry": "lamp.nyg", "transform": [{"rotate": {"axis": [1, 0, 0], "angle": 180}}, {"translate": [0, 1.2, 0]}]}]
  })";
  return world::build_world(
      scene::parse_scene(scene::parse_json_text(text, dir / "scene.json"), dir / "scene.json", dir.path()));
}

SppmSettings small(int passes, int photons) {
  SppmSettings s;
  s.passes = passes;
  s.photons_per_pass = photons;
  s.initial_radius = 0.1f;
  return s;
}

// The beauty image (luminance per pixel) of one render on `threads` threads.
std::vector<double> render_image(const world::World& w, std::shared_ptr<Integrator> integ, int threads) {
  film::Film f(film::FilmLayout{w.desc.film.width, w.desc.film.height, w.light_group_names, false});
  render::RenderOptions o;
  o.threads = threads;
  o.integrator = std::move(integ);
  render::render(w, f, o, {});
  std::vector<double> img;
  for (int y = 0; y < w.desc.film.height; ++y)
    for (int x = 0; x < w.desc.film.width; ++x) img.push_back(luminance(f.beauty(x, y)));
  return img;
}

// The pixels that see the plane alone, away from the glass sphere: 8 x 8 rays over each pixel and
// its 8 neighbours all reach a surface with a non-specular lobe and no specular one first. The
// sphere's pixels show the lamp through the glass in a few of their samples (radiance 150 against
// about 1 elsewhere): their variance is the camera's, falls as 1 / passes for any integrator, and
// would drown the photon estimate's error the test is about.
std::vector<size_t> diffuse_pixels(const world::World& w) {
  const int W = w.desc.film.width, H = w.desc.film.height;
  std::vector<uint8_t> specular(size_t(W) * size_t(H), 0);
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < W; ++x)
      for (int j = 0; j < 8; ++j)
        for (int i = 0; i < 8; ++i) {
          intersect::Ray ray =
              w.camera.generate(Vec2(float(x) + (float(i) + 0.5f) / 8.f, float(y) + (float(j) + 0.5f) / 8.f));
          intersect::Hit hit;
          bool ok = w.intersector->intersect(ray, hit);
          if (ok) {
            world::SurfaceInteraction si = w.interaction(ray, hit);
            pbs::ShadingPoint sp;
            pbs::CompiledMaterial::Registers regs;
            if (si.material->reads_shading_point()) {
              sp = w.shading_point(si, ray, 0.f);
              si.material->eval_textures(sp, regs);
            }
            pbs::BSDF bsdf(Frame(si.N), si.Ng);
            si.material->build_bsdf(sp, regs, bsdf);
            ok = bsdf.has_non_specular() && !(bsdf.flags() & pbs::kSpecular);
          }
          if (!ok) specular[size_t(y) * size_t(W) + size_t(x)] = 1;
        }
  std::vector<size_t> out;
  for (int y = 1; y + 1 < H; ++y)
    for (int x = 1; x + 1 < W; ++x) {
      bool ok = true;
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) ok = ok && !specular[size_t(y + dy) * size_t(W) + size_t(x + dx)];
      if (ok) out.push_back(size_t(y) * size_t(W) + size_t(x));
    }
  return out;
}

std::pair<double, double> mean_se(const std::vector<double>& v) {
  double m = 0, var = 0;
  for (double x : v) m += x / double(v.size());
  for (double x : v) var += (x - m) * (x - m) / double(v.size() - 1);
  return {m, std::sqrt(var / double(v.size()))};
}

}  // namespace

TEST(Sppm, SettingsAreCheckedWithTheirJsonPath) {
  const nlohmann::json good = {
      {"type", "sppm"}, {"passes", 8}, {"photons_per_pass", 1000}, {"initial_radius", 0.5}, {"alpha", 0.5}};
  SppmSettings s = parse_sppm_settings(scene::Params(good, "s.json", "/integrator"));
  EXPECT_EQ(s.passes, 8);
  EXPECT_EQ(s.photons_per_pass, 1000);
  EXPECT_FLOAT_EQ(s.initial_radius, 0.5f);
  EXPECT_FLOAT_EQ(s.alpha, 0.5f);
  for (const auto& [key, value] : std::vector<std::pair<std::string, nlohmann::json>>{{"passes", 0},
                                                                                      {"passes", "many"},
                                                                                      {"photons_per_pass", -5},
                                                                                      {"initial_radius", -1},
                                                                                      {"alpha", 1},
                                                                                      {"alpha", 0},
                                                                                      {"alpha", "0.7"}}) {
    nlohmann::json bad = good;
    bad[key] = value;
    try {
      (void)parse_sppm_settings(scene::Params(bad, "s.json", "/integrator"));
      ADD_FAILURE() << key << " = " << value.dump() << " accepted";
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find("/integrator/" + key), std::string::npos) << e.what();
    }
  }
}

// A cluster node restores each photon pass's state (the radii) and traces the pass's visible points
// again on one thread; the renderer traced them in the previous finish_pass on its threads. Both
// must give every photon task the same bytes, and the restored tiles state the same tiles.
TEST(Sppm, RestoredStateRunsTheSameTasks) {
  ScratchDir dir;
  auto w = caustic_scene(dir, 20);
  const SppmSettings s = small(3, 9000);
  SppmIntegrator integ(s, scene::FilterDesc{});
  integ.attach(*w);
  int photon_passes = 0;
  while (std::optional<PreparationPass> pass = integ.next_pass()) {
    std::vector<std::vector<uint8_t>> results;
    for (uint32_t t = 0; t < pass->tasks; ++t) results.push_back(integ.run_pass_task(*w, t));
    SppmIntegrator restored(s, scene::FilterDesc{});
    restored.attach(*w);
    const std::vector<uint8_t> state = integ.prepared_state();
    restored.restore_prepared_state(*w, state.data(), state.size());
    ASSERT_EQ(restored.next_pass()->name, pass->name);
    ASSERT_EQ(restored.next_pass()->tasks, pass->tasks);
    // The first pass's visible-point results carry each point's BSDF as bytes, whose unused lobe
    // storage is left uninitialised by design (pbs/bsdf.h: a BSDF per bounce costs nothing per
    // unused lobe), so those bytes may differ where nothing reads them; what they make is
    // compared through the photon passes that follow. Photon results are plain sums: every byte.
    const bool photons = pass->name.find("photons") != std::string::npos;
    if (photons)
      for (uint32_t t = 0; t < pass->tasks; ++t) EXPECT_EQ(restored.run_pass_task(*w, t), results[t]) << pass->name;
    if (photons) ++photon_passes;
    integ.finish_pass(*w, std::move(results), 2);
  }
  EXPECT_EQ(photon_passes, 3);
  const std::vector<uint8_t> state = integ.prepared_state();
  SppmIntegrator restored(s, scene::FilterDesc{});
  restored.attach(*w);
  restored.restore_prepared_state(*w, state.data(), state.size());
  EXPECT_FALSE(restored.next_pass());
  for (const SppmIntegrator* i : {&integ, &restored}) EXPECT_EQ(i->pixels().size(), 400u);
  auto fields = [](const PixelState& p) {
    return std::tuple(p.emission.x, p.emission.y, p.emission.z, p.direct.x, p.direct.y, p.direct.z, p.tau.x, p.tau.y,
                      p.tau.z, p.N, p.R);
  };
  for (size_t k = 0; k < integ.pixels().size(); ++k)
    EXPECT_EQ(fields(integ.pixels()[k]), fields(restored.pixels()[k])) << "pixel " << k;
}

// The passes' tasks run in any order on any thread; what they return is combined in task order, so
// the image is the same bits.
TEST(Sppm, SameBitsForAnyThreadCount) {
  ScratchDir dir;
  auto w = caustic_scene(dir, 20);
  const SppmSettings s = small(3, 9000);  // three batches a pass, the last one short
  const std::vector<double> a = render_image(*w, std::make_shared<SppmIntegrator>(s, scene::FilterDesc{}), 1);
  const std::vector<double> b = render_image(*w, std::make_shared<SppmIntegrator>(s, scene::FilterDesc{}), 2);
  ASSERT_EQ(a.size(), b.size());
  EXPECT_EQ(std::memcmp(a.data(), b.data(), a.size() * sizeof(double)), 0);
  double sum = 0;
  for (double v : a) sum += v;
  EXPECT_GT(sum, 0.0);
}

// Consistency (Hachisuka & Jensen 2009): the mean squared error against a converged reference falls
// as the passes grow. Per seed, MSE = Σ (I - ref)² / n estimates bias² + Var[I] + Var[ref]; the
// reference's own part (its per-pixel variance over seeds) is subtracted, and each drop must exceed
// 4 standard errors of the difference of the two means over seeds; at the most passes the mean
// over the pixels must be the reference's within the same measured noise. (The error is taken
// over the pixels that see the plane away from the sphere: see diffuse_pixels.)
TEST(Sppm, ErrorFallsAsPassesGrow) {
  ScratchDir dir;
  auto w = caustic_scene(dir, 24);
  world::World& mw = const_cast<world::World&>(*w);
  const std::vector<size_t> pixels = diffuse_pixels(*w);
  const size_t n = pixels.size();
  ASSERT_GT(n, size_t(24 * 24 / 3));
  // Reference: the path tracer, 4 seeds x 1024 spp.
  constexpr int kRefSeeds = 4;
  std::vector<std::vector<double>> refs;
  mw.desc.film.spp = 1024;
  for (int seed = 0; seed < kRefSeeds; ++seed) {
    mw.desc.seed = uint32_t(100 + seed);
    refs.push_back(render_image(*w, std::shared_ptr<Integrator>(configure(w->desc)), 0));
  }
  mw.desc.film.spp = 1;
  std::vector<double> ref(24 * 24, 0.0);
  double ref_var = 0;  // mean over pixels of the variance of the reference's per-pixel mean
  for (size_t p : pixels) {
    double m = 0, v = 0;
    for (const auto& r : refs) m += r[p] / kRefSeeds;
    for (const auto& r : refs) v += (r[p] - m) * (r[p] - m) / (kRefSeeds - 1);
    ref[p] = m;
    ref_var += v / kRefSeeds / double(n);
  }
  constexpr int kSeeds = 12;
  const std::vector<int> pass_counts = {1, 4, 16, 64};
  std::vector<double> mean(pass_counts.size()), se(pass_counts.size()), image_mean(pass_counts.size()),
      image_se(pass_counts.size());
  for (size_t k = 0; k < pass_counts.size(); ++k) {
    std::vector<double> mse;
    std::vector<double> im;
    for (int seed = 0; seed < kSeeds; ++seed) {
      mw.desc.seed = uint32_t(1 + seed);
      const std::vector<double> img =
          render_image(*w, std::make_shared<SppmIntegrator>(small(pass_counts[k], 5000), scene::FilterDesc{}), 0);
      double e = 0, sum = 0;
      for (size_t p : pixels) {
        e += (img[p] - ref[p]) * (img[p] - ref[p]) / double(n);
        sum += img[p] / double(n);
      }
      im.push_back(sum);
      mse.push_back(e - ref_var);
    }
    std::tie(mean[k], se[k]) = mean_se(mse);
    image_mean[k] = mean_se(im).first;
    image_se[k] = mean_se(im).second;
  }
  for (size_t k = 0; k + 1 < pass_counts.size(); ++k)
    EXPECT_GT(mean[k] - mean[k + 1], 4.0 * std::hypot(se[k], se[k + 1]))
        << pass_counts[k] << " passes: MSE " << mean[k] << " ± " << se[k] << "; " << pass_counts[k + 1]
        << " passes: " << mean[k + 1] << " ± " << se[k + 1];
  // The mean over the pixels at the most passes: the path tracer's, within 4 standard errors of the
  // difference (both measured over seeds).
  std::vector<double> ref_means;
  for (const auto& r : refs) {
    double m = 0;
    for (size_t p : pixels) m += r[p] / double(n);
    ref_means.push_back(m);
  }
  const auto [ref_mean, ref_se] = mean_se(ref_means);
  EXPECT_NEAR(image_mean.back(), ref_mean, 4.0 * std::hypot(image_se.back(), ref_se))
      << "sppm " << image_mean.back() << " ± " << image_se.back() << ", pt " << ref_mean << " ± " << ref_se;
}

}  // namespace nytr::integrators::sppm
