// The preparation-pass interface (integrators/integrator.h PreparationPass) through the real tile
// driver (render::render): every task of every pass runs once, the results reach `finish` in
// task-id order whatever the thread count, passes run in order before any tile, and the tiles see
// what `finish` built — here an integrator whose image is a value its passes computed.
#include <gtest/gtest.h>

#include <atomic>
#include <cstring>

#include "core/error.h"
#include "film/film.h"
#include "integrators/integrator.h"
#include "integrators/splat.h"
#include "nytr_test.h"
#include "render/render.h"
#include "scene/scene.h"
#include "world/world.h"

using namespace nytr;
using namespace nytr::test;

namespace {

// Pass "a": task i returns i² as 8 bytes. Pass "b" (after a): task i returns a's sum + i. The
// image: every pixel gets b's sum, and one splat of 1 on pixel (0, 0) per tile.
class PassIntegrator : public integrators::Integrator {
 public:
  std::string name() const override { return "pass-test"; }
  void attach(const world::World&) override { ++attached; }
  std::optional<integrators::PreparationPass> next_pass() const override {
    if (finished == 0) return integrators::PreparationPass{"a", 37};
    if (finished == 1) return integrators::PreparationPass{"b", 5};
    return std::nullopt;
  }
  std::vector<uint8_t> run_pass_task(const world::World&, uint32_t i) const override {
    ++runs;
    if (finished == 0) return bytes_of(uint64_t(i) * i);
    EXPECT_EQ(finished, 1);  // passes run in order: b's tasks see a's product
    return bytes_of(a_sum + i);
  }
  void finish_pass(const world::World&, std::vector<std::vector<uint8_t>> r, int threads) override {
    EXPECT_EQ(threads, expected_threads);
    if (finished == 0) {
      EXPECT_EQ(r.size(), 37u);
      a_sum = 0;
      for (size_t i = 0; i < r.size(); ++i) {
        EXPECT_EQ(value_of(r[i]), uint64_t(i) * i) << "results out of task order";
        a_sum += value_of(r[i]);
      }
    } else {
      b_sum = 0;
      for (const auto& x : r) b_sum += value_of(x);
    }
    ++finished;
  }
  void render_tile(const world::World&, const integrators::Tile& tile, integrators::TileOutput& out) const override {
    EXPECT_NE(b_sum, 0u);
    for (int y = tile.y0; y < tile.y1; ++y)
      for (int x = tile.x0; x < tile.x1; ++x)
        for (uint32_t s = tile.sample_begin; s < tile.sample_end; ++s) {
          film::SampleRecord rec;
          rec.L = Color(float(b_sum));
          rec.direct = rec.L;
          out.film.add_sample(x, y, rec);
          ++out.stats.camera_samples;
        }
    out.splats.add(0, 0, Color(1.f), integrators::Category::indirect, -1, -1);
  }

  static std::vector<uint8_t> bytes_of(uint64_t v) {
    std::vector<uint8_t> b(8);
    for (int k = 0; k < 8; ++k) b[size_t(k)] = uint8_t(v >> (8 * k));
    return b;
  }
  static uint64_t value_of(const std::vector<uint8_t>& b) {
    uint64_t v = 0;
    for (int k = 0; k < 8; ++k) v |= uint64_t(b[size_t(k)]) << (8 * k);
    return v;
  }
  mutable std::atomic<int> runs{0};
  std::atomic<int> attached{0};
  int finished = 0, expected_threads = 0;
  uint64_t a_sum = 0, b_sum = 0;
};

}  // namespace

TEST(PreparationPasses, RunInOrderWithResultsInTaskOrder) {
  ScratchDir dir;
  build_cornell(dir / "cornell.nyg");
  write_text(dir / "s.json", R"({
    "camera": {"position": [278, 273, -800], "look_at": [278, 273, 0]},
    "film": {"width": 20, "height": 12, "spp": 2},
    "objects": [{"geometry": "cornell.nyg"}]})");
  auto world = world::build_world(scene::load_scene(dir / "s.json", {}));
  for (int threads : {1, 2}) {
    auto integ = std::make_shared<PassIntegrator>();
    integ->expected_threads = threads;
    render::RenderOptions opts;
    opts.threads = threads;
    opts.tile_size = 8;  // 3 x 2 tiles
    opts.integrator = integ;
    film::Film film(film::FilmLayout{20, 12, {}, false});
    render::RenderStats st = render::render(*world, film, opts, {});
    EXPECT_FALSE(st.cancelled);
    EXPECT_EQ(st.preparation_passes, 2);
    EXPECT_EQ(st.preparation_tasks, 37u + 5u);
    EXPECT_EQ(st.threads, threads);
    EXPECT_GE(st.preparation_threads, 1);
    EXPECT_LE(st.preparation_threads, threads);  // the passes ran on the render's pool
    EXPECT_EQ(integ->attached.load(), 1);
    EXPECT_EQ(integ->runs.load(), 37 + 5);
    const uint64_t a = 36 * 37 * 73 / 6;  // Σ i², i < 37
    EXPECT_EQ(integ->a_sum, a);
    EXPECT_EQ(integ->b_sum, 5 * a + 10);
    EXPECT_EQ(st.camera_samples, 20u * 12u * 2u);
    EXPECT_FLOAT_EQ(film.beauty(5, 5).r, float(5 * a + 10));
    // Six tiles each splat 1 on (0, 0); the pixel has 2 samples.
    EXPECT_FLOAT_EQ(film.beauty(0, 0).r, float(5 * a + 10) + 6.f / 2.f);
    EXPECT_FLOAT_EQ(film.channel("indirect", 0, 0).r, 3.f);
  }
}

