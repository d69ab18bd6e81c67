// Bidirectional and light tracing through the real nytr-render: the per-strategy layers sum to the
// beauty, the radiance split and the light groups sum to it too, the header counts light paths and
// non-finite contributions, and bad integrator settings fail at load with their JSON path.
#include <cmath>
#include <map>
#include <string>
#include <vector>

#include "nytr_test.h"

namespace nytr::test {
namespace {

// The Cornell box with a second light group (a point light) and a glass-free diffuse scene.
const char* kScene = R"({
  "camera": {"position": [278, 273, -800], "look_at": [278, 273, 0], "up": [0, 1, 0], "fov": 39.3077},
  "film": {"width": 24, "height": 24, "spp": 16},
  "lights": [{"name": "key", "type": "point", "position": [400, 450, 150], "intensity": 100000}],
  "objects": [{"geometry": "cornell.nyg"}],
  "light_groups": {"ceiling": ["light"], "fill": ["key"]}
})";

film::ExrImage render_with(const ScratchDir& dir, const std::vector<std::string>& sets, const std::string& name) {
  std::vector<std::string> args = {dir / "scene.json", "-o", dir / (name + ".exr"), "--no-preview", "-q"};
  for (const std::string& s : sets) {
    args.push_back("--set");
    args.push_back(s);
  }
  ToolRun r = render(args);
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(r.err, "");
  return film::read_exr(dir / (name + ".exr"));
}

// The mean of per-seed values and the squared standard error of that mean.
void mean_and_se2(const std::vector<double>& v, double* mean, double* se2) {
  double m = 0, var = 0;
  for (double x : v) m += x;
  m /= double(v.size());
  for (double x : v) var += (x - m) * (x - m);
  *mean = m;
  *se2 = var / double(v.size() - 1) / double(v.size());
}

// |a - b| within float rounding of sums of `terms` values of magnitude `scale`.
void expect_sum(double sum, double beauty, int terms, const std::string& what) {
  EXPECT_NEAR(sum, beauty, 1e-5 * (1.0 + std::abs(beauty)) * terms) << what;
}

// Every strategy taken for every camera sample, and light subpaths and inner connections for a part
// of them only (light_paths, connections: the layers still sum to the beauty).
class StrategyLayers : public ::testing::TestWithParam<std::vector<std::string>> {};

TEST_P(StrategyLayers, SumToTheBeauty) {
  ScratchDir dir;
  build_cornell(dir / "cornell.nyg");
  write_text(dir / "scene.json", kScene);
  std::vector<std::string> sets = {"integrator.type=bdpt", "integrator.strategies=true", "integrator.strategy_depth=3"};
  sets.insert(sets.end(), GetParam().begin(), GetParam().end());
  film::ExrImage im = render_with(dir, sets, "bdpt");
  std::vector<std::string> layers;
  for (const auto& [name, data] : im.channels)
    if (name.rfind("strategy.", 0) == 0 && name.size() > 2 && name.substr(name.size() - 2) == ".R")
      layers.push_back(name.substr(0, name.size() - 2));
  // Depth 0: s0t2; 1: s0t3 s2t1 s1t2; 2: 4 more; 3: 5 more; and "longer": 1 + 3 + 4 + 5 + 1.
  EXPECT_EQ(layers.size(), 14u);
  const size_t n = size_t(im.width) * size_t(im.height);
  double sum_direct_strategies = 0, sum_direct = 0;
  for (const char* c : {"R", "G", "B"}) {
    const auto& beauty = channel(im, c);
    for (size_t i = 0; i < n; ++i) {
      double sum = 0;
      for (const std::string& l : layers) sum += channel(im, l + "." + c)[i];
      expect_sum(sum, beauty[i], int(layers.size()), std::string("pixel ") + std::to_string(i) + " " + c);
      // The layers of one scattering event are the direct light.
      sum_direct_strategies += channel(im, std::string("strategy.s1t2.") + c)[i] +
                               channel(im, std::string("strategy.s0t3.") + c)[i] +
                               channel(im, std::string("strategy.s2t1.") + c)[i];
      sum_direct += channel(im, std::string("direct.") + c)[i];
    }
  }
  EXPECT_NEAR(sum_direct_strategies, sum_direct, 1e-4 * sum_direct);
  // Each strategy carries light: none of the depth-1 layers is empty.
  for (const char* l : {"strategy.s1t2.G", "strategy.s0t3.G", "strategy.s2t1.G", "strategy.s3t1.G"}) {
    double s = 0;
    for (float v : channel(im, l)) s += v;
    EXPECT_GT(s, 0.0) << l;
  }
}

