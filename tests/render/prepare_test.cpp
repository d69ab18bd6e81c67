// The preparation-pass interface (integrators/integrator.h PreparationPass) through the real tile
// driver (render::render): every task of every pass runs once, the results reach `finish` in
// task-id order whatever the thread count, passes run in order before any tile, and the tiles see
// what `finish` built — here an integrator whose image is a value its passes computed.
#include <gtest/gtest.h>

#include <atomic>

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
  std::vector<integrators::PreparationPass> preparation_passes() override {
    std::vector<integrators::PreparationPass> passes(2);
    passes[0].name = "a";
    passes[0].tasks = 37;
    passes[0].run = [this](const world::World&, uint32_t i) {
      ++runs;
      EXPECT_FALSE(a_done);
      return bytes_of(uint64_t(i) * i);
    };
    passes[0].finish = [this](const world::World&, std::vector<std::vector<uint8_t>> r) {
      ASSERT_EQ(r.size(), 37u);
      a_sum = 0;
      for (size_t i = 0; i < r.size(); ++i) {
        EXPECT_EQ(value_of(r[i]), uint64_t(i) * i) << "results out of task order";
        a_sum += value_of(r[i]);
      }
      a_done = true;
    };
    passes[1].name = "b";
    passes[1].tasks = 5;
    passes[1].run = [this](const world::World&, uint32_t i) {
      ++runs;
      EXPECT_TRUE(a_done);  // passes run in order: b's tasks see a's product
      return bytes_of(a_sum + i);
    };
    passes[1].finish = [this](const world::World&, std::vector<std::vector<uint8_t>> r) {
      b_sum = 0;
      for (const auto& x : r) b_sum += value_of(x);
    };
    return passes;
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
  std::atomic<int> runs{0}, attached{0};
  std::atomic<bool> a_done{false};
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
    render::RenderOptions opts;
    opts.threads = threads;
    opts.tile_size = 8;  // 3 x 2 tiles
    opts.integrator = integ;
    film::Film film(film::FilmLayout{20, 12, {}, false});
    render::RenderStats st = render::render(*world, film, opts, {});
    EXPECT_FALSE(st.cancelled);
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