namespace {

// The integrators with preparation passes, on the Cornell box at a small budget.
struct Prepared {
  const char* name;
  const char* integrator;  // the scene's integrator block
};
const Prepared kPrepared[] = {
    {"sppm", R"({"type": "sppm", "passes": 3, "photons_per_pass": 8000})"},
    {"photon_map", R"({"type": "photon_map", "global_photons": 8000, "caustic_photons": 1000, "gather_rays": 2,
                      "precomputed_irradiance": true})"},
    {"irrcache", R"({"type": "irrcache", "indirect": {"type": "irradiance_cache", "accuracy": 0.5,
                    "theta_samples": 3, "coarse_step_px": 8, "fine_step_px": 4}})"},
    {"irrcache_photons", R"({"type": "irrcache", "indirect": {"type": "irradiance_cache", "accuracy": 0.5,
                            "theta_samples": 3, "coarse_step_px": 8, "fine_step_px": 4, "estimator": "photons",
                            "global_photons": 8000}})"},
};

void PrintTo(const Prepared& p, std::ostream* os) { *os << p.name; }

class PreparedState : public ::testing::TestWithParam<Prepared> {};

std::unique_ptr<world::World> prepared_scene(const ScratchDir& dir, const char* integrator) {
  build_cornell(dir / "cornell.nyg");
  write_text(dir / "s.json", std::string(R"({
    "camera": {"position": [278, 273, -800], "look_at": [278, 273, 0], "fov": 39.3},
    "film": {"width": 24, "height": 16, "spp": 1},
    "integrator": )") + integrator +
                                 R"(,
    "objects": [{"geometry": "cornell.nyg"}]})");
  return world::build_world(scene::load_scene(dir / "s.json", {}));
}

std::vector<Color> beauty(const world::World& w, std::shared_ptr<integrators::Integrator> integ, int threads,
                          render::RenderStats* stats = nullptr) {
  render::RenderOptions opts;
  opts.threads = threads;
  opts.tile_size = 8;
  opts.integrator = std::move(integ);
  film::Film film(film::FilmLayout{w.desc.film.width, w.desc.film.height, {}, false});
  render::RenderStats st = render::render(w, film, opts, {});
  if (stats) *stats = st;
  std::vector<Color> px;
  for (int y = 0; y < w.desc.film.height; ++y)
    for (int x = 0; x < w.desc.film.width; ++x) px.push_back(film.beauty(x, y));
  return px;
}

// One tile over the whole image, by an integrator whose passes are done (render() would attach it
// again).
std::vector<Color> tile_beauty(const world::World& w, const integrators::Integrator& integ) {
  film::Film film(film::FilmLayout{w.desc.film.width, w.desc.film.height, {}, false});
  integrators::Splats splats;
  integrators::TileStats stats;
  integrators::TileOutput out{film, splats, stats};
  integ.render_tile(w, {0, 0, w.desc.film.width, w.desc.film.height, 0, uint32_t(w.desc.film.spp)}, out);
  EXPECT_GT(stats.camera_samples, 0u);
  std::vector<Color> px;
  for (int y = 0; y < w.desc.film.height; ++y)
    for (int x = 0; x < w.desc.film.width; ++x) px.push_back(film.beauty(x, y));
  return px;
}

bool same_bits(const std::vector<Color>& a, const std::vector<Color>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(Color)) == 0;
}

std::shared_ptr<integrators::Integrator> attached(const world::World& w) {
  std::shared_ptr<integrators::Integrator> integ = integrators::configure(w.desc);
  integ->attach(w);
  return integ;
}

}  // namespace

