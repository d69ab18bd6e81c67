// Path A's Whitted tracer on analytic scenes (in-process): every part of the light breakdown against
// its closed form (effector/whitted.h states them), hard shadows, the ambient term, mirror and glass,
// emissive triangles, light groups, and effects applied after shading.
#include "effector/whitted.h"

#include <nlohmann/json.hpp>

#include "effector/effect_render.h"
#include "film/film.h"
#include "nytr_test.h"
#include "pbs/bsdf_contract.h"
#include "scene/scene.h"

namespace nytr::test {
namespace {

using json = nlohmann::json;

class Whitted : public ::testing::Test {
 protected:
  // A 20 x 20 plane at y = 0 with material `floor`, plus the given lights, materials and extra objects.
  effector::EffectScene load(json lights, json materials, json extra_objects = json::array(), int max_depth = 8) {
    geometry::write_geometry(dir_ / "plane.nyg", plane_y(-10, 10, -10, 10, 0, lambert_tree(0.5, 0.5, 0.5)));
    geometry::write_geometry(dir_ / "blocker.nyg", plane_y(-0.2, 0.2, -0.2, 0.2, 1, lambert_tree(0.5, 0.5, 0.5)));
    json s;
    s["camera"] = {{"position", {0, 5, 5}}, {"look_at", {0, 0, 0}}};
    s["film"] = {{"width", 8}, {"height", 8}};
    s["lights"] = lights;
    s["objects"] = json::array({json{{"name", "floor"}, {"geometry", "plane.nyg"}, {"material", "floor"}}});
    for (const json& o : extra_objects) s["objects"].push_back(o);
    s["materials"] = materials;
    write_text(dir_ / "scene.json", s.dump());
    settings_.max_depth = max_depth;
    return effector::load_effect_scene(scene::parse_scene(s, dir_ / "scene.json", dir_.path()));
  }
  // Traces a ray straight down onto (x, 0, z) from height 3.
  effector::LightBreakdown down(const effector::EffectScene& s, float x, float z, Color* L = nullptr,
                                Vec3 from = Vec3(0.f)) {
    effector::WhittedTracer t(*s.world, s.programs, settings_);
    intersect::Ray r;
    r.o = from == Vec3(0.f) ? Vec3(x, 3, z) : from;
    r.d = glm::normalize(Vec3(x, 0, z) - r.o);
    effector::LightBreakdown b;
    bool hit = false;
    world::SurfaceInteraction si;
    uint64_t rays = 0;
    Color c = t.trace(r, effector::RayCone{}, Vec2(0.f), 0, &b, &hit, &si, rays);
    EXPECT_TRUE(hit);
    if (L) *L = c;
    return b;
  }
  static json lambert(double kd) { return json::parse(lambert_tree(kd, kd, kd)); }
  static json point(const char* name, Vec3 p, float I) {
    return {{"name", name}, {"type", "point"}, {"position", {p.x, p.y, p.z}}, {"intensity", I}};
  }
  effector::WhittedSettings settings_;
  ScratchDir dir_;
};

void expect_grey(const Color& c, float v, float rel = 1e-5f) {
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(c[i], v, rel * std::max(1.f, std::abs(v))) << "channel " << i;
}

TEST_F(Whitted, DirectDiffuseIsKdOverPiTimesIrradiance) {
  auto s = load(json::array({point("key", Vec3(0, 2, 0), 10.f)}), {{"floor", lambert(0.5)}});
  effector::LightBreakdown b = down(s, 1.f, 0.5f);
  float r2 = 1.f + 4.f + 0.25f, cos_i = 2.f / std::sqrt(r2);
  expect_grey(b.direct_diffuse, 0.5f * kInvPi * 10.f / r2 * cos_i);
  expect_grey(b.unshadowed_direct, 0.5f * kInvPi * 10.f / r2 * cos_i);
  expect_grey(b.direct_specular, 0.f);
  expect_grey(b.indirect(), 0.f);  // no environment: no ambient
  expect_grey(b.albedo, 0.5f);
  EXPECT_EQ(b.shadow_term(), 0.f);
}

TEST_F(Whitted, SpotAndDirectionalLights) {
  // A spot straight down with a 30 degree cone (5 degree soft edge): full intensity on its axis,
  // nothing outside the cone; a directional light gives E = irradiance x cos.
  json spot = {{"name", "spot"},  {"type", "spot"},   {"position", {0, 2, 0}}, {"direction", {0, -1, 0}},
               {"intensity", 10}, {"cone_angle", 30}, {"cone_falloff", 5}};
  auto s = load(json::array({spot}), {{"floor", lambert(0.5)}});
  expect_grey(down(s, 0.f, 0.f).direct_diffuse, 0.5f * kInvPi * 10.f / 4.f);
  expect_grey(down(s, 2.f, 0.f).direct_diffuse, 0.f);  // 45 degrees off the axis
  json sun = {{"name", "sun"}, {"type", "directional"}, {"direction", {1, -1, 0}}, {"irradiance", 3}};
  auto d = load(json::array({sun}), {{"floor", lambert(0.5)}});
  expect_grey(down(d, 0.f, 0.f).direct_diffuse, 0.5f * kInvPi * 3.f * std::sqrt(0.5f));
}

TEST_F(Whitted, PhongHighlightIsTheEnergyNormalisedLobe) {
  json phong = json::parse(
      R"({"nodes": {"p": {"type": "phong", "diffuse": 0, "specular": 0.5, "exponent": 10}}, "output": "p"})");
  auto s = load(json::array({point("key", Vec3(0, 2, 0), 10.f)}), {{"floor", phong}});
  Vec3 eye(2, 1.5f, 0), P(0.5f, 0, 0), light(0, 2, 0);
  effector::LightBreakdown b = down(s, P.x, P.z, nullptr, eye);
  Vec3 wi = glm::normalize(light - P), wo = glm::normalize(eye - P);
  Vec3 mirror = pbs::reflect(wo, Vec3(0, 1, 0));
  float E = 10.f / glm::dot(light - P, light - P) * wi.y;
  expect_grey(b.direct_specular, 0.5f * 12.f * kInv2Pi * std::pow(glm::dot(wi, mirror), 10.f) * E);
  expect_grey(b.direct_diffuse, 0.f);
}

TEST_F(Whitted, HardShadows) {
  json blocker = {{"name", "blocker"}, {"geometry", "blocker.nyg"}, {"material", "floor"}};
  auto s = load(json::array({point("key", Vec3(0, 2, 0), 10.f)}), {{"floor", lambert(0.5)}}, json::array({blocker}));
  // Below the blocker (seen from the side, past it): no direct light, all of it in the shadow term.
  effector::LightBreakdown b = down(s, 0.f, 0.f, nullptr, Vec3(3, 0.5f, 0));
  expect_grey(b.direct(), 0.f);
  expect_grey(b.unshadowed_direct, 0.5f * kInvPi * 10.f / 4.f);
  EXPECT_EQ(b.shadow_term(), 1.f);
  // Out of its shadow: fully lit.
  b = down(s, 1.5f, 0.f);
  EXPECT_GT(luminance(b.direct()), 0.f);
  EXPECT_EQ(b.shadow_term(), 0.f);
}

TEST_F(Whitted, AmbientIsKdTimesTheMeanEnvironmentRadiance) {
  json env = {{"name", "sky"}, {"type", "environment"}, {"radiance", {0.2, 0.2, 0.2}}};
  auto s = load(json::array({env}), {{"floor", lambert(0.5)}});
  effector::LightBreakdown b = down(s, 0.f, 0.f);
  expect_grey(b.indirect_diffuse, 0.1f);
  expect_grey(b.direct(), 0.f);
  EXPECT_NEAR(s.programs.size(), s.world->materials.size(), 0);
}

TEST_F(Whitted, MirrorReflectsToTheDepthLimit) {
  json env = {{"name", "sky"}, {"type", "environment"}, {"radiance", {0.2, 0.2, 0.2}}};
  json mirror = json::parse(R"({"nodes": {"m": {"type": "mirror", "color": 0.8}}, "output": "m"})");
  auto s = load(json::array({env}), {{"floor", mirror}});
  Color L;
  effector::LightBreakdown b = down(s, 0.f, 0.f, &L);
  expect_grey(b.indirect_specular, 0.16f);
  expect_grey(L, 0.16f);
  auto flat = load(json::array({env}), {{"floor", mirror}}, json::array(), 0);
  expect_grey(down(flat, 0.f, 0.f).total(), 0.f);
}

TEST_F(Whitted, GlassSplitsByFresnel) {
  json env = {{"name", "sky"}, {"type", "environment"}, {"radiance", {0.2, 0.2, 0.2}}};
  json glass =
      json::parse(R"({"nodes": {"g": {"type": "dielectric", "ior": 1.5, "color": [1, 0, 0]}}, "output": "g"})");
  auto s = load(json::array({env}), {{"floor", glass}});
  // Normal incidence: F = ((1.5 - 1) / 2.5)^2 = 0.04 reflected (white), the rest transmitted (red).
  effector::LightBreakdown b = down(s, 0.f, 0.f);
  EXPECT_NEAR(b.indirect_specular.r, 0.2f, 1e-5f);
  EXPECT_NEAR(b.indirect_specular.g, 0.2f * 0.04f, 1e-6f);
  // 60 degrees: the exact Fresnel reflectance of the physical half.
  b = down(s, 0.f, 0.f, nullptr, Vec3(std::sqrt(3.f), 1.f, 0.f));
  EXPECT_NEAR(b.indirect_specular.g, 0.2f * pbs::fresnel_dielectric(0.5f, 1.5f), 1e-5f);
}

TEST_F(Whitted, EmissiveTrianglesAreCentroidLights) {
  // A small downward-facing emitter 3 above the floor: E = Le A cos_l cos_i / r^2 at the centroid.
  geometry::MeshData m =
      plane_y(-0.1, 0.1, -0.1, 0.1, 3, R"({"nodes": {"e": {"type": "emission", "strength": 50}}, "output": "e"})");
  // plane_y faces +y; flip it to face the floor.
  std::swap(m.indices[1], m.indices[2]);
  std::swap(m.indices[4], m.indices[5]);
  for (size_t i = 1; i < m.normals.size(); i += 3) m.normals[i] = -1;
  geometry::write_geometry(dir_ / "lamp.nyg", m);
  auto s =
      load(json::array(), {{"floor", lambert(0.5)}}, json::array({json{{"name", "lamp"}, {"geometry", "lamp.nyg"}}}));
  effector::LightBreakdown b = down(s, 1.f, 0.f, nullptr, Vec3(1, 1, 1));
  double sum = 0;
  for (int t = 0; t < 2; ++t) {
    // Centroids of the two triangles (0 1 2) and (0 2 3) of the quad, area 0.02 each.
    Vec3 c = t == 0 ? Vec3(-0.1f + 0.2f / 3.f, 3, 0.1f / 3.f) : Vec3(0.1f / 3.f, 3, -0.1f + 0.2f / 3.f);
    Vec3 d = c - Vec3(1, 0, 0);
    float r2 = glm::dot(d, d), cos = d.y / std::sqrt(r2);
    sum += 0.5 / kPi * 50.0 * 0.02 * cos * cos / r2;
  }
  EXPECT_NEAR(b.direct_diffuse.r, sum, 1e-3 * sum);
}

TEST_F(Whitted, LightGroupsSplitTheLight) {
  auto s = [&] {
    geometry::write_geometry(dir_ / "plane.nyg", plane_y(-10, 10, -10, 10, 0, lambert_tree(0.5, 0.5, 0.5)));
    json j;
    j["camera"] = {{"position", {0, 5, 5}}, {"look_at", {0, 0, 0}}};
    j["lights"] = json::array({point("a", Vec3(0, 2, 0), 10.f), point("b", Vec3(3, 2, 0), 30.f),
                               json{{"name", "sky"}, {"type", "environment"}, {"radiance", 0.1}}});
    j["objects"] = json::array({json{{"geometry", "plane.nyg"}, {"material", "floor"}}});
    j["materials"] = {{"floor", lambert(0.5)}};
    j["light_groups"] = {{"left", {"a"}}, {"right", {"b"}}};
    return effector::load_effect_scene(scene::parse_scene(j, dir_ / "scene.json", dir_.path()));
  }();
  ASSERT_EQ(s.world->light_group_names, (std::vector<std::string>{"left", "right", "default"}));
  effector::LightBreakdown b = down(s, 0.f, 0.f);
  ASSERT_EQ(b.group_count, 3);
  expect_grey(b.group[0], 0.5f * kInvPi * 10.f / 4.f);
  float r2 = 9.f + 4.f;
  expect_grey(b.group[1], 0.5f * kInvPi * 30.f / r2 * (2.f / std::sqrt(r2)));
  expect_grey(b.group[2], 0.05f);  // the ambient term belongs to the environment's group
  expect_grey(b.group[0] + b.group[1] + b.group[2], luminance(b.total()), 1e-5f);
}

TEST_F(Whitted, EffectsRunAfterShading) {
  json toon = json::parse(R"({"nodes": {"d": {"type": "lambert", "color": 0.5},
      "t": {"type": "posterize", "input": "d", "levels": 2, "range": 0.2}}, "output": "t"})");
  auto s = load(json::array({point("key", Vec3(0, 2, 0), 10.f)}), {{"floor", toon}});
  Color L;
  effector::LightBreakdown b = down(s, 0.f, 0.f, &L);
  // Before the effect: 0.5/pi x 10/4 = 0.398 (the breakdown); after: posterised to the top level 0.2.
  expect_grey(b.direct_diffuse, 0.5f * kInvPi * 10.f / 4.f);
  expect_grey(L, 0.2f);
  L = Color(0.f);
  b = down(s, 6.f, 0.f, &L);  // far away, dim: the bottom level
  expect_grey(L, 0.f);
  EXPECT_TRUE(s.programs[0].has_effects());
}

