// `--list nodes`, `--describe NODE` and `--list integrators` print the registry's own text (STYLE.md:
// "--list and --describe NAME on the tools print the same text from the registry"), on stdout, with
// a clean stderr; unknown names are usage errors that list the valid ones.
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
  // Every node type of the spine (docs/CONVENTIONS.md) is listed, one per line.
  for (const char* type :
       {"constant", "image_texture", "lambert", "phong", "mirror", "dielectric", "emission", "add", "mix"})
    EXPECT_TRUE(("\n" + r.out).find("\n" + std::string(type) + " ") != std::string::npos) << type;
}

TEST(Registry, DescribePhongPrintsItsParameters) {
  ToolRun r = render({"--describe", "phong"});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(r.err, "");
  EXPECT_EQ(r.out, pbs::describe_node_text("phong"));
  for (const char* p : {"diffuse", "specular", "exponent"}) EXPECT_NE(r.out.find(p), std::string::npos) << p;
}

TEST(Registry, DescribeEveryNode) {
  for (const char* type : {"constant", "image_texture", "lambert", "mirror", "dielectric", "emission", "add", "mix"}) {
    ToolRun r = render({"--describe", type});
    EXPECT_EQ(r.code, 0) << type << ": " << r.err;
    EXPECT_EQ(r.out, pbs::describe_node_text(type)) << type;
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
