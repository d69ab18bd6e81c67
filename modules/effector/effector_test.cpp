// Effect nodes against their definitions (modules/pbs/registry_effector.cpp) on constructed inputs,
// the light breakdown, effect compilation and its errors, and image-space outlines.
#include <gtest/gtest.h>

#include <cmath>

#include "core/error.h"
#include "effector/breakdown.h"
#include "effector/cached.h"
#include "effector/effects.h"
#include "effector/nodes/nodes.h"
#include "effector/outline.h"
#include "film/film.h"
#include "pbs/graph.h"

namespace nytr::effector {
namespace {

using json = nlohmann::json;

void expect_color(const Color& a, const Color& b, float tol = 1e-6f) {
  EXPECT_NEAR(a.r, b.r, tol);
  EXPECT_NEAR(a.g, b.g, tol);
  EXPECT_NEAR(a.b, b.b, tol);
}

TEST(Breakdown, PartsAndShadowTerm) {
  LightBreakdown b;
  b.direct_diffuse = Color(0.1f);
  b.direct_specular = Color(0.2f);
  b.indirect_diffuse = Color(0.3f);
  b.indirect_specular = Color(0.4f);
  b.emission = Color(0.5f);
  b.unshadowed_direct = Color(1.2f);
  expect_color(b.direct(), Color(0.3f));
  expect_color(b.indirect(), Color(0.7f));
  expect_color(b.diffuse(), Color(0.4f));
  expect_color(b.specular(), Color(0.6f));
  expect_color(b.total(), Color(1.5f));
  EXPECT_NEAR(b.shadow_term(), 0.75f, 1e-6f);
  LightBreakdown none;
  EXPECT_EQ(none.shadow_term(), 0.f);
  LightBreakdown sum;
  sum.add_scaled(b, Color(2.f));
  expect_color(sum.total(), Color(3.f));
  expect_color(sum.unshadowed_direct, Color(2.4f));
}

TEST(Breakdown, ComponentsParseAndSelect) {
  std::vector<std::string> groups = {"key", "fill"};
  Component c;
  std::string err;
  LightBreakdown b;
  b.direct_diffuse = Color(1, 0, 0);
  b.direct_specular = Color(0, 1, 0);
  b.indirect_diffuse = Color(0, 0, 1);
  b.indirect_specular = Color(1, 1, 0);
  b.emission = Color(0, 1, 1);
  b.group_count = 2;
  b.group[1] = Color(0.25f);
  Color in(7.f);
  ASSERT_TRUE(Component::parse("total", groups, &c, &err));
  expect_color(c.select(in, b), in);
  ASSERT_TRUE(Component::parse("direct", groups, &c, &err));
  expect_color(c.select(in, b), Color(1, 1, 0));
  ASSERT_TRUE(Component::parse("indirect", groups, &c, &err));
  expect_color(c.select(in, b), Color(1, 1, 1));
  ASSERT_TRUE(Component::parse("diffuse", groups, &c, &err));
  expect_color(c.select(in, b), Color(1, 0, 1));
  ASSERT_TRUE(Component::parse("specular", groups, &c, &err));
  expect_color(c.select(in, b), Color(1, 2, 0));
  ASSERT_TRUE(Component::parse("indirect_specular", groups, &c, &err));
  expect_color(c.select(in, b), Color(1, 1, 0));
  ASSERT_TRUE(Component::parse("emission", groups, &c, &err));
  expect_color(c.select(in, b), Color(0, 1, 1));
  ASSERT_TRUE(Component::parse("group:fill", groups, &c, &err));
  EXPECT_EQ(c.group, 1);
  expect_color(c.select(in, b), Color(0.25f));
  EXPECT_FALSE(Component::parse("group:rim", groups, &c, &err));
  EXPECT_NE(err.find("key, fill"), std::string::npos) << err;
  EXPECT_FALSE(Component::parse("warmth", groups, &c, &err));
  EXPECT_NE(err.find("direct_diffuse"), std::string::npos) << err;
  EXPECT_NE(component_names().find("group:NAME"), std::string::npos);
}

TEST(Effects, ToonLevelHardAndSoft) {
  // 3 bands, hard: level = number of band edges (t x 3 = 1, 2) at or below t x 3.
  EXPECT_EQ(toon_level(0.2f, 3, 0.f), 0.f);
  EXPECT_EQ(toon_level(0.34f, 3, 0.f), 1.f);
  EXPECT_EQ(toon_level(0.66f, 3, 0.f), 1.f);
  EXPECT_EQ(toon_level(0.67f, 3, 0.f), 2.f);
  EXPECT_EQ(toon_level(1.f, 3, 0.f), 2.f);
  // Soft edges: halfway up the smoothstep exactly at an edge, flat away from edges.
  EXPECT_NEAR(toon_level(1.f / 3.f, 3, 0.5f), 0.5f, 1e-5f);
  EXPECT_NEAR(toon_level(0.5f, 3, 0.5f), 1.f, 1e-6f);
  // smoothstep(-0.25, 0.25, 0.125) = 0.84375 above the edge at x = 1.
  EXPECT_NEAR(toon_level((1.f + 0.125f) / 3.f, 3, 0.5f), 0.84375f, 1e-4f);
}

TEST(Effects, ToonRampColoursFromTheRamp) {
  ToonParams tp;
  tp.bands = 3;
  tp.dark = Color(0.2f, 0.2f, 0.4f);
  tp.light = Color(1.f);
  Color albedo(0.5f, 0.25f, 0.5f);
  // Lightness t = Y(p) / Y(albedo) = 0.5: middle band, ramp value halfway between dark and light.
  Color mid = toon_ramp(albedo * 0.5f, albedo, tp);
  expect_color(mid, albedo * Color(0.6f, 0.6f, 0.7f));
  expect_color(toon_ramp(albedo * 0.1f, albedo, tp), albedo * tp.dark);
  expect_color(toon_ramp(albedo * 3.f, albedo, tp), albedo);  // clamped to the top band
  // range scales what reaches the top band and the output.
  tp.range = 2.f;
  expect_color(toon_ramp(albedo * 1.0f, albedo, tp), albedo * 2.f * Color(0.6f, 0.6f, 0.7f));
  // Black albedo counts as white.
  tp.range = 1.f;
  expect_color(toon_ramp(Color(0.9f), Color(0.f), tp), Color(1.f));
  tp.bands = 1;
  expect_color(toon_ramp(Color(0.01f), albedo, tp), albedo);
}

TEST(Effects, Posterize) {
  expect_color(posterize(Color(0.3f, 0.2f, 0.9f), 3, 1.f), Color(0.5f, 0.f, 1.f));
  expect_color(posterize(Color(0.6f, 1.9f, -1.f), 2, 2.f), Color(0.f, 2.f, 0.f));
}

TEST(Effects, ShadowEmphasis) {
  Color p(0.4f, 0.6f, 0.8f), c(0.5f, 0.5f, 1.f);
  expect_color(shadow_emphasis(p, 0.f, c, 1.f), p);
  expect_color(shadow_emphasis(p, 1.f, c, 1.f), p * c);
  expect_color(shadow_emphasis(p, 1.f, c, 0.5f), p * Color(0.75f, 0.75f, 1.f));
  expect_color(shadow_emphasis(p, 0.5f, c, 1.f), p * Color(0.75f, 0.75f, 1.f));
}

TEST(Effects, RimLight) {
  Vec3 N(0, 0, 1);
  expect_color(rim_light(N, N, Color(1.f), 0.3f, 2.f), Color(0.f));
  expect_color(rim_light(N, Vec3(1, 0, 0), Color(1, 0.5f, 0), 0.3f, 2.f), Color(2, 1, 0));
  // f = 1 - cos = 0.85: smoothstep(0.7, 1, 0.85) = 0.5.
  float c = 0.15f, s = std::sqrt(1.f - c * c);
  expect_color(rim_light(N, Vec3(s, 0, c), Color(1.f), 0.3f, 1.f), Color(0.5f), 1e-5f);
}

TEST(Effects, BlendModes) {
  Color p(0.25f, 0.5f, 0.75f), c(0.5f, 0.5f, 0.5f);
  expect_color(multiply(p, c, 1.f), p * 0.5f);
  expect_color(multiply(p, c, 0.5f), p * 0.75f);
  expect_color(screen(p, c, 1.f), Color(0.625f, 0.75f, 0.875f));
  // Overlay with 0.5 is the identity; with 1 it brightens the light half, with 0 darkens the dark.
  expect_color(overlay(p, c, 1.f), p);
  expect_color(overlay(p, Color(1.f), 1.f), Color(0.5f, 1.f, 1.f));
  expect_color(overlay(p, Color(0.f), 1.f), Color(0.f, 0.f, 0.5f));
  Color t = tint(p, Color(1.f, 0.f, 0.f), 1.f);
  EXPECT_NEAR(luminance(t), luminance(p), 1e-6f);
  EXPECT_EQ(t.g, 0.f);
  expect_color(tint(p, Color(0.f), 1.f), p);
  expect_color(tint(p, Color(1.f, 0.f, 0.f), 0.f), p);
}

// Fraction of ink over a fine grid of film positions.
template <class F>
double ink_fraction(F ink) {
  int n = 0, k = 0;
  for (float y = 0.05f; y < 120.f; y += 0.1f)
    for (float x = 0.05f; x < 120.f; x += 0.7f, ++n) k += ink(Vec2(x, y)) > 0.f;
  return double(k) / n;
}

TEST(Effects, HatchingLinesFollowTheDefinition) {
  // Angle 0: horizontal lines through y = 0, 10, 20, ... each d x spacing wide.
  EXPECT_EQ(hatching_ink(Vec2(3.f, 0.5f), 0.2f, 10.f, 0.f, false), 1.f);
  EXPECT_EQ(hatching_ink(Vec2(3.f, 1.5f), 0.2f, 10.f, 0.f, false), 0.f);
  EXPECT_EQ(hatching_ink(Vec2(3.f, 9.2f), 0.2f, 10.f, 0.f, false), 1.f);
  EXPECT_EQ(hatching_ink(Vec2(3.f, 5.f), 0.f, 10.f, 0.f, false), 0.f);
  // Cross-hatching: the second family (vertical lines at x = 0, 10, ...) only above d = 0.5.
  EXPECT_EQ(hatching_ink(Vec2(0.5f, 5.f), 0.5f, 10.f, 0.f, true), 0.f);
  EXPECT_EQ(hatching_ink(Vec2(0.5f, 5.f), 0.75f, 10.f, 0.f, true), 1.f);
  // Ink covers d of the paper for single hatching, at any angle.
  for (float d : {0.1f, 0.4f, 0.8f})
    EXPECT_NEAR(ink_fraction([&](Vec2 f) { return hatching_ink(f, d, 6.f, 30.f, false); }), d, 0.02);
  // Cross: 1 - (1 - w1)(1 - w2) for line widths w1 = 0.5, w2 = 0.3 (independent directions).
  EXPECT_NEAR(ink_fraction([&](Vec2 f) { return hatching_ink(f, 0.8f, 6.f, 45.f, true); }), 0.65, 0.02);
}

TEST(Effects, HalftoneDotsCoverTheDarkness) {
  for (float d : {0.05f, 0.3f, 0.6f})
    EXPECT_NEAR(ink_fraction([&](Vec2 f) { return halftone_ink(f, d, 8.f, 15.f); }), d, 0.02);
  // Angle 0: a dot is centred on (4, -4)... in y-up coordinates, i.e. film (4, 4) for cell 8.
  EXPECT_EQ(halftone_ink(Vec2(4.f, 4.f), 0.1f, 8.f, 0.f), 1.f);
  EXPECT_EQ(halftone_ink(Vec2(0.2f, 0.2f), 0.1f, 8.f, 0.f), 0.f);
  EXPECT_NEAR(darkness(Color(0.5f), 2.f), 0.75f, 1e-6f);
}

// ---- compilation ----------------------------------------------------------------------------------

pbs::Graph parse(const std::string& text) {
  return pbs::Graph::parse(json::parse(text), "m", "scene.json", "/materials/m", ".");
}

TEST(EffectProgram, CompilesAChainAndEvaluatesIt) {
  pbs::Graph g = parse(R"({"nodes": {
      "paint": {"type": "phong", "diffuse": [0.6, 0.3, 0.2], "specular": 0.1, "exponent": 20},
      "toon": {"type": "toon_ramp", "input": "paint", "component": "diffuse", "bands": 2, "dark": 0.25},
      "boost": {"type": "indirect_boost", "input": "toon", "factor": 3},
      "ink": {"type": "outline", "input": "boost", "width": 2, "color": [0, 0, 1]}},
      "output": "ink"})");
  pbs::TextureFiles images;
  EffectProgram p = compile_effects(g, {}, images);
  ASSERT_EQ(p.roots.size(), 1u);
  EXPECT_EQ(p.root_names[0], "paint");
  ASSERT_EQ(p.nodes.size(), 2u);
  EXPECT_EQ(p.nodes[0].type, EffectType::toon_ramp);
  EXPECT_EQ(p.nodes[1].input_node, 0);
  ASSERT_TRUE(p.outline.has_value());
  EXPECT_EQ(p.outline->width, 2.f);
  expect_color(p.outline->color, Color(0, 0, 1));
  EXPECT_TRUE(p.has_effects());