INSTANTIATE_TEST_SUITE_P(Bidirectional, StrategyLayers,
                         ::testing::Values(std::vector<std::string>{},
                                           std::vector<std::string>{"integrator.light_paths=0.5",
                                                                    "integrator.connections=0.5"}),
                         [](const ::testing::TestParamInfo<std::vector<std::string>>& i) {
                           return i.param.empty() ? std::string("EveryStrategyEverySample") : "FewerLightPaths";
                         });

TEST(Bidirectional, EveryStrategyAloneConvergesToTheSameImage) {
  // The Cornell box lit by its area light alone (every strategy reaches every path: no delta light,
  // no delta lobe): the unweighted images of one path length are independent estimates of the same
  // integral. Their image means over kSeeds renders, against each other at 4.5 standard errors of
  // the difference (a family of 7 pairs and 3 channels: a false alarm about 1e-4).
  ScratchDir dir;
  build_cornell(dir / "cornell.nyg");
  write_text(dir / "scene.json", R"({
    "camera": {"position": [278, 273, -800], "look_at": [278, 273, 0], "up": [0, 1, 0], "fov": 39.3077},
    "film": {"width": 16, "height": 16, "spp": 64},
    "objects": [{"geometry": "cornell.nyg"}]})");
  constexpr int kSeeds = 8;
  const std::vector<std::vector<std::string>> lengths = {{"s0t3", "s1t2", "s2t1"}, {"s0t4", "s1t3", "s2t2", "s3t1"}};
  // Also with light subpaths and inner connections for a part of the samples: a strategy's own
  // estimate is then scaled by its count, and still converges to the same image.
  for (const std::string& counts : {std::string(), std::string("integrator.light_paths=0.5")}) {
    SCOPED_TRACE(counts.empty() ? "every strategy every sample" : counts);
    std::map<std::string, std::vector<double>> means;  // strategy.channel -> per seed image mean
    for (int seed = 0; seed < kSeeds; ++seed) {
      std::vector<std::string> sets = {"integrator.type=bdpt", "integrator.strategies=true",
                                       "integrator.strategy_depth=2", "seed=" + std::to_string(seed)};
      if (!counts.empty()) {
        sets.push_back(counts);
        sets.push_back("integrator.connections=0.5");
      }
      film::ExrImage im = render_with(dir, sets, "u" + std::to_string(seed));
      for (const auto& group : lengths)
        for (const std::string& st : group)
          for (const char* c : {"R", "G", "B"}) {
            double sum = 0;
            for (float v : channel(im, "unweighted." + st + "." + c)) sum += v;
            means[st + "." + c].push_back(sum / double(im.width * im.height));
          }
    }
    auto stats = [&](const std::string& key, double* mean, double* se2) { mean_and_se2(means[key], mean, se2); };
    for (const auto& group : lengths)
      for (const char* c : {"R", "G", "B"}) {
        double m0, s0;
        stats(group[0] + "." + c, &m0, &s0);
        EXPECT_GT(m0, 0.0) << group[0] << " " << c;
        for (size_t k = 1; k < group.size(); ++k) {
          double m, s2;
          stats(group[k] + "." + c, &m, &s2);
          EXPECT_LE(std::abs(m - m0), 4.5 * std::sqrt(s0 + s2))
              << group[k] << " " << m << " vs " << group[0] << " " << m0 << " channel " << c;
        }
      }
  }
}

TEST(Bidirectional, SplitAndLightGroupsSumToTheBeautyForEveryIntegrator) {
  ScratchDir dir;
  build_cornell(dir / "cornell.nyg");
  write_text(dir / "scene.json", kScene);
  for (const char* integrator : {"pt", "lt", "bdpt", "whitted"}) {
    film::ExrImage im = render_with(dir, {std::string("integrator.type=") + integrator}, integrator);
    const size_t n = size_t(im.width) * size_t(im.height);
    for (const char* c : {"R", "G", "B"})
      for (size_t i = 0; i < n; ++i) {
        const double beauty = channel(im, c)[i];
        expect_sum(double(channel(im, std::string("emission.") + c)[i]) + channel(im, std::string("direct.") + c)[i] +
                       channel(im, std::string("indirect.") + c)[i],
                   beauty, 3, std::string(integrator) + " split, pixel " + std::to_string(i));
        expect_sum(
            double(channel(im, std::string("light.ceiling.") + c)[i]) + channel(im, std::string("light.fill.") + c)[i],
            beauty, 2, std::string(integrator) + " groups, pixel " + std::to_string(i));
      }
    EXPECT_EQ(im.attributes.at("nytr/nonfinite_samples"), "0") << integrator;
    const double paths = std::stod(im.attributes.at("nytr/light_paths"));
    EXPECT_EQ(paths, std::string(integrator) == "lt" || std::string(integrator) == "bdpt" ? 24.0 * 24 * 16 : 0.0);
    // Both groups light the box.
    double fill = 0, ceiling = 0;
    for (float v : channel(im, "light.fill.G")) fill += v;
    for (float v : channel(im, "light.ceiling.G")) ceiling += v;
    EXPECT_GT(fill, 0.0) << integrator;
    EXPECT_GT(ceiling, 0.0) << integrator;
  }
}

