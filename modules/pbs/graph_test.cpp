// Shade-tree graph rules (DESIGN.md §2) and their messages.
#include "pbs/graph.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <sstream>
#include <tuple>

#include "core/error.h"
#include "core/log.h"

using namespace nytr;
using namespace nytr::pbs;
using json = nlohmann::json;

namespace {

std::string error_of(const json& tree) {
  try {
    compile_material(tree, "m", "scene.json", "/materials/m", ".");
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

CompiledMaterial ok(const json& tree) { return compile_material(tree, "m", "scene.json", "/materials/m", "."); }

}  // namespace

TEST(Graph, CompilesLambert) {
  auto m = ok(json::parse(R"({"nodes": {"d": {"type": "lambert", "color": [0.2, 0.4, 0.6]}}, "output": "d"})"));
  ASSERT_EQ(m.terms.size(), 1u);
  EXPECT_EQ(m.terms[0].kind, ClosureTerm::Kind::lambert);
  EXPECT_FLOAT_EQ(m.terms[0].color.value.g, 0.4f);
  EXPECT_TRUE(m.has_bsdf());
  EXPECT_FALSE(m.has_emission());
}

TEST(Graph, AddAndMixDistribute) {
  auto m = ok(json::parse(R"({"nodes": {
      "a": {"type": "lambert", "color": 0.5},
      "b": {"type": "mirror"},
      "e": {"type": "emission", "color": [17, 12, 4]},
      "mx": {"type": "mix", "a": "a", "b": "b", "factor": 0.25},
      "out": {"type": "add", "a": "mx", "b": "e"}}, "output": "out"})"));
  ASSERT_EQ(m.terms.size(), 3u);
  EXPECT_FLOAT_EQ(m.terms[0].weight.r, 0.75f);
  EXPECT_FLOAT_EQ(m.terms[1].weight.r, 0.25f);
  EXPECT_TRUE(m.has_emission());
  ShadingPoint sp;
  EXPECT_FLOAT_EQ(m.emission(sp, true).r, 17.f);
  EXPECT_FLOAT_EQ(m.emission(sp, false).r, 0.f);  // front face only
  EXPECT_NEAR(m.average_emission().g, 12.f, 1e-5f);
  BSDF b(Frame(), Vec3(0, 0, 1));
  m.build_bsdf(sp, b);
  EXPECT_EQ(b.lobe_count(), 2);
  EXPECT_NEAR(b.albedo().r, 0.75f * 0.5f + 0.25f, 1e-6f);
}

TEST(Graph, PhongIsRenormalisedWhenItWouldCreateEnergy) {
  auto m = ok(json::parse(
      R"({"nodes": {"p": {"type": "phong", "diffuse": 0.8, "specular": 0.6, "exponent": 10}}, "output": "p"})"));
  BSDF b(Frame(), Vec3(0, 0, 1));
  m.build_bsdf(ShadingPoint{}, b);
  EXPECT_NEAR(b.albedo().r, 1.f, 1e-6f);
}

TEST(Graph, UnknownTypeListsValidOnes) {
  std::string e = error_of(json::parse(R"({"nodes": {"x": {"type": "lamberd"}}, "output": "x"})"));
  EXPECT_NE(e.find("scene.json:/materials/m/nodes/x/type"), std::string::npos) << e;
  EXPECT_NE(e.find("unknown node type 'lamberd'"), std::string::npos) << e;
  EXPECT_NE(e.find("lambert, phong"), std::string::npos) << e;
}

TEST(Graph, CycleNamesTheNodes) {
  std::string e = error_of(json::parse(R"({"nodes": {
      "a": {"type": "add", "a": "b", "b": "c"},
      "b": {"type": "add", "a": "a", "b": "c"},
      "c": {"type": "lambert"}}, "output": "a"})"));
  EXPECT_NE(e.find("cycle in the shade tree: a -> b -> a"), std::string::npos) << e;
}