  LightBreakdown b;
  b.albedo = Color(0.6f, 0.3f, 0.2f);
  b.direct_diffuse = b.albedo * 0.2f;  // lightness 0.2: the dark band
  b.direct_specular = Color(0.05f);
  b.indirect_diffuse = b.albedo * 0.1f;
  b.indirect_specular = Color(0.01f);
  EffectPoint pt;
  Color out = p.evaluate({b}, pt);
  // toon replaces the diffuse part (lightness 0.3 -> band 0: albedo x dark); boost triples the
  // indirect part of the light beneath.
  Color after_toon = b.total() - b.diffuse() + b.albedo * 0.25f;
  Color expected = after_toon - b.indirect() + 3.f * b.indirect();
  expect_color(out, expected, 1e-6f);
}

TEST(EffectProgram, TextureColourGoesThroughThePhysicalTextures) {
  pbs::Graph g = parse(R"({"nodes": {
      "c": {"type": "uv"},
      "d": {"type": "lambert", "color": 0.5},
      "m": {"type": "multiply", "input": "d", "color": "c"}}, "output": "m"})");
  pbs::TextureFiles images;
  EffectProgram p = compile_effects(g, {}, images);
  ASSERT_FALSE(p.textures.empty());
  EXPECT_GE(p.nodes[0].color.reg, 0);
  LightBreakdown b;
  b.direct_diffuse = Color(0.8f);
  EffectPoint pt;
  pt.sp.uv = Vec2(0.5f, 0.25f);
  expect_color(p.evaluate({b}, pt), Color(0.4f, 0.2f, 0.f));
  pt.sp.uv = Vec2(1.f, 0.75f);
  expect_color(p.evaluate({b}, pt), Color(0.8f, 0.6f, 0.f));
}

