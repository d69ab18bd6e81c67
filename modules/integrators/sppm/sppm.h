// integrators/sppm/sppm.h — stochastic progressive photon mapping (Hachisuka & Jensen 2009), after
// Mitsuba 0.6's `sppm` and pbrt-v3's SPPMIntegrator. See modules/integrators/sppm/README.md.
//
// Settings (scene "integrator" object, type "sppm"):
//   passes            int    64      camera + photon passes; the image after P passes is a pure
//                                    function of (scene, seed, P): the same bits for any thread count
//   photons_per_pass  int    100000  photon paths emitted per pass
//   initial_radius    number 0       the gather radius of every pixel before the first pass (scene
//                                    units); 0: 5 pixels at the scene's bounding radius, Mitsuba's
//                                    guess (5 · radius / max(width, height))
//   alpha             number 0.7     the fraction of a pass's photons a pixel keeps (0 < α < 1): the
//                                    radius shrinks as R² ← R² (N + αM) / (N + M)
// and the shared keys (max_depth bounds camera and photon paths; filter is the pixel filter).
//
// Each pass (a preparation pass of the integrator frame, integrator.h, and a part of the previous
// one's finish):
//  1. visible points: one camera sample per pixel (dimension `pass` of the pixel's sampler), traced
//     through specular lobes to its first hit with a non-specular lobe; emission seen on the way and
//     direct light at that point (one light sample, the direct-lighting module, integrators/direct.h)
//     are summed into the pixel. The first pass's are a preparation pass (a tile of pixels is one
//     polatsk task); the others are traced in the previous pass's finish_pass (tiles in parallel),
//     since every process that runs photon tasks traces them again anyway.
//  2. photons: `photons_per_pass` paths from the lights (photon/photon_path.h), batches of 4096 as
//     polatsk tasks whose samples depend only on (seed, pass, batch, path). Every hit after the first
//     (the first is direct light, counted by step 1) adds f(wo, wi) Φ to each visible point within
//     its pixel's radius; then, serially in pixel order, N, R and τ are updated (Hachisuka & Jensen
//     2009, eq. 7-11).
// The tile pass writes L = Σ Ld / P + τ / (P · photons_per_pass · π R²) as one sample per pixel.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "integrators/filter.h"
#include "integrators/integrator.h"
#include "pbs/bsdf.h"

namespace nytr::integrators::sppm {

struct SppmSettings {
  int passes = 64;
  int photons_per_pass = 100000;
  float initial_radius = 0.f;  // 0: Mitsuba's guess
  float alpha = 0.7f;
  int max_depth = 1024;
};

// Reads the integrator block (throws InputError naming the JSON path of a wrong value).
SppmSettings parse_sppm_settings(const scene::Params& p);
std::vector<SettingDoc> sppm_settings();
std::unique_ptr<Integrator> make_sppm(const scene::Params& p);

// A camera path's first non-specular hit in one pass.
struct VisiblePoint {
  Vec3 P{0.f}, wo{0.f};
  Color beta{0.f};  // the camera path's throughput to P (with the pixel filter's weight)
  pbs::BSDF bsdf;
  bool valid = false;
};

// What a pixel keeps over the passes.
struct PixelState {
  Color emission{0.f}, direct{0.f};  // sums over passes: emission seen first, and light reaching it
                                     // through specular lobes or sampled at the visible point
  Color tau{0.f};                    // τ: the flux of the photons kept, over radius R
  double N = 0;                      // photons kept (fractional: α of each pass's M)
  float R = 0.f;
};

class SppmIntegrator : public Integrator {
 public:
  SppmIntegrator(SppmSettings s, const scene::FilterDesc& filter);
  std::string name() const override { return "sppm"; }
  void attach(const world::World& w) override;
  // The visible points of the first pass, then the photons of each pass.
  std::optional<PreparationPass> next_pass() const override;
  std::vector<uint8_t> run_pass_task(const world::World& w, uint32_t task) const override;
  void finish_pass(const world::World& w, std::vector<std::vector<uint8_t>> results, int threads) override;
  // Before a visible-point pass: the pass number; before a photon pass: also every pixel's radius
  // (the restoring process traces the pass's visible points again, a pure function of the pass,
  // and builds the grid); before the tiles: every pixel's sums, the first pass's primary hits and
  // the ray count.
  std::vector<uint8_t> prepared_state() const override;
  void restore_prepared_state(const world::World& w, const uint8_t* data, size_t size) override;
  void render_tile(const world::World& w, const Tile& tile, TileOutput& out) const override;

  const SppmSettings& settings() const { return settings_; }
  const std::vector<PixelState>& pixels() const { return pixels_; }

 private:
  struct Grid;  // the visible points of one pass, hashed by cell
  std::vector<uint8_t> visible_task(const world::World& w, uint32_t pass, uint32_t task) const;
  void visible_finish(std::vector<std::vector<uint8_t>> results);
  void trace_visible(const world::World& w, int threads);
  void build_grid();
  std::vector<uint8_t> photon_task(const world::World& w, uint32_t pass, uint32_t task) const;
  void photon_finish(std::vector<std::vector<uint8_t>> results);

  SppmSettings settings_;
  PixelFilter filter_;
  int width_ = 0, height_ = 0, tiles_x_ = 0, tiles_y_ = 0;
  std::vector<PixelState> pixels_;
  std::vector<VisiblePoint> points_;  // this pass's, by pixel
  std::shared_ptr<const Grid> grid_;
  // The first pass's primary hit of each pixel (the film's data channels), and how many passes hit.
  struct FirstHit {
    bool hit = false;
    float depth = 0.f;
    Vec3 P{0.f}, N{0.f};
    Color albedo{0.f};
    uint32_t object_id = 0, material_id = 0;
  };
  std::vector<FirstHit> first_;
  std::vector<float> alpha_sum_;
  uint64_t rays_ = 0;
  int passes_done_ = 0;
  bool photons_next_ = false;  // the visible points of pass passes_done_ are made, its photons not
};

}  // namespace nytr::integrators::sppm