TEST(Graph, IlluminationIntoReflectanceIsAnError) {
  std::string e = error_of(json::parse(R"({"nodes": {
      "paint": {"type": "lambert"},
      "bad": {"type": "lambert", "color": "paint"}}, "output": "bad"})"));
  EXPECT_NE(e.find("illumination fed back into reflectance"), std::string::npos) << e;
  EXPECT_NE(e.find("paint -> bad"), std::string::npos) << e;
  EXPECT_NE(e.find("/materials/m/nodes/bad/color"), std::string::npos) << e;
}

TEST(Graph, TextureIntoClosureSocketIsAnError) {
  std::string e = error_of(json::parse(R"({"nodes": {
      "t": {"type": "constant", "value": 0.5},
      "s": {"type": "add", "a": "t", "b": "t"}}, "output": "s"})"));
  EXPECT_NE(e.find("needs a light-integration result"), std::string::npos) << e;
}

TEST(Graph, OtherRules) {
  EXPECT_NE(error_of(json::parse(R"({"nodes": {"t": {"type": "constant", "value": 1}}, "output": "t"})"))
                .find("is a texture node"),
            std::string::npos);
  EXPECT_NE(error_of(json::parse(R"({"nodes": {"a": {"type": "lambert"}}, "output": "zz"})"))
                .find("output node 'zz' does not exist"),
            std::string::npos);
  EXPECT_NE(error_of(json::parse(R"({"nodes": {"a": {"type": "add", "a": "q", "b": "q"}}, "output": "a"})"))
                .find("unknown node 'q'"),
            std::string::npos);
  EXPECT_NE(error_of(json::parse(R"({"nodes": {"a": {"type": "lambert", "color": "x y"}}, "output": "a"})"))
                .find("unknown node"),
            std::string::npos);
  EXPECT_NE(error_of(json::parse(R"({"nodes": {"a": {"type": "lambert", "color": [1, 2]}}, "output": "a"})"))
                .find("expected a number, [r, g, b]"),
            std::string::npos);
  EXPECT_NE(error_of(json::parse(R"({"nodes": {"a": {"type": "add", "a": 1, "b": 2}}, "output": "a"})"))
                .find("a constant cannot be"),
            std::string::npos);
  EXPECT_NE(
      error_of(json::parse(R"({"nodes": {"a": {"type": "dielectric", "ior": -1}}, "output": "a"})")).find("outside"),
      std::string::npos);
  EXPECT_NE(error_of(json::parse(R"({"output": "a"})")).find("/materials/m/nodes"), std::string::npos);
  EXPECT_NE(
      error_of(
          json::parse(
              R"({"nodes": {"i": {"type": "image_texture", "file": "/no/such.png"}, "a": {"type": "lambert", "color": "i"}}, "output": "a"})"))
          .find("cannot read texture"),
      std::string::npos);
}

TEST(Graph, UnknownParameterWarns) {
  int before = log::warning_count();
  ok(json::parse(R"({"nodes": {"a": {"type": "lambert", "colour": 0.3}}, "output": "a"})"));
  EXPECT_EQ(log::warning_count(), before + 1);
}

TEST(Graph, SplitByKind) {
  json tree = json::parse(R"({"nodes": {
      "t": {"type": "constant", "value": 0.5},
      "a": {"type": "lambert", "color": "t"},
      "b": {"type": "mirror"},
      "m": {"type": "mix", "a": "a", "b": "b", "factor": "t"}}, "output": "m"})");
  Graph g = Graph::parse(tree, "m", "f", "", ".");
  auto li = g.reachable(NodeKind::light_integration);
  auto tx = g.reachable(NodeKind::texture);
  EXPECT_EQ(li.size(), 3u);
  EXPECT_EQ(tx.size(), 1u);
  EXPECT_TRUE(g.reachable(NodeKind::effector).empty());
}