TEST(EffectProgram, PlainMaterialIsItsTotal) {
  pbs::TextureFiles images;
  pbs::CompiledMaterial m =
      pbs::compile_material(json::parse(R"({"nodes": {"d": {"type": "lambert"}}, "output": "d"})"), "d", "s.json",
                            "/materials/d", ".", images);
  EffectProgram p = EffectProgram::plain(m);
  EXPECT_FALSE(p.has_effects());
  LightBreakdown b;
  b.direct_diffuse = Color(0.3f);
  b.emission = Color(0.1f);
  expect_color(p.evaluate({b}, EffectPoint{}), Color(0.4f));
  EXPECT_EQ(p.roots[0].get(), &m);
}

TEST(EffectProgram, RimAndShadowEmphasisUseThePoint) {
  pbs::Graph g = parse(R"({"nodes": {
      "d": {"type": "lambert", "color": 0.5},
      "s": {"type": "shadow_emphasis", "input": "d", "color": 0.5},
      "r": {"type": "rim", "input": "s", "color": [1, 0, 0], "width": 0.5, "intensity": 2}}, "output": "r"})");
  pbs::TextureFiles images;
  EffectProgram p = compile_effects(g, {}, images);
  LightBreakdown b;
  b.direct_diffuse = Color(0.25f);
  b.unshadowed_direct = Color(1.f);  // shadow term 0.75
  b.indirect_diffuse = Color(0.25f);
  EffectPoint pt;
  pt.sp.N = Vec3(0, 0, 1);
  pt.wo = Vec3(0, 0, 1);  // facing: no rim
  expect_color(p.evaluate({b}, pt), Color(0.5f) * (1.f - 0.75f * 0.5f));
  pt.wo = Vec3(1, 0, 0);  // grazing: full rim
  expect_color(p.evaluate({b}, pt), Color(0.5f) * 0.625f + Color(2, 0, 0));
}