TEST_F(Whitted, AmbientIsTheEnvironmentsMean) {
  json env = {{"name", "sky"}, {"type", "environment"}, {"radiance", {0.1, 0.2, 0.3}}};
  auto s = load(json::array({env}), {{"floor", lambert(0.5)}});
  effector::WhittedTracer t(*s.world, s.programs, settings_);
  EXPECT_EQ(t.ambient(), Color(0.1f, 0.2f, 0.3f));
  auto dark = load(json::array({point("key", Vec3(0, 2, 0), 1.f)}), {{"floor", lambert(0.5)}});
  EXPECT_EQ(effector::WhittedTracer(*dark.world, dark.programs, settings_).ambient(), Color(0.f));
}

// The whole path A render through the polatsk tasks: the same bits for any thread count and tile
// size, and the G-buffer the outline used equal to the film's own depth and id channels.
TEST_F(Whitted, RenderIsDeterministicAndItsGBufferIsTheFilms) {
  json mats = {{"floor", json::parse(R"({"nodes": {"d": {"type": "lambert", "color": 0.5},
                   "t": {"type": "toon_ramp", "input": "d"}, "o": {"type": "outline", "input": "t", "width": 2}}, "output": "o"})")}};
  geometry::write_geometry(dir_ / "ball.nyg", uv_sphere(0, 0.5, 0, 0.5, 12, 24, lambert_tree(0.7, 0.2, 0.2)));
  auto s = load(json::array({point("key", Vec3(1, 3, 1), 20.f), json{{"type", "environment"}, {"radiance", 0.05}}}),
                mats, json::array({json{{"name", "ball"}, {"geometry", "ball.nyg"}}}));
  auto render = [&](int threads, int tile, effector::GBuffer* g) {
    film::Film f(film::FilmLayout{8, 8, {}});
    effector::EffectOptions o;
    o.threads = threads;
    o.tile_size = tile;
    o.spp = 3;
    effector::EffectStats st = effector::render_effects(s, f, g, o, {});
    EXPECT_EQ(st.camera_samples, 8u * 8u * 3u);
    EXPECT_GT(st.rays, st.camera_samples);
    return f;
  };
  effector::GBuffer g;
  film::Film a = render(1, 8, &g), b = render(2, 32, nullptr);
  int ball = 0, outlined = 0;
  for (int y = 0; y < 8; ++y)
    for (int x = 0; x < 8; ++x) {
      EXPECT_EQ(a.beauty(x, y), b.beauty(x, y)) << x << "," << y;
      size_t i = g.index(x, y);
      EXPECT_EQ(g.object_id[i], a.object_id(x, y));
      EXPECT_EQ(g.material_id[i], a.material_id(x, y));
      if (std::isfinite(a.depth(x, y))) {
        EXPECT_NEAR(g.depth[i], a.depth(x, y), 1e-5f * a.depth(x, y));
      }
      ball += a.object_id(x, y) == 1;
      // Floor pixels next to the ball carry the floor's outline ink (black).
      outlined += a.object_id(x, y) == 0 && a.beauty(x, y) == Color(0.f);
    }
  EXPECT_GT(ball, 0);
  EXPECT_GT(outlined, 0);
}