TEST(Bidirectional, BadSettingsFailAtLoadNamingTheirPath) {
  ScratchDir dir;
  build_cornell(dir / "cornell.nyg");
  write_text(dir / "scene.json", kScene);
  ToolRun r = render({dir / "scene.json", "-o", dir / "x.exr", "--set", "integrator.type=bdpt", "--set",
                      "integrator.strategy_depth=99", "-q"});
  EXPECT_EQ(r.code, 3) << r.err;
  EXPECT_NE(r.err.find("/integrator/strategy_depth"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir / "x.exr"));
  for (const char* bad : {"integrator.light_paths=0", "integrator.light_paths=1.5", "integrator.connections=-1"}) {
    r = render({dir / "scene.json", "-o", dir / "x.exr", "--set", "integrator.type=bdpt", "--set", bad, "-q"});
    EXPECT_EQ(r.code, 3) << bad << ": " << r.err;
    const std::string key = std::string(bad).substr(11, std::string(bad).find('=') - 11);
    EXPECT_NE(r.err.find("/integrator/" + key), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(dir / "x.exr"));
  }
  r = render({dir / "scene.json", "-o", dir / "x.exr", "--set", "integrator.type=bpdt", "-q"});
  EXPECT_EQ(r.code, 3) << r.err;
  EXPECT_NE(r.err.find("/integrator/type"), std::string::npos) << r.err;
  // An unknown key is a warning, and the render goes on.
  r = render({dir / "scene.json", "-o", dir / "y.exr", "--set", "integrator.strategy=true", "--no-preview"});
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.err.find("strategy"), std::string::npos) << r.err;
  // --describe prints an integrator's settings.
  r = render({"--describe", "bdpt"});
  EXPECT_EQ(r.code, 0);
  EXPECT_NE(r.out.find("strategies"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("filter"), std::string::npos) << r.out;
}