TEST(EffectProgram, ScreenSpaceNodesReadTheFilmPosition) {
  pbs::Graph g = parse(R"({"nodes": {
      "d": {"type": "lambert", "color": 0.5},
      "h": {"type": "hatching", "input": "d", "spacing": 10, "angle": 0, "cross": false, "color": [1, 0, 0]}}, "output": "h"})");
  pbs::TextureFiles images;
  EffectProgram p = compile_effects(g, {}, images);
  LightBreakdown b;
  b.direct_diffuse = Color(0.5f);  // darkness 0.5: lines 5 px wide
  EffectPoint pt;
  pt.film = Vec2(3.f, 1.f);
  expect_color(p.evaluate({b}, pt), Color(1, 0, 0));
  pt.film = Vec2(3.f, 5.f);
  expect_color(p.evaluate({b}, pt), Color(0.5f));
}

void expect_input_error(const std::string& tree, const std::vector<std::string>& groups, const std::string& where,
                        const std::string& what) {
  try {
    pbs::TextureFiles images;
    compile_effects(parse(tree), groups, images);
    ADD_FAILURE() << "no error for " << tree;
  } catch (const InputError& e) {
    EXPECT_EQ(e.where(), where) << e.what();
    EXPECT_NE(std::string(e.what()).find(what), std::string::npos) << e.what();
  }
}