// The preparation runs on the render's pool: with --threads 1 one worker ran every pass's tasks
// (attach() shoots and bakes nothing), and the image is the same bits with 2 threads.
TEST_P(PreparedState, PassesRunOnTheRendersPool) {
  ScratchDir dir;
  auto w = prepared_scene(dir, GetParam().integrator);
  auto integ = attached(*w);
  ASSERT_TRUE(integ->next_pass().has_value()) << "attach() did the preparation itself";
  render::RenderStats one, two;
  const std::vector<Color> a = beauty(*w, integ, 1, &one);
  EXPECT_EQ(one.threads, 1);
  EXPECT_GT(one.preparation_passes, 0);
  EXPECT_GT(one.preparation_tasks, 0u);
  EXPECT_EQ(one.preparation_threads, 1);
  EXPECT_EQ(one.state_bytes, 0u);  // locally nothing is serialised
  const std::vector<Color> b = beauty(*w, attached(*w), 2, &two);
  EXPECT_EQ(two.threads, 2);
  EXPECT_LE(two.preparation_threads, 2);
  EXPECT_EQ(two.preparation_tasks, one.preparation_tasks);
  EXPECT_TRUE(same_bits(a, b)) << GetParam().name << ": 1 and 2 threads differ";
}

// What a cluster node does: before every pass an integrator freshly attached and restored from the
// prepared state runs the pass's tasks, and one restored after the last pass renders the tiles;
// every task result and the image are the same bits as the integrator that ran the passes.
TEST_P(PreparedState, RestoredStateGivesTheSameTasksAndImage) {
  ScratchDir dir;
  auto w = prepared_scene(dir, GetParam().integrator);
  auto integ = attached(*w);
  int passes = 0;
  while (auto pass = integ->next_pass()) {
    const std::vector<uint8_t> state = integ->prepared_state();
    auto node = attached(*w);
    node->restore_prepared_state(*w, state.data(), state.size());
    auto again = node->next_pass();
    ASSERT_TRUE(again.has_value());
    EXPECT_EQ(again->name, pass->name);
    ASSERT_EQ(again->tasks, pass->tasks);
    std::vector<std::vector<uint8_t>> results(pass->tasks);
    for (uint32_t t = 0; t < pass->tasks; ++t) {
      results[t] = node->run_pass_task(*w, t);
      if (t % 7 == 0) {
        EXPECT_EQ(results[t], integ->run_pass_task(*w, t)) << pass->name << " task " << t;
      }
    }
    integ->finish_pass(*w, std::move(results), 1);
    ++passes;
  }
  EXPECT_GT(passes, 0);
  const std::vector<uint8_t> state = integ->prepared_state();
  ASSERT_FALSE(state.empty());
  auto node = attached(*w);
  node->restore_prepared_state(*w, state.data(), state.size());
  EXPECT_FALSE(node->next_pass().has_value());
  EXPECT_TRUE(same_bits(tile_beauty(*w, *node), tile_beauty(*w, *integ)))
      << GetParam().name << ": the restored state renders otherwise";
}

// A corrupt, truncated or foreign state is refused with a RuntimeError naming it.
TEST_P(PreparedState, MalformedStateIsRefused) {
  ScratchDir dir;
  auto w = prepared_scene(dir, GetParam().integrator);
  auto integ = attached(*w);
  (void)beauty(*w, integ, 1);
  const std::vector<uint8_t> good = integ->prepared_state();
  ASSERT_GT(good.size(), 16u);
  auto refused = [&](std::vector<uint8_t> bytes, const std::string& why) {
    auto node = attached(*w);
    try {
      node->restore_prepared_state(*w, bytes.data(), bytes.size());
      ADD_FAILURE() << GetParam().name << ": accepted a state with " << why;
    } catch (const RuntimeError& e) {
      EXPECT_NE(std::string(e.what()).find("prepared state"), std::string::npos) << e.what();
    }
  };
  std::vector<uint8_t> flipped = good;
  flipped[good.size() / 2] ^= 0x40;
  refused(flipped, "a flipped byte");
  refused(std::vector<uint8_t>(good.begin(), good.begin() + std::ptrdiff_t(good.size() - 9)), "a truncated end");
  refused(std::vector<uint8_t>(good.begin(), good.begin() + 5), "5 bytes");
  std::vector<uint8_t> magic = good;
  magic[0] = 'X';
  refused(magic, "another magic number");
  // Another integrator's state: a valid blob, for the wrong reader.
  const std::string other = std::string(GetParam().name) == "sppm" ? kPrepared[1].integrator : kPrepared[0].integrator;
  ScratchDir dir2;
  auto w2 = prepared_scene(dir2, other.c_str());
  auto o = attached(*w2);
  (void)beauty(*w2, o, 1);
  refused(o->prepared_state(), "another integrator's state");
}

INSTANTIATE_TEST_SUITE_P(Integrators, PreparedState, ::testing::ValuesIn(kPrepared),
                         [](const ::testing::TestParamInfo<Prepared>& i) { return std::string(i.param.name); });
