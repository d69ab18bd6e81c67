// bdpt's MIS weights by the recursive form (integrators/bdpt/paths.h: accumulate_mis_sums and
// mis_weight) against the direct form, a walk over both subpaths for every strategy, on real
// subpaths of a scene with every kind of vertex the ratios treat apart: glass and mirror chains
// (delta vertices), a point light (a delta light), an area light, and an environment (escaped
// camera vertices, distant light origins); with every strategy counted once and with light paths
// and joins for a part of the samples only.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "integrators/bdpt/paths.h"
#include "nytr_test.h"
#include "scene/scene.h"
#include "world/world.h"

using namespace nytr;
using namespace nytr::test;
using integrators::bdpt::Paths;
using integrators::bdpt::StrategyCounts;
using integrators::bdpt::Vertex;
using integrators::bdpt::VertexType;

namespace {

// The direct form: each strategy's ratio walked from the join outwards (pbrt-v3's MISWeight with
// the projected-solid-angle steps into delta chains and the strategy counts of paths.h).
float direct_weight(const Paths& paths, const std::vector<Vertex>& light, const std::vector<Vertex>& camera, int s,
                    int t, const StrategyCounts& counts) {
  if (s + t == 2) return 1.f;
  struct D {
    float fwd, rev;
    bool delta;
  };
  std::vector<D> cam(static_cast<size_t>(t)), lig(static_cast<size_t>(s));
  const Vertex* qs = s > 0 ? &light[size_t(s - 1)] : nullptr;
  const Vertex* pt = t > 0 ? &camera[size_t(t - 1)] : nullptr;
  for (int i = 0; i < t; ++i) {
    const Vertex& v = camera[size_t(i)];
    const bool delta = i < t - 1 && v.delta;
    cam[size_t(i)] = {delta ? v.pdf_fwd_psa : v.pdf_fwd, v.pdf_rev, delta};
  }
  for (int i = 0; i < s; ++i) {
    const Vertex& v = light[size_t(i)];
    const bool delta = i < s - 1 && v.delta;
    lig[size_t(i)] = {delta ? v.pdf_fwd_psa : v.pdf_fwd, v.pdf_rev, delta};
  }
  const Vertex* qs_prev = s > 1 ? &light[size_t(s - 2)] : nullptr;
  const Vertex* pt_prev = t > 1 ? &camera[size_t(t - 2)] : nullptr;
  if (pt) cam[size_t(t - 1)].rev = s == 0 ? paths.pdf_light_origin(*pt) : paths.pdf(*qs, qs_prev, *pt);
  if (pt_prev)
    cam[size_t(t - 2)].rev =
        s > 0 ? paths.pdf(*pt, qs, *pt_prev, pt_prev->delta) : paths.pdf_light(*pt, *pt_prev, pt_prev->delta);
  if (qs) lig[size_t(s - 1)].rev = paths.pdf(*pt, pt_prev, *qs);
  if (qs_prev) lig[size_t(s - 2)].rev = paths.pdf(*qs, pt, *qs_prev, qs_prev->delta);
  const bool end_delta = s > 0 && light[0].delta_light;
  auto remap = [](double f) { return f != 0 ? f * f : 1.0; };
  auto count2 = [&](int ss, int tt) {
    const double r = double(counts.of(ss, tt)) / double(counts.of(s, t));
    return r * r;
  };
  double sum = 0, ri = 1;
  for (int i = t - 1; i > 0; --i) {
    ri *= remap(cam[size_t(i)].rev) / remap(cam[size_t(i)].fwd);
    if (cam[size_t(i)].delta || cam[size_t(i - 1)].delta) continue;
    if (i == 1 && s + t - 1 == 1) continue;
    sum += ri * count2(s + t - i, i);
  }
  ri = 1;
  for (int i = s - 1; i >= 0; --i) {
    ri *= remap(lig[size_t(i)].rev) / remap(lig[size_t(i)].fwd);
    const bool before = i > 0 ? lig[size_t(i - 1)].delta : end_delta;
    if (lig[size_t(i)].delta || before) continue;
    sum += ri * count2(i, s + t - i);
  }
  return float(1.0 / (1.0 + sum));
}

// Whether bdpt's render loop evaluates strategy (s, t) of these subpaths (bdpt.cpp).
bool applies(const std::vector<Vertex>& light, const std::vector<Vertex>& camera, int s, int t) {
  const Vertex& zt = camera[size_t(t - 1)];
  if (s == 0) return zt.type == VertexType::escaped || (zt.type == VertexType::surface && zt.light >= 0);
  if (t > 1 && !zt.connectible()) return false;
  const Vertex& ys = light[size_t(s - 1)];
  return ys.connectible() && (t == 1 || ys.type == VertexType::surface);
}

class RecursiveMis : public ::testing::TestWithParam<StrategyCounts> {};

TEST_P(RecursiveMis, EqualsTheWalkOverBothSubpaths) {
  const StrategyCounts counts = GetParam();
  ScratchDir dir;
  ToolRun m = mesh({"-q", source_dir() + "/pipelines/scenes/cornell-glass/cornell-glass.obj", "-o", dir / "g.nyg"});
  ASSERT_EQ(m.code, 0) << m.err;
  // The red wall a mirror, a point light beside the area light, and an environment seen through
  // the box's open front.
  nlohmann::json doc = nlohmann::json::parse(R"({
    "camera": {"position": [278, 273, -800], "look_at": [278, 273, 0], "up": [0, 1, 0], "fov": 39.3077},
    "film": {"width": 16, "height": 16, "spp": 4},
    "lights": [{"type": "point", "position": [400, 450, 150], "intensity": 100000},
               {"type": "environment", "radiance": 0.5}],
    "objects": [{"geometry": "g.nyg", "materials": {"red": "mirror"}}],
    "materials": {"mirror": {"nodes": {"m": {"type": "mirror"}}, "output": "m"}}
  })");
  auto w = world::build_world(scene::parse_scene(doc, dir / "s.json", dir.path()));
  Paths paths(*w);
  integrators::bdpt::WalkSettings cam_ws, light_ws;
  cam_ws.max_vertices = 10;
  light_ws.max_vertices = 9;
  light_ws.mode = pbs::TransportMode::importance;
  sampling::Sampler sampler(1, 4096), aux(1, 4096);
  std::vector<Vertex> camera, light;
  uint64_t rays = 0;
  int compared = 0, with_delta = 0, with_delta_light = 0, escaped = 0, long_paths = 0;
  double worst = 0;
  for (uint32_t i = 0; i < 3000; ++i) {
    const IVec2 px(int(i % 16), int(i / 16 % 16));
    sampler.start(px, i);
    const Vec2 u = sampler.get_pixel_2d();
    paths.camera_subpath(w->camera.generate(Vec2(float(px.x) + u.x, float(px.y) + u.y)), sampler, cam_ws, camera,
                         nullptr, rays);
    aux.start(px, i, 1u << 20);
    paths.light_subpath(aux, light_ws, light, rays);
    integrators::bdpt::accumulate_mis_sums(camera, true, counts);
    integrators::bdpt::accumulate_mis_sums(light, false, counts);
    for (int t = 1; t <= int(camera.size()); ++t)
      for (int s = 0; s <= int(light.size()); ++s) {
        if (s + t < 3 || (s == 1 && t == 1) || !applies(light, camera, s, t)) continue;
        const float want = direct_weight(paths, light, camera, s, t, counts);
        const float got = integrators::bdpt::mis_weight(paths, light, camera, nullptr, s, t, counts);
        ASSERT_TRUE(std::isfinite(got)) << "s " << s << " t " << t;
        EXPECT_NEAR(got, want, 2e-5f + 2e-4f * want) << "sample " << i << " s " << s << " t " << t;
        worst = std::max(worst, double(std::abs(got - want)));
        ++compared;
        bool delta = false;
        for (int k = 0; k < t; ++k) delta = delta || camera[size_t(k)].delta;
        for (int k = 0; k < s; ++k) delta = delta || light[size_t(k)].delta;
        with_delta += delta;
        with_delta_light += s > 0 && light[0].delta_light;
        escaped += s == 0 && camera[size_t(t - 1)].type == VertexType::escaped;
        long_paths += s >= 3 && t >= 3;
      }
  }
  // The comparison reached every case the recursive form treats apart.
  EXPECT_GT(compared, 5000);
  EXPECT_GT(with_delta, 200);
  EXPECT_GT(with_delta_light, 200);
  EXPECT_GT(escaped, 20);
  EXPECT_GT(long_paths, 500);
  RecordProperty("largest_difference", std::to_string(worst));
}

INSTANTIATE_TEST_SUITE_P(Bidirectional, RecursiveMis,
                         ::testing::Values(StrategyCounts{}, StrategyCounts{0.05f, 0.5f}, StrategyCounts{0.3f, 1.f}),
                         [](const ::testing::TestParamInfo<StrategyCounts>& i) {
                           return "light_paths_" + std::to_string(int(std::lround(i.param.light_paths * 100))) +
                                  "_connections_" + std::to_string(int(std::lround(i.param.connections * 100)));
                         });

}  // namespace
