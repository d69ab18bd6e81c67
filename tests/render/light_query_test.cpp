// The physical part's light query for the effector (integrators/pt/path_tracer.h estimate_light):
// the closed form on a Lambert plane under a directional light, escaped rays, determinism per
// query, and its breakdown's identities.
#include <gtest/gtest.h>

#include "integrators/pt/path_tracer.h"
#include "nytr_test.h"
#include "scene/scene.h"
#include "world/world.h"

using namespace nytr;
using namespace nytr::test;

namespace {

std::unique_ptr<world::World> plane_world(const ScratchDir& dir, bool env) {
  geometry::write_geometry(dir / "plane.nyg", plane_y(-50, 50, -50, 50, 0.0, lambert_tree(0.5, 0.5, 0.5)));
  nlohmann::json doc = nlohmann::json::parse(R"({
    "camera": {"position": [0, 5, 5], "look_at": [0, 0, 0]},
    "lights": [{"type": "directional", "direction": [0, -1, 0], "irradiance": 2}],
    "objects": [{"geometry": "plane.nyg"}]})");
  if (env) doc["lights"].push_back({{"type", "environment"}, {"radiance", 0.25}});
  return world::build_world(scene::parse_scene(doc, dir / "s.json", dir.path()));
}

intersect::Ray ray_to(const Vec3& o, const Vec3& target) {
  intersect::Ray r;
  r.o = o;
  r.d = glm::normalize(target - o);
  return r;
}

}  // namespace

TEST(LightQuery, LambertPlaneUnderADirectionalLight) {
  ScratchDir dir;
  auto w = plane_world(dir, false);
  integrators::LightEstimate e =
      integrators::estimate_light(*w, ray_to(Vec3(1, 3, 2), Vec3(3, 0, -1)), 0.f, 0.f, 7, 16);
  ASSERT_TRUE(e.hit);
  const float expect = 0.5f * 2.f / kPi;  // one plane, a delta light: exact per sample
  EXPECT_NEAR(e.L.g, expect, 1e-5f);
  EXPECT_NEAR(e.direct.g, expect, 1e-5f);
  EXPECT_NEAR(e.fx.direct_diffuse.g, expect, 1e-5f);
  EXPECT_EQ(e.fx.direct_specular.g, 0.f);
  EXPECT_NEAR(e.fx.unshadowed.g, expect, 1e-5f);
  EXPECT_NEAR(e.fx.diffuse_albedo.g, 0.5f, 1e-6f);
  EXPECT_GT(e.rays, 0u);
}

TEST(LightQuery, EscapedRaysSeeTheEnvironment) {
  ScratchDir dir;
  auto w = plane_world(dir, true);
  integrators::LightEstimate e = integrators::estimate_light(*w, ray_to(Vec3(0, 3, 0), Vec3(0, 10, 1)), 0.f, 0.f, 0, 4);
  EXPECT_FALSE(e.hit);
  EXPECT_NEAR(e.L.r, 0.25f, 1e-6f);
  EXPECT_NEAR(e.emission.r, 0.25f, 1e-6f);  // seen directly: emission, not scattered light
}

TEST(LightQuery, DeterministicPerQueryAndConsistent) {
  ScratchDir dir;
  auto w = plane_world(dir, true);
  intersect::Ray r = ray_to(Vec3(1, 3, 2), Vec3(3, 0, -1));
  auto a = integrators::estimate_light(*w, r, 0.f, 0.f, 11, 64);
  auto b = integrators::estimate_light(*w, r, 0.f, 0.f, 11, 64);
  auto c = integrators::estimate_light(*w, r, 0.f, 0.f, 12, 64);
  EXPECT_EQ(a.L, b.L);  // a pure function of the query
  EXPECT_NE(a.L, c.L);  // another query draws other samples
  // Sun 0.5 * 2 / pi plus the environment's 0.25 * 0.5 (irradiance pi 0.25 on a Lambert 0.5).
  EXPECT_NEAR(a.L.g, 0.5f * 2.f / kPi + 0.125f, 0.02f);
  EXPECT_NEAR(a.fx.direct_diffuse.g + a.fx.direct_specular.g, a.direct.g, 1e-5f);
  EXPECT_NEAR(a.fx.indirect_diffuse.g + a.fx.indirect_specular.g, a.indirect.g, 1e-5f);
  EXPECT_NEAR(a.emission.g + a.direct.g + a.indirect.g, a.L.g, 1e-5f);
}
