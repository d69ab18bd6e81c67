// The radiance-query interface (integrators/integrator.h RadianceQuery, answered by pt) that the
// effector's path C uses: the closed form on a Lambert plane under a directional light, escaped
// rays, determinism per query, its breakdown's identities, and irradiance.
#include <gtest/gtest.h>

#include "core/error.h"
#include "integrators/integrator.h"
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

integrators::RadianceEstimate estimate(const world::World& w, const intersect::Ray& r, uint32_t query,
                                       uint32_t samples) {
  return integrators::make_radiance_query(w)->radiance(r.o, r.d, 0.f, 0.f, query, samples);
}

}  // namespace

TEST(LightQuery, LambertPlaneUnderADirectionalLight) {
  ScratchDir dir;
  auto w = plane_world(dir, false);
  integrators::RadianceEstimate e = estimate(*w, ray_to(Vec3(1, 3, 2), Vec3(3, 0, -1)), 7, 16);
  ASSERT_TRUE(e.hit);
  const float expect = 0.5f * 2.f / kPi;  // one plane, a delta light: exact per sample
  EXPECT_NEAR(e.L.g, expect, 1e-5f);
  EXPECT_NEAR(e.direct.g, expect, 1e-5f);
  EXPECT_NEAR(e.direct_diffuse.g, expect, 1e-5f);
  EXPECT_EQ(e.direct_specular.g, 0.f);
  EXPECT_NEAR(e.unshadowed.g, expect, 1e-5f);
  EXPECT_NEAR(e.diffuse_albedo.g, 0.5f, 1e-6f);
  EXPECT_GT(e.rays, 0u);
}

TEST(LightQuery, EscapedRaysSeeTheEnvironment) {
  ScratchDir dir;
  auto w = plane_world(dir, true);
  integrators::RadianceEstimate e = estimate(*w, ray_to(Vec3(0, 3, 0), Vec3(0, 10, 1)), 0, 4);
  EXPECT_FALSE(e.hit);
  EXPECT_NEAR(e.L.r, 0.25f, 1e-6f);
  EXPECT_NEAR(e.emission.r, 0.25f, 1e-6f);  // seen directly: emission, not scattered light
}

TEST(LightQuery, DeterministicPerQueryAndConsistent) {
  ScratchDir dir;
  auto w = plane_world(dir, true);
  intersect::Ray r = ray_to(Vec3(1, 3, 2), Vec3(3, 0, -1));
  auto a = estimate(*w, r, 11, 64);
  auto b = estimate(*w, r, 11, 64);
  auto c = estimate(*w, r, 12, 64);
  EXPECT_EQ(a.L, b.L);  // a pure function of the query
  EXPECT_NE(a.L, c.L);  // another query draws other samples
  // Sun 0.5 * 2 / pi plus the environment's 0.25 * 0.5 (irradiance pi 0.25 on a Lambert 0.5).
  EXPECT_NEAR(a.L.g, 0.5f * 2.f / kPi + 0.125f, 0.02f);
  EXPECT_NEAR(a.direct_diffuse.g + a.direct_specular.g, a.direct.g, 1e-5f);
  EXPECT_NEAR(a.indirect_diffuse.g + a.indirect_specular.g, a.indirect.g, 1e-5f);
  EXPECT_NEAR(a.emission.g + a.direct.g + a.indirect.g, a.L.g, 1e-5f);
}

TEST(LightQuery, IrradianceOnTheLitPlaneAndUnderTheSky) {
  ScratchDir dir;
  auto w = plane_world(dir, true);
  auto q = integrators::make_radiance_query(*w);
  // Just above the plane, facing up: the environment's π·0.25 (the sun is a delta light, which no
  // direction reaches) — the plane below is not seen from the upper hemisphere.
  integrators::RadianceEstimate up = q->irradiance(Vec3(0, 1e-3f, 0), Vec3(0, 1, 0), 3, 256);
  EXPECT_NEAR(up.L.r, kPi * 0.25f, 1e-4f);  // every direction sees the constant environment
  EXPECT_NEAR(up.emission.r, up.L.r, 1e-6f);
  // Facing down from above the plane: the lit Lambert plane, radiance 0.5 (2 + π 0.25) / π.
  integrators::RadianceEstimate down = q->irradiance(Vec3(0, 1, 0), Vec3(0, -1, 0), 4, 1024);
  EXPECT_TRUE(down.hit);
  const float L_plane = 0.5f * (2.f + kPi * 0.25f) / kPi;
  EXPECT_NEAR(down.L.r, kPi * L_plane, 0.05f * kPi * L_plane);
  EXPECT_EQ(q->irradiance(Vec3(0, 1, 0), Vec3(0, -1, 0), 4, 1024).L, down.L);  // deterministic
}

TEST(LightQuery, OnlyIntegratorsThatAnswerGiveQueries) {
  ScratchDir dir;
  auto w = plane_world(dir, false);
  EXPECT_NO_THROW(integrators::make_radiance_query(*w, "pt"));
  EXPECT_THROW(integrators::make_radiance_query(*w, "bdpt"), UsageError);
  EXPECT_THROW(integrators::make_radiance_query(*w, "nope"), UsageError);
}
