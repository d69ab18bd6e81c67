// `--list nodes`, `--describe NODE` and `--list integrators` print the registry's own text (STYLE.md:
// "--list and --describe NAME on the tools print the same text from the registry"), on stdout, with
// a clean stderr; unknown names are usage errors that list the valid ones.
#include <set>

#include "integrators/integrator.h"
#include "nytr_test.h"
#include "pbs/node.h"

namespace nytr::test {
namespace {

TEST(Registry, ListNodesPrintsTheRegistryText) {
  ToolRun r = render({"--list", "nodes"});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(r.err, "");
  EXPECT_EQ(r.out, pbs::list_nodes_text());
  // Every registry entry is listed, one line each, in the registry's order.
  size_t lines = 0, at = 0;
  for (char c : r.out) lines += c == '\n';
  EXPECT_EQ(lines, pbs::node_specs().size());
  for (const pbs::NodeSpec& s : pbs::node_specs()) {
    size_t line = ("\n" + r.out).find("\n" + s.type + " ");
    ASSERT_NE(line, std::string::npos) << s.type;
    EXPECT_GE(line, at) << s.type << " out of the registry's order";
    at = line;
  }
  // The spine (docs/CONVENTIONS.md) is among them.
  for (const char* type :
       {"constant", "image_texture", "lambert", "phong", "mirror", "dielectric", "emission", "add", "mix"})
    EXPECT_NE(pbs::find_node_spec(type), nullptr) << type;
}

TEST(Registry, DescribePhongPrintsItsParameters) {
  ToolRun r = render({"--describe", "phong"});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(r.err, "");
  EXPECT_EQ(r.out, pbs::describe_node_text("phong"));
  for (const char* p : {"diffuse", "specular", "exponent"}) EXPECT_NE(r.out.find(p), std::string::npos) << p;
}

TEST(Registry, DescribeEveryNode) {
  // Every registry entry: the tool prints its manual, which names the node, its kind and every
  // parameter with its type and default.
  ASSERT_GE(pbs::node_specs().size(), 43u);
  for (const pbs::NodeSpec& s : pbs::node_specs()) {
    ToolRun r = render({"--describe", s.type});
    EXPECT_EQ(r.code, 0) << s.type << ": " << r.err;
    EXPECT_EQ(r.err, "") << s.type;
    EXPECT_EQ(r.out, pbs::describe_node_text(s.type)) << s.type;
    EXPECT_EQ(r.out.rfind(s.type + " (" + pbs::to_string(s.kind) + " node", 0), 0u) << r.out;
    for (const pbs::ParamSpec& p : s.params)
      EXPECT_NE(r.out.find("  " + p.name + " (" + pbs::to_string(p.type) + ", "), std::string::npos)
          << s.type << "." << p.name << ":\n"
          << r.out;
  }
}

TEST(Registry, EveryEntryCarriesTheCompileStepOfItsKind) {
  // A texture node compiles through NodeSpec::texture, a light-integration node through
  // NodeSpec::closure; effector nodes have neither (modules/effector/nodes compiles them).
  std::set<std::string> types;
  for (const pbs::NodeSpec& s : pbs::node_specs()) {
    EXPECT_TRUE(types.insert(s.type).second) << "two entries for " << s.type;
    EXPECT_FALSE(s.doc.empty()) << s.type;
    switch (s.kind) {
      case pbs::NodeKind::texture:
        EXPECT_NE(s.texture, nullptr) << s.type;
        EXPECT_EQ(s.closure, nullptr) << s.type;
        EXPECT_EQ(s.output, pbs::SocketType::color) << s.type;
        break;
      case pbs::NodeKind::light_integration:
        EXPECT_EQ(s.texture, nullptr) << s.type;
        EXPECT_NE(s.closure, nullptr) << s.type;
        EXPECT_EQ(s.output, pbs::SocketType::closure) << s.type;
        break;
      case pbs::NodeKind::effector:
        EXPECT_EQ(s.texture, nullptr) << s.type;
        EXPECT_EQ(s.closure, nullptr) << s.type;
        break;
    }
    for (const pbs::ParamSpec& p : s.params) EXPECT_FALSE(p.doc.empty()) << s.type << "." << p.name;
  }
}

TEST(Registry, ListIntegratorsPrintsTheRegistry) {
  ToolRun r = render({"--list", "integrators"});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(r.err, "");
  const auto& reg = integrators::integrator_registry();
  ASSERT_FALSE(reg.empty());
  bool has_pt = false;
  size_t lines = 0;
  for (char c : r.out) lines += c == '\n';
  EXPECT_EQ(lines, reg.size());
  for (const auto& i : reg) {
    has_pt = has_pt || i.name == "pt";
    EXPECT_NE(r.out.find(i.name), std::string::npos) << i.name;
    EXPECT_NE(r.out.find(i.doc), std::string::npos) << i.doc;
  }
  EXPECT_TRUE(has_pt);
}

TEST(Registry, UnknownNamesAreUsageErrors) {
  ToolRun r = render({"--describe", "lamber"});
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("nytr-render: error: "), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("lamber"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("lambert"), std::string::npos) << "should list the valid types: " << r.err;
  EXPECT_EQ(r.out, "");
  r = render({"--list", "lights"});
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("nodes"), std::string::npos) << r.err;
  EXPECT_EQ(r.out, "");
}

}  // namespace
}  // namespace nytr::test