TEST(EffectProgram, Errors) {
  const std::string d = R"("d": {"type": "lambert"}, )";
  expect_input_error(R"({"nodes": {"t": {"type": "constant", "value": 3}, )" + d +
                         R"("p": {"type": "toon_ramp", "input": "d", "bands": "t"}}, "output": "p"})",
                     {}, "/materials/m/nodes/p/bands", "must be a constant number");
  expect_input_error(
      R"({"nodes": {)" + d + R"("p": {"type": "toon_ramp", "input": "d", "bands": 2.5}}, "output": "p"})", {},
      "/materials/m/nodes/p/bands", "expected an integer");
  expect_input_error(R"({"nodes": {)" + d + R"("p": {"type": "posterize", "input": "d", "levels": 1}}, "output": "p"})",
                     {}, "/materials/m/nodes/p/levels", "outside");
  expect_input_error(
      R"({"nodes": {)" + d + R"("p": {"type": "toon_ramp", "input": "d", "component": "group:sun"}}, "output": "p"})",
      {"key"}, "/materials/m/nodes/p/component", "unknown light group 'sun'");
  expect_input_error(
      R"({"nodes": {)" + d +
          R"("o": {"type": "outline", "input": "d"}, "t": {"type": "tint", "input": "o"}}, "output": "t"})",
      {}, "/materials/m/nodes/o", "must be the material's output");
  expect_input_error(R"({"nodes": {)" + d +
                         R"("t": {"type": "tint", "input": "d"}, "a": {"type": "add", "a": "t", "b": "d"},
                            "p": {"type": "posterize", "input": "a"}}, "output": "p"})",
                     {}, "/materials/m/nodes/a/a", "effect results may feed only effector nodes");
}

TEST(EffectProgram, WrongValueTypesAreRefusedAtParse) {
  // The graph validator checks effect parameters against the registry like any node's.
  EXPECT_THROW(
      parse(
          R"({"nodes": {"d": {"type": "lambert"}, "p": {"type": "toon_ramp", "input": "d", "bands": [1, 2]}}, "output": "p"})"),
      InputError);
  EXPECT_THROW(parse(R"({"nodes": {"d": {"type": "lambert"}, "p": {"type": "toon_ramp", "input": 3}}, "output": "p"})"),
               InputError);
  EXPECT_THROW(
      parse(
          R"({"nodes": {"d": {"type": "lambert"}, "p": {"type": "hatching", "input": "d", "cross": 1}}, "output": "p"})"),
      InputError);
  EXPECT_THROW(
      parse(R"({"nodes": {"d": {"type": "lambert"}, "p": {"type": "toonramp", "input": "d"}}, "output": "p"})"),
      InputError);
}