TEST_F(Whitted, SplitGivesTheWorldThePhysicalPart) {
  json s;
  s["camera"] = {{"position", {0, 5, 5}}, {"look_at", {0, 0, 0}}};
  s["objects"] = json::array({json{{"geometry", "plane.nyg"}, {"material", "toon"}}});
  s["materials"] = json::parse(
      R"({"toon": {"nodes": {"d": {"type": "lambert"}, "t": {"type": "toon_ramp", "input": "d"}}, "output": "t"},
                                   "plain": {"nodes": {"d": {"type": "lambert"}}, "output": "d"}})");
  scene::SceneDesc d = scene::parse_scene(s, dir_ / "scene.json", dir_.path());
  auto graphs = effector::split_effect_materials(d);
  ASSERT_EQ(graphs.size(), 1u);
  EXPECT_EQ(graphs.at("toon").output, "t");
  EXPECT_EQ(d.materials.at("toon").tree, json::parse(R"({"nodes": {"d": {"type": "lambert"}}, "output": "d"})"));
  EXPECT_EQ(d.materials.at("plain").tree, s["materials"]["plain"]);
}

TEST(SampleOffsets, StartAtThePixelCentreAndStayInside) {
  EXPECT_EQ(effector::sample_offset(0), Vec2(0.5f));
  for (int i = 0; i < 64; ++i) {
    Vec2 o = effector::sample_offset(i);
    EXPECT_GE(o.x, 0.f);
    EXPECT_LT(o.x, 1.f);
    EXPECT_GE(o.y, 0.f);
    EXPECT_LT(o.y, 1.f);
  }
  // Low discrepancy: 16 samples put 4 into every quadrant of the pixel, within one.
  int q[4] = {0, 0, 0, 0};
  for (int i = 0; i < 16; ++i) {
    Vec2 o = effector::sample_offset(i);
    ++q[(o.x >= 0.5f) + 2 * (o.y >= 0.5f)];
  }
  for (int k : q) EXPECT_NEAR(k, 4, 1);
}

}  // namespace
}  // namespace nytr::test