TEST(Registry, ListAndDescribeComeFromTheRegistry) {
  std::string list = list_nodes_text();
  for (const NodeSpec& s : node_specs()) EXPECT_NE(list.find(s.type), std::string::npos);
  std::string d = describe_node_text("phong");
  EXPECT_NE(d.find("exponent"), std::string::npos);
  EXPECT_NE(d.find("Lafortune"), std::string::npos);
  EXPECT_THROW(describe_node_text("nope"), UsageError);
}

TEST(Registry, ListCutsDescriptionsAtTheSentenceEnd) {
  EXPECT_EQ(first_sentence("Rough glass: GGX microfacets (Walter et al. 2007) with Fresnel. Second sentence."),
            "Rough glass: GGX microfacets (Walter et al. 2007) with Fresnel.");
  EXPECT_EQ(first_sentence("Rim light: with f = 1 - |N . wo| at grazing angles, e.g. silhouettes. More."),
            "Rim light: with f = 1 - |N . wo| at grazing angles, e.g. silhouettes.");
  EXPECT_EQ(first_sentence("Weights (a. b. C.) and 0.5 steps. Next"), "Weights (a. b. C.) and 0.5 steps.");
  EXPECT_EQ(first_sentence("No stop at all"), "No stop at all");
  EXPECT_EQ(first_sentence("Ends here."), "Ends here.");
  // The registry's own texts: no line of the list ends inside a bracket or after "et al.".
  std::istringstream list(list_nodes_text());
  std::string line;
  int lines = 0;
  while (std::getline(list, line)) {
    ++lines;
    EXPECT_EQ(std::count(line.begin(), line.end(), '('), std::count(line.begin(), line.end(), ')')) << line;
    EXPECT_EQ(std::count(line.begin(), line.end(), '|') % 2, 0) << line;
    EXPECT_FALSE(line.size() >= 6 && line.substr(line.size() - 6) == "et al.") << line;
  }
  EXPECT_EQ(lines, int(node_specs().size()));
}

TEST(Graph, CompilesMetalsGlassAndLafortune) {
  auto m = ok(json::parse(R"({"nodes": {
      "au": {"type": "conductor", "preset": "gold"},
      "cu": {"type": "rough_conductor", "preset": "custom", "eta": [0.2, 0.9, 1.1], "k": [3.9, 2.4, 2.1], "roughness": 0.5},
      "g": {"type": "rough_dielectric", "ior": 1.33, "alpha": 0.2},
      "l": {"type": "lafortune", "diffuse": 0.2, "specular": 0.3, "lobes": [[-1, -1, 1, 20], [0.5, 0.5, 0.5, 4, 0.5]]},
      "a1": {"type": "add", "a": "au", "b": "cu"}, "a2": {"type": "add", "a": "g", "b": "l"},
      "out": {"type": "add", "a": "a1", "b": "a2"}}, "output": "out"})"));
  ASSERT_EQ(m.terms.size(), 4u);
  EXPECT_EQ(m.terms[0].kind, ClosureTerm::Kind::conductor);
  EXPECT_NEAR(m.terms[0].eta.value.r, 0.1431f, 1e-4f);
  EXPECT_NEAR(m.terms[1].scalar.value.r, 0.5f, 1e-6f);  // a roughness: alpha = roughness²
  EXPECT_TRUE(m.terms[1].alpha_from_roughness);
  EXPECT_NEAR(m.terms[2].scalar.value.r, 0.2f, 1e-6f);  // alpha given directly
  EXPECT_FALSE(m.terms[2].alpha_from_roughness);
  ASSERT_EQ(m.lafortune_terms.size(), 1u);
  EXPECT_EQ(m.lafortune_terms[0].count, 2u);
  EXPECT_NEAR(m.lafortune_terms[0].t[1].rho, 0.5f * 6.f * kInv2Pi, 1e-6f);
  ShadingPoint sp;
  sp.N = Vec3(0, 0, 1);
  BSDF b(Frame(), Vec3(0, 0, 1));
  m.build_bsdf(sp, b);
  EXPECT_EQ(b.lobe_count(), 4);
  EXPECT_TRUE(b.flags() & kSpecular);
  EXPECT_TRUE(b.flags() & kTransmission);
  ViewResponse v = m.view_response(sp);
  EXPECT_GT(v.reflection.r, 0.9f);
  EXPECT_NEAR(v.ior, 1.33f, 1e-6f);
}