TEST(EffectProgram, PhysicalTreeKeepsTheRootsSubtree) {
  json tree = json::parse(R"({"nodes": {
      "tex": {"type": "constant", "value": 0.3}, "other": {"type": "constant", "value": 0.7},
      "d": {"type": "lambert", "color": "tex"},
      "m": {"type": "multiply", "input": "d", "color": "other"},
      "o": {"type": "outline", "input": "m"}}, "output": "o"})");
  pbs::Graph g = pbs::Graph::parse(tree, "m", "scene.json", "/materials/m", ".");
  json phys = physical_tree(g, tree);
  EXPECT_EQ(phys["output"], "d");
  EXPECT_EQ(phys["nodes"].size(), 2u);
  EXPECT_TRUE(phys["nodes"].contains("tex"));
  EXPECT_EQ(phys["nodes"]["d"], tree["nodes"]["d"]);
}

TEST(Cached, BreakdownFromFrameChannels) {
  // Every field from its own channel (values exact in half precision), groups mapped by index.
  film::EffectFrame f;
  f.width = 2;
  f.height = 1;
  f.has_breakdown = true;
  f.light_groups = {"fill", "key"};
  f.pixels.resize(2);
  f.groups.resize(2 * 2 * 3);
  float v = 1.f;
  auto put = [&](uint16_t* h) {
    for (int c = 0; c < 3; ++c, v += 1.f) h[c] = film::float_to_half(10.f * v);
  };
  for (int l = 0; l < 4; ++l) put(f.pixels[1].fx[l]);
  put(f.pixels[1].emission);
  put(f.pixels[1].fx[4]);
  put(f.pixels[1].fx[5]);
  put(&f.groups[(1 * 2 + 1) * 3]);  // key
  put(&f.groups[(1 * 2 + 0) * 3]);  // fill
  f.pixels[0].fx[1][0] = film::float_to_half(4.f);
  LightBreakdown b = breakdown_from_frame(f, 1, {1, 0});  // the scene's groups: key, fill
  expect_color(b.direct_diffuse, Color(10, 20, 30));
  expect_color(b.indirect_specular, Color(100, 110, 120));
  expect_color(b.emission, Color(130, 140, 150));
  expect_color(b.unshadowed_direct, Color(160, 170, 180));
  expect_color(b.albedo, Color(190, 200, 210));
  ASSERT_EQ(b.group_count, 2);
  expect_color(b.group[0], Color(220, 230, 240));
  expect_color(b.group[1], Color(250, 260, 270));
  EXPECT_EQ(breakdown_from_frame(f, 0, {}).direct_specular.r, 4.f);
  EXPECT_EQ(breakdown_from_frame(f, 0, {}).group_count, 0);
}

// ---- outlines ---------------------------------------------------------------------------------------

// An 8x6 image: columns 0-3 object 0 (material 0) at depth 2, columns 4-7 the background.
GBuffer half_and_half() {
  GBuffer g;
  g.resize(8, 6);
  for (int y = 0; y < 6; ++y)
    for (int x = 0; x < 4; ++x) {
      size_t i = g.index(x, y);
      g.depth[i] = 2.f;
      g.N[i] = Vec3(0, 0, 1);
      g.object_id[i] = 0;
      g.material_id[i] = 0;
    }
  return g;
}

TEST(Outline, SilhouetteCoverageIsWidthMinusDistance) {
  GBuffer g = half_and_half();
  OutlineParams p;
  p.width = 1.5f;
  BigVector<float> cov = outline_coverage(g, {&p});
  for (int y = 0; y < 6; ++y) {
    EXPECT_EQ(cov[g.index(3, y)], 1.f);   // edge pixel (D = 0)
    EXPECT_EQ(cov[g.index(2, y)], 0.5f);  // D = 1
    EXPECT_EQ(cov[g.index(1, y)], 0.f);
    EXPECT_EQ(cov[g.index(4, y)], 0.f);  // the background has no outline
  }
  // Without an outline on material 0 nothing is drawn.
  for (float c : outline_coverage(g, {nullptr})) EXPECT_EQ(c, 0.f);
}