// The light breakdown (film.effect_channels: the fx.* channels the effector's path C reads) from
// bdpt is pt's: a glossy floor (phong: diffuse and specular parts), a sphere shadowing a point light
// (unshadowed light differs from direct) and a constant environment (indirect light). Image means
// of every fx channel over kSeeds renders of each, against each other at 4.5 standard errors of the
// difference (6 channels x 3 colours: a false alarm about 1e-4); each part is non-zero, and the
// diffuse and specular parts of the direct light sum to the direct light in every pixel.
TEST(Bidirectional, LightBreakdownIsThePathTracers) {
  ScratchDir dir;
  geometry::write_geometry(dir / "floor.nyg", plane_y(-3, 3, -3, 3, 0, R"({"nodes": {"p": {"type": "phong",
      "diffuse": [0.5, 0.4, 0.3], "specular": 0.3, "exponent": 12}}, "output": "p"})"));
  geometry::write_geometry(dir / "ball.nyg",
                           uv_sphere(0, 0.7, 0, 0.5, 16, 32,
                                     R"({"nodes": {"l": {"type": "lambert", "color": [0.7, 0.7, 0.7]}},
                                                           "output": "l"})"));
  write_text(dir / "scene.json", R"({
    "camera": {"position": [0, 2.2, 4], "look_at": [0, 0.2, 0], "up": [0, 1, 0], "fov": 45},
    "film": {"width": 16, "height": 12, "spp": 32, "effect_channels": true},
    "lights": [{"name": "key", "type": "point", "position": [0.8, 3, -1.2], "intensity": 12},
               {"name": "sky", "type": "environment", "radiance": [0.3, 0.35, 0.4]}],
    "integrator": {"max_depth": 6},
    "objects": [{"geometry": "floor.nyg"}, {"geometry": "ball.nyg"}]})");
  constexpr int kSeeds = 6;
  const std::vector<std::string> fx = {"fx.direct_diffuse",    "fx.direct_specular", "fx.indirect_diffuse",
                                       "fx.indirect_specular", "fx.unshadowed",      "fx.albedo"};
  std::map<std::string, std::vector<double>> means;  // integrator.channel.colour -> per seed image mean
  for (const char* integrator : {"pt", "bdpt"})
    for (int seed = 0; seed < kSeeds; ++seed) {
      film::ExrImage im =
          render_with(dir, {std::string("integrator.type=") + integrator, "seed=" + std::to_string(seed)},
                      std::string(integrator) + std::to_string(seed));
      const size_t n = size_t(im.width) * size_t(im.height);
      for (const std::string& ch : fx)
        for (const char* c : {"R", "G", "B"}) {
          double sum = 0;
          for (float v : channel(im, ch + "." + c)) sum += v;
          means[std::string(integrator) + "." + ch + "." + c].push_back(sum / double(n));
        }
      for (const char* c : {"R", "G", "B"})
        for (size_t i = 0; i < n; ++i)
          expect_sum(double(channel(im, std::string("fx.direct_diffuse.") + c)[i]) +
                         channel(im, std::string("fx.direct_specular.") + c)[i],
                     channel(im, std::string("direct.") + c)[i], 2,
                     std::string(integrator) + " direct parts, pixel " + std::to_string(i));
    }
  auto stats = [&](const std::string& key, double* mean, double* se2) { mean_and_se2(means[key], mean, se2); };
  for (const std::string& ch : fx)
    for (const char* c : {"R", "G", "B"}) {
      double mp, sp, mb, sb;
      stats("pt." + ch + "." + c, &mp, &sp);
      stats("bdpt." + ch + "." + c, &mb, &sb);
      EXPECT_GT(mb, 0.0) << ch << "." << c;
      EXPECT_LE(std::abs(mb - mp), 4.5 * std::sqrt(sp + sb)) << ch << "." << c << ": bdpt " << mb << ", pt " << mp;
    }
  // The shadow: less direct light than unshadowed light.
  double direct = 0, unshadowed = 0, se;
  for (const char* part : {"fx.direct_diffuse.G", "fx.direct_specular.G"}) {
    double m;
    stats(std::string("bdpt.") + part, &m, &se);
    direct += m;
  }
  stats("bdpt.fx.unshadowed.G", &unshadowed, &se);
  EXPECT_LT(direct, 0.95 * unshadowed);
}

// Integrators that do not write the light breakdown refuse film.effect_channels at load, naming the
// setting, instead of writing black fx.* channels.
TEST(Bidirectional, IntegratorsWithoutTheLightBreakdownRefuseEffectChannels) {
  ScratchDir dir;
  build_cornell(dir / "cornell.nyg");
  write_text(dir / "scene.json", kScene);
  for (const char* integrator : {"lt", "whitted"}) {
    ToolRun r = render({dir / "scene.json", "-o", dir / "x.exr", "--set", std::string("integrator.type=") + integrator,
                        "--set", "film.effect_channels=true", "-q"});
    EXPECT_EQ(r.code, 3) << integrator << ": " << r.err;
    EXPECT_NE(r.err.find("/integrator/type: the " + std::string(integrator) +
                         " integrator does not write the light breakdown that film.effect_channels asks for"),
              std::string::npos)
        << r.err;
    EXPECT_NE(r.err.find("integrators that do: pt, bdpt, irrcache"), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(dir / "x.exr"));
  }
  ToolRun r = render({"--describe", "bdpt"});
  EXPECT_NE(r.out.find("writes the light breakdown"), std::string::npos) << r.out;
  // Integrators whose photon or cache estimates do not know their light refuse light groups (the
  // scene has two), rather than write layers that do not sum to the beauty.
  for (const char* integrator : {"photon_map", "irrcache", "sppm"}) {
    r = render({dir / "scene.json", "-o", dir / "x.exr", "--set", std::string("integrator.type=") + integrator, "-q"});
    EXPECT_EQ(r.code, 3) << integrator << ": " << r.err;
    EXPECT_NE(r.err.find("/integrator/type: the " + std::string(integrator) + " integrator's light-group layers"),
              std::string::npos)
        << r.err;
    EXPECT_NE(r.err.find("layers sum to the beauty: pt, lt, bdpt, whitted"), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(dir / "x.exr"));
  }
}

}  // namespace
}  // namespace nytr::test
