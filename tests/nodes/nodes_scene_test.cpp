// Every shade-tree node in one scene (the gallery), rendered at low samples: no NaN, no infinity,
// no negative values, every node's sphere visible, albedo within [0, 1] (energy conservation at the
// first hit), and the scene really uses every node the registry lists.
#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>
#include <set>

#include "nytr_test.h"
#include "pbs/node.h"

using namespace nytr;
using namespace nytr::test;

namespace {

const std::string kScene = source_dir() + "/pipelines/scenes/gallery";

nlohmann::json gallery() {
  std::ifstream in(kScene + "/gallery.json");
  return nlohmann::json::parse(in);
}

}  // namespace

TEST(NodeGallery, UsesEveryPhysicalNodeOfTheRegistry) {
  std::set<std::string> used;
  const nlohmann::json scene = gallery();
  for (const auto& [name, m] : scene["materials"].items())
    for (const auto& [n, node] : m["nodes"].items()) used.insert(node["type"].get<std::string>());
  for (const pbs::NodeSpec& s : pbs::node_specs())
    if (s.kind != pbs::NodeKind::effector) {
      EXPECT_TRUE(used.count(s.type)) << "the gallery does not use node " << s.type;
    }
}

TEST(NodeGallery, RendersFiniteBoundedAndComplete) {
  ScratchDir dir;
  for (const char* mesh : {"sphere", "ground"}) {
    ToolRun r = test::mesh({kScene + "/" + mesh + ".obj", "-o", dir / (std::string(mesh) + ".nyg"), "-q"});
    ASSERT_EQ(r.code, 0) << r.err;
  }
  fs::copy_file(kScene + "/gallery.json", dir / "gallery.json");
  fs::create_directory_symlink(kScene + "/textures", dir / "textures");
  ToolRun r = render({dir / "gallery.json", "--size", "144x108", "--spp", "4", "-o", dir / "g.exr", "-q"});
  ASSERT_EQ(r.code, 0) << r.err;
  film::ExrImage img = film::read_exr(dir / "g.exr");
  for (const char* c : {"R", "G", "B", "albedo.R", "albedo.G", "albedo.B", "direct.R", "indirect.G"}) {
    const auto& v = channel(img, c);
    for (size_t i = 0; i < v.size(); ++i) {
      ASSERT_TRUE(std::isfinite(v[i])) << c << " pixel " << i;
      ASSERT_GE(v[i], 0.f) << c << " pixel " << i;
    }
  }
  for (const char* c : {"albedo.R", "albedo.G", "albedo.B"})
    for (float a : channel(img, c)) ASSERT_LE(a, 1.f + 1e-5f) << c;
  // Every material (one per node) is seen in some pixel.
  auto names = nlohmann::json::parse(img.attributes.at("nytr/material_names"));
  std::set<uint32_t> seen(img.uint_channels.at("IndexMA.X").begin(), img.uint_channels.at("IndexMA.X").end());
  for (size_t id = 0; id < names.size(); ++id) EXPECT_TRUE(seen.count(uint32_t(id))) << names[id] << " not visible";
  // The image is neither black nor exploding: mean radiance of a sunlit scene of albedo < 1.
  double mean = 0;
  for (float v : channel(img, "G")) mean += v;
  mean /= double(channel(img, "G").size());
  EXPECT_GT(mean, 0.1);
  EXPECT_LT(mean, 2.0);
}