// A silhouette pixel a little more or a little less than half covered by the object belongs to the
// object or to the background by its majority id; its ink follows the share, not the id (path C).
TEST(Outline, SilhouetteInkFollowsTheCoverageNotTheMajority) {
  OutlineParams p;
  p.width = 1.5f;
  std::vector<std::vector<float>> inner;  // the ink of columns 1 and 2, per share
  for (const float share : {0.55f, 0.45f}) {
    GBuffer g = half_and_half();
    std::vector<float> alpha(g.depth.size(), 0.f);
    for (int y = 0; y < 6; ++y) {
      for (int x = 0; x < 3; ++x) alpha[g.index(x, y)] = 1.f;
      alpha[g.index(3, y)] = share;
      if (share < 0.5f) g.object_id[g.index(3, y)] = g.material_id[g.index(3, y)] = 0xFFFFFFFFu;
    }
    const OutlineInk ink = outline_ink(g, alpha, {&p});
    for (int y = 0; y < 6; ++y) {
      EXPECT_FLOAT_EQ(ink.weight[g.index(3, y)], share) << share;
      EXPECT_FLOAT_EQ(ink.color[g.index(3, y)].r, 0.f);
      EXPECT_EQ(ink.weight[g.index(5, y)], 0.f);
    }
    inner.push_back({ink.weight[g.index(1, 3)], ink.weight[g.index(2, 3)]});
  }
  // The pixels further in: their distance to the silhouette moves with the coverage (0.1 pixel
  // here), not by the pixel the majority's flip moves the edge pixels (their ink changed by 0.5).
  EXPECT_NEAR(inner[0][0], 0.f, 1e-6f);
  EXPECT_NEAR(inner[1][0], 0.05f, 1e-6f);
  EXPECT_NEAR(inner[0][1], 0.95f, 1e-6f);
  EXPECT_NEAR(inner[1][1], 1.f, 1e-6f);
  // Between two surfaces the share comes from the depth and normal means: a pixel 30 % on a wall
  // at depth 4 facing +X, 70 % on a floor at depth 2 facing +Z.
  GBuffer g = half_and_half();
  for (int y = 0; y < 6; ++y)
    for (int x = 4; x < 8; ++x) {
      const size_t i = g.index(x, y);
      g.depth[i] = 4.f;
      g.N[i] = Vec3(1, 0, 0);
      g.object_id[i] = g.material_id[i] = 1;
    }
  const size_t m = g.index(3, 2);
  g.depth[m] = 0.7f * 2.f + 0.3f * 4.f;
  g.N[m] = 0.7f * Vec3(0, 0, 1) + 0.3f * Vec3(1, 0, 0);
  const std::vector<float> alpha(g.depth.size(), 1.f);
  EXPECT_NEAR(majority_share(g, alpha, m, g.index(4, 2), g.index(2, 2), g.index(5, 2)), 0.7f, 1e-5f);
  // Surfaces too alike to tell keep the majority's share.
  g.depth[g.index(5, 2)] = 2.05f;
  g.N[g.index(5, 2)] = Vec3(0, 0, 1);
  EXPECT_EQ(majority_share(g, alpha, m, g.index(4, 2), g.index(2, 2), g.index(5, 2)), 1.f);
}

TEST(Outline, DepthNormalAndIdEdges) {
  GBuffer g = half_and_half();
  OutlineParams p;
  p.width = 1.f;
  // Same object, a depth step of 10% above row 3: an edge for threshold 0.05, not for 0.2.
  for (int y = 0; y < 3; ++y)
    for (int x = 0; x < 4; ++x) g.depth[g.index(x, y)] = 2.2f;
  EXPECT_TRUE(is_edge_pair(g, g.index(1, 2), g.index(1, 3), p));
  p.depth = 0.2f;
  EXPECT_FALSE(is_edge_pair(g, g.index(1, 2), g.index(1, 3), p));
  // A crease: normals 60 degrees apart.
  g.N[g.index(0, 0)] = Vec3(std::sin(glm::radians(60.f)), 0, std::cos(glm::radians(60.f)));
  EXPECT_TRUE(is_edge_pair(g, g.index(0, 0), g.index(1, 0), p));
  p.normal_degrees = 70.f;
  EXPECT_FALSE(is_edge_pair(g, g.index(0, 0), g.index(1, 0), p));
  // Two objects at the same depth: an id edge only when ids is on.
  g.object_id[g.index(2, 5)] = 1;
  EXPECT_TRUE(is_edge_pair(g, g.index(1, 5), g.index(2, 5), p));
  p.ids = false;
  EXPECT_FALSE(is_edge_pair(g, g.index(1, 5), g.index(2, 5), p));
  // Silhouette against the background is still a depth edge without ids.
  EXPECT_TRUE(is_edge_pair(g, g.index(3, 4), g.index(4, 4), p));
  p.depth = 0.f;
  EXPECT_FALSE(is_edge_pair(g, g.index(3, 4), g.index(4, 4), p));
}

}  // namespace
}  // namespace nytr::effector

