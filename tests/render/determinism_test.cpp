// The image is a pure function of the scene, the seed and the sample count (DESIGN.md §4,
// formats/scene/SPEC.md): rendering with 1 or 2 threads and 16- or 32-pixel tiles must give
// bit-identical channel data, in every channel of the EXR — for every integrator, also those that
// splat onto other pixels (lt, bdpt with its per-strategy layers) and with a wide filter.
#include <cstring>

#include "nytr_test.h"

namespace nytr::test {
namespace {

// Cornell box plus a point light outside the default group, an image size that is a multiple of
// neither tile size (so edge tiles are partial), and light groups (more channels to compare).
const char* kScene = R"({
  "camera": {"position": [278, 273, -800], "look_at": [278, 273, 0], "up": [0, 1, 0], "fov": 39.3077},
  "film": {"width": 40, "height": 36, "spp": 16},
  "lights": [{"name": "key", "type": "point", "position": [400, 450, 150], "intensity": 100000}],
  "objects": [{"geometry": "cornell.nyg"}],
  "light_groups": {"ceiling": ["light"], "fill": ["key"]}
})";

bool same_bits(const std::vector<float>& a, const std::vector<float>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(float)) == 0;
}

void check_determinism(const std::vector<std::string>& sets, const std::vector<std::string>& extra_channels) {
  ScratchDir dir;
  build_cornell(dir / "cornell.nyg");
  write_text(dir / "scene.json", kScene);
  struct Config {
    std::string threads, tile;
  };
  const std::vector<Config> configs = {{"1", "32"}, {"2", "16"}, {"2", "32"}, {"1", "16"}};
  std::vector<film::ExrImage> imgs;
  for (const Config& c : configs) {
    std::string out = dir / ("t" + c.threads + "-tile" + c.tile + ".exr");
    std::vector<std::string> args = {
        dir / "scene.json", "-o", out, "--threads", c.threads, "--tile-size", c.tile, "--seed", "3",
        "--no-preview",     "-q"};
    for (const std::string& s : sets) {
      args.push_back("--set");
      args.push_back(s);
    }
    ToolRun r = render(args);
    ASSERT_EQ(r.code, 0) << r.err;
    EXPECT_EQ(r.err, "");
    imgs.push_back(film::read_exr(out));
  }
  const film::ExrImage& ref = imgs[0];
  ASSERT_EQ(ref.width, 40);
  ASSERT_EQ(ref.height, 36);
  // Every channel the format promises is there (spot check of the layout, DESIGN.md §5).
  for (const char* ch : {"R", "G", "B", "A", "depth.Z", "P.X", "N.Z", "albedo.G", "direct.R", "indirect.B",
                         "emission.G", "light.ceiling.R", "light.fill.B", "IndexOB.X", "CryptoObject00.R"})
    EXPECT_TRUE(ref.channels.count(ch)) << "missing channel " << ch;
  for (const std::string& ch : extra_channels) EXPECT_TRUE(ref.channels.count(ch)) << "missing channel " << ch;
  for (size_t k = 1; k < imgs.size(); ++k) {
    const film::ExrImage& im = imgs[k];
    SCOPED_TRACE("--threads " + configs[k].threads + " --tile-size " + configs[k].tile + " vs --threads " +
                 configs[0].threads + " --tile-size " + configs[0].tile);
    ASSERT_EQ(im.width, ref.width);
    ASSERT_EQ(im.height, ref.height);
    ASSERT_EQ(im.channels.size(), ref.channels.size());
    for (const auto& [name, data] : ref.channels) {
      auto it = im.channels.find(name);
      ASSERT_NE(it, im.channels.end()) << name;
      if (!same_bits(data, it->second)) {
        size_t first = 0;
        while (first < data.size() && std::memcmp(&data[first], &it->second[first], sizeof(float)) == 0) ++first;
        ADD_FAILURE() << "channel " << name << " differs, first at pixel " << first % size_t(ref.width) << ","
                      << first / size_t(ref.width) << ": " << data[first] << " vs " << it->second[first];
      }
    }
    ASSERT_EQ(im.uint_channels.size(), ref.uint_channels.size());
    for (const auto& [name, data] : ref.uint_channels) EXPECT_EQ(data, im.uint_channels.at(name)) << name;
    // The header too, except what legitimately depends on the run (timings, thread count).
    for (const auto& [key, value] : ref.attributes) {
      if (key == "nytr/threads" || key == "nytr/render_seconds" || key == "nytr/render_cpu_seconds" ||
          key == "nytr/load_seconds" || key == "nytr/preparation_seconds" || key == "nytr/preparation_cpu_seconds")
        continue;
      auto it = im.attributes.find(key);
      ASSERT_NE(it, im.attributes.end()) << key;
      EXPECT_EQ(it->second, value) << "header attribute " << key;
    }
  }
}

TEST(Determinism, ThreadsAndTileSizesGiveIdenticalBits) { check_determinism({}, {}); }

TEST(Determinism, LightTracingSplatsGiveIdenticalBits) { check_determinism({"integrator.type=lt"}, {}); }

TEST(Determinism, BidirectionalWithStrategyLayersAndAWideFilter) {
  check_determinism({"integrator.type=bdpt", "integrator.strategies=true", "integrator.strategy_depth=2",
                     "integrator.filter={\"type\": \"gaussian\", \"radius\": 1.5}"},
                    {"strategy.s0t2.R", "strategy.s2t1.G", "strategy.s1t3.B", "strategy.longer.R"});
}

// Light subpaths and inner joins for a part of the camera samples only: the choice is a sampler
// dimension, so it is the same for any thread count and tile size.
TEST(Determinism, BidirectionalWithFewerLightPaths) {
  check_determinism({"integrator.type=bdpt", "integrator.light_paths=0.3", "integrator.connections=0.5"}, {});
}

TEST(Determinism, WhittedAndPtWithSeveralLightSamples) {
  check_determinism({"integrator.type=whitted", "integrator.light_samples=2"}, {});
  check_determinism({"integrator.light_samples=3", "integrator.direct=light", "integrator.filter=mitchell"}, {});
}

}  // namespace
}  // namespace nytr::test