TEST(Graph, MetalAndLobeErrors) {
  EXPECT_NE(error_of(json::parse(R"({"nodes": {"m": {"type": "conductor", "preset": "mithril"}}, "output": "m"})"))
                .find("unknown conductor preset 'mithril'; valid: gold, silver, copper, aluminium, perfect, custom"),
            std::string::npos);
  EXPECT_NE(error_of(json::parse(R"({"nodes": {"m": {"type": "lafortune", "lobes": [[1, 2, 3]]}}, "output": "m"})"))
                .find("/materials/m/nodes/m/lobes/0"),
            std::string::npos);
  EXPECT_NE(error_of(json::parse(R"({"nodes": {"m": {"type": "rough_conductor", "roughness": 2}}, "output": "m"})"))
                .find("outside [0"),
            std::string::npos);
}

namespace {

// A chain of `count` nodes of `type` (each reading the one before through `param`) under a lambert
// output, as a scene or a .nyg material could hold it.
json chain(const std::string& type, const std::string& param, int count, bool closure) {
  json nodes = json::object();
  nodes["n0"] = closure ? json{{"type", "lambert"}} : json{{"type", "uv"}};
  for (int i = 1; i < count; ++i) {
    json& n = nodes["n" + std::to_string(i)];
    n = {{"type", type}, {param, "n" + std::to_string(i - 1)}};
    if (closure) n["b"] = "n0";  // add and mix need both closures
  }
  if (closure) return {{"nodes", nodes}, {"output", "n" + std::to_string(count - 1)}};
  nodes["out"] = {{"type", "lambert"}, {"color", "n" + std::to_string(count - 1)}};
  return {{"nodes", nodes}, {"output", "out"}};
}

}  // namespace

TEST(Graph, TenThousandNodeChainsAreRefusedNamingTheMaterial) {
  // Issue 16: a tree's depth is the user's; the builder must neither recurse over it nor crash.
  for (const auto& [type, param, closure] :
       {std::tuple{"mix", "a", true}, std::tuple{"math", "a", false}, std::tuple{"add", "a", true}}) {
    json tree = chain(type, param, 10000, closure);
    try {
      compile_material(tree, "deep", "model.nyg", "/materials/deep", ".");
      ADD_FAILURE() << type << ": a 10000-node chain compiled";
    } catch (const InputError& e) {
      std::string msg = e.what();
      EXPECT_NE(msg.find("model.nyg"), std::string::npos) << msg;
      EXPECT_NE(msg.find("material 'deep'"), std::string::npos) << msg;
      EXPECT_NE(msg.find("/materials/deep/nodes/n"), std::string::npos) << msg;
      EXPECT_NE(msg.find("more than 256 nodes deep"), std::string::npos) << msg;
    }
  }
}

TEST(Graph, DepthLimitIsExactlyKMaxDepth) {
  // uv, then math nodes, then the lambert output: a chain of `count` + 1 nodes.
  auto parse = [](int count) {
    return Graph::parse(chain("math", "a", count, false), "m", "scene.json", "/materials/m", ".");
  };
  EXPECT_NO_THROW(parse(Graph::kMaxDepth - 1));
  EXPECT_THROW(parse(Graph::kMaxDepth), InputError);
}

TEST(Graph, ACycleInALongChainIsStillNamed) {
  json tree = chain("math", "a", 200, false);
  tree["nodes"]["n0"] = {{"type", "math"}, {"a", "n199"}};
  std::string e = error_of(tree);
  EXPECT_NE(e.find("cycle in the shade tree"), std::string::npos) << e;
  EXPECT_NE(e.find("cycle in the shade tree: n0 -> n199 -> n198 -> "), std::string::npos) << e;
  EXPECT_NE(e.find(" -> n2 -> n1 -> n0"), std::string::npos) << e;
}