namespace nytr::effector {
namespace {

TEST(EffectNodes, EveryEffectorEntryHasItsCompileStep) {
  // The registry's effector entries (pbs/registry_effector.cpp) and the effector's compile steps
  // (effector/nodes/nodes.h) name the same nodes; the outline is compiled as the output instead.
  int effects = 0;
  for (const pbs::NodeSpec& s : pbs::node_specs()) {
    if (s.kind != pbs::NodeKind::effector) {
      EXPECT_EQ(effect_compile_fn(s.type), nullptr) << s.type;
      continue;
    }
    if (s.type == "outline") continue;
    EXPECT_NE(effect_compile_fn(s.type), nullptr) << s.type;
    ++effects;
  }
#define NYTR_COUNT_EFFECT(name) +1
  EXPECT_EQ(effects, 0 NYTR_EFFECT_NODES(NYTR_COUNT_EFFECT));
#undef NYTR_COUNT_EFFECT
  EXPECT_EQ(effect_compile_fn("no_such_node"), nullptr);
}

// The physical part of a tree (what a cached frame must share with the scene) is everything below
// the effect chain; a sub-DAG shared by many paths is expanded once, and a cycle of effect inputs
// (a hand-edited frame header) ends the walk instead of looping.
TEST(PhysicalPart, EffectChainDropsAndSharedSubDagIsWalkedOnce) {
  // 48 layers, each node naming the next twice: 2^48 paths from the root, 49 nodes.
  auto layer = [](int i) {
    std::string name = "t";
    name += std::to_string(i);
    return name;
  };
  json nodes = json::object();
  const int layers = 48;
  for (int i = 0; i < layers; ++i)
    nodes[layer(i)] = {{"type", "mix"}, {"a", layer(i + 1)}, {"b", layer(i + 1)}, {"factor", 0.5}};
  nodes[layer(layers)] = {{"type", "constant"}, {"value", 0.5}};
  nodes["paint"] = {{"type", "lambert"}, {"color", "t0"}};
  nodes["unused"] = {{"type", "lambert"}, {"color", 0.1}};
  json toon = {{"nodes", nodes}, {"output", "boost"}};
  toon["nodes"]["toon"] = {{"type", "toon_ramp"}, {"input", "paint"}, {"bands", 2}};
  toon["nodes"]["boost"] = {{"type", "indirect_boost"}, {"input", "toon"}, {"factor", 3}};
  json poster = {{"nodes", nodes}, {"output", "p"}};
  poster["nodes"]["p"] = {{"type", "posterize"}, {"input", "paint"}, {"levels", 4}};
  json a = physical_part(toon), b = physical_part(poster);
  EXPECT_EQ(a, b);
  EXPECT_EQ(a["output"], "paint");
  EXPECT_EQ(a["nodes"].size(), size_t(layers + 2));  // paint, t0 .. t48
  EXPECT_FALSE(a["nodes"].contains("unused"));
  EXPECT_FALSE(a["nodes"].contains("toon"));
}

TEST(PhysicalPart, ACycleOfEffectInputsEnds) {
  json tree = json::parse(R"({"nodes": {"p": {"type": "posterize", "input": "q"},
                                        "q": {"type": "posterize", "input": "p"}}, "output": "p"})");
  json part = physical_part(tree);
  EXPECT_EQ(part["output"], "q");  // the chain stops where it closes
  EXPECT_EQ(part["nodes"].size(), 2u);
  json self = json::parse(R"({"nodes": {"p": {"type": "posterize", "input": "p"}}, "output": "p"})");
  EXPECT_EQ(physical_part(self)["nodes"].size(), 1u);
  EXPECT_EQ(physical_part(json::parse("[1, 2]")), json::parse("[1, 2]"));
}

}  // namespace
}  // namespace nytr::effector
