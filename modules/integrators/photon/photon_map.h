// integrators/photon/photon_map.h — photon shooting (Jensen 1996: global and caustic maps) and the
// `photon_map` integrator (direct light by light sampling, caustics from the caustic map, indirect
// diffuse light by final gathering over the global map, specular and glossy lobes by recursion), with
// irradiance precomputed at photon positions (Christensen 1999) as an option.
// See modules/integrators/photon/README.md; the file format is formats/photons/SPEC.md.
#pragma once

#include <cstdint>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "core/progress.h"
#include "integrators/integrator.h"
#include "photons/nyp.h"
#include "sampling/sampler.h"
#include "world/world.h"

namespace nytr::integrators::photon {

using photons::Photon;
using photons::PhotonTree;

struct ShootSettings {
  uint64_t global_photons = 200000;   // at least this many stored in the global map
  uint64_t caustic_photons = 100000;  // ... and in the caustic map (fewer when the scene has no caustics)
  uint32_t paths_per_batch = 4096;    // one polatsk task; its seed is a function of (scene seed, map, batch)
  int max_depth = 64;                 // safety limit; Russian roulette by albedo ends paths
  nlohmann::json to_json() const;
};

struct ShootStats {
  uint64_t emitted_global = 0, emitted_caustic = 0, rays = 0, batches = 0;
  double seconds = 0;
};

// One batch of photon paths (task "photons.batch"): map 0 = global (a photon at every non-specular
// hit), 1 = caustic (at the first non-specular hit after one or more specular bounces, paths L S+ D).
std::vector<Photon> shoot_batch(const world::World& w, int map, uint32_t batch, const ShootSettings& s, uint64_t& rays);

// shoot_batch's result as a task's bytes: u64 rays, then the photons (task "photons.batch", and the
// photon_map integrator's shooting passes).
std::vector<uint8_t> shoot_batch_bytes(const world::World& w, int map, uint32_t batch, const ShootSettings& s);

// The rounds of shooting, as a state machine that shoot() and the photon_map integrator's
// preparation passes both drive: each round is round_batches() batches (map(), batches
// first_batch() ...) whose results, in batch order, go to add_round(); whole batches are kept until
// the map holds its count, then the map's flux is shared out over its emitted paths and the map
// made a kd-tree (global, then caustic). The kept batches are the first ones in batch order whatever
// the rounds' sizes, so the size only sets how many rounds (batches of tasks, each a barrier) the
// map takes: the first round has kBatchesPerRound, each later one as many as the yield so far says
// the map still needs (a scene with few caustic paths takes a few large rounds, not dozens of small
// ones). (map, first batch, round size) is all a round's tasks need.
class Shooting {
 public:
  static constexpr uint32_t kBatchesPerRound = 16;
  static constexpr uint32_t kMaxBatchesPerRound = 1024;
  explicit Shooting(const ShootSettings& s);
  bool done() const { return map_ >= 2; }
  int map() const { return map_; }
  uint64_t first_batch() const { return used_; }
  uint32_t round_batches() const { return round_; }
  uint64_t target() const;  // the current map's count
  // `threads` builds the kd-tree (the same bytes for any count). RuntimeError for a malformed result.
  void add_round(const std::vector<std::vector<uint8_t>>& results, int threads);
  // Sets (map, first batch, batches) of the next round, for a process that runs a round's tasks only
  // (it has none of the photons kept so far). RuntimeError for values out of range.
  void restore_round(int map, uint64_t first_batch, uint32_t batches);
  std::vector<Photon> global, caustic;
  ShootStats stats;  // emitted, rays, batches (not seconds)

 private:
  void start_map(int map);
  void finish_map(int threads);
  ShootSettings settings_;
  int map_ = 0;
  uint64_t used_ = 0;
  uint32_t round_ = kBatchesPerRound;
};

// Shoots both maps as batches of polatsk tasks in rounds of a fixed number of batches, keeping whole
// batches in batch order until each map holds its count: the same photons for any thread count.
// The returned maps are kd-trees (photons::build_kdtree).
// Registers the "photons.batch" polatsk task (idempotent; polatsk-node calls it).
void register_photon_tasks();

// With `cluster` (HOST:PORT), the batches run on that polatsk cluster too: its nodes rebuild the
// scene (scene/remote.h), and the maps are the same bits as on this machine alone.
void shoot(const world::World& w, const ShootSettings& s, int threads, std::vector<Photon>* global,
           std::vector<Photon>* caustic, ShootStats* stats, const ProgressFn& progress = {},
           const std::string& cluster = {});

// Reflected radiance at a hit from the k nearest photons of `tree` within max_radius: Σ f Φ / (π r²)
// with the cone filter (Jensen 2001, §7.2, k = 1.1) when `cone`. Photons arriving from below the
// shading normal's side of wo are skipped.
Color radiance_estimate(const PhotonTree& tree, const Vec3& p, const Vec3& n, const Vec3& wo, const pbs::BSDF& bsdf,
                        int k, float max_radius, bool cone);

// Irradiance at a surface point from the k nearest photons of `tree` within max_radius: Σ Φ / (π r²)
// over the photons arriving on the side of the normal n (shading) and ng (geometric), with the same
// radius rule and filter as radiance_estimate. For a Lambert BSDF of albedo ρ, radiance_estimate is
// ρ/π times this.
Color irradiance_estimate(const PhotonTree& tree, const Vec3& p, const Vec3& n, const Vec3& ng, int k, float max_radius,
                          bool cone);

// Precomputed irradiance at photon positions (Christensen 1999, "Faster photon map global
// illumination"). Every `stride`-th photon of the global map (in its heap order) gets the surface
// normal of the point it was stored at, found again by a ray along its own incoming direction
// (the file stores none), and the irradiance there on the photon's side (irradiance_estimate).
// The result is a kd-tree of records in the Photon layout: position, `power` = E (W/m², RGB),
// `wi` = the unit normal on the side the photons arrived from. Each record is a pure function of
// (world, map, index), computed as polatsk tasks "photons.irradiance" over ranges of photons and
// concatenated in photon order: the same records for any thread count.
// Task ranges of precompute_irradiance over a map of n photons: [begin, end) pairs of a whole
// number of strides (so the records are the same for any range size), and the records of one range
// (each `stride`-th photon from begin).
std::vector<std::pair<uint64_t, uint64_t>> irradiance_ranges(uint64_t n, int stride);
std::vector<Photon> irradiance_records(const world::World& w, const PhotonTree& global, uint64_t begin, uint64_t end,
                                       int stride, int k, float max_radius, bool cone);
std::vector<Photon> precompute_irradiance(const world::World& w, const PhotonTree& global, int stride, int k,
                                          float max_radius, bool cone, int threads);

// The nearest record of `irradiance` (precompute_irradiance) within max_radius of p whose normal
// agrees with n (cosine above 0.9) among the 16 nearest; nullptr when there is none.
const Photon* find_irradiance(const PhotonTree& irradiance, const Vec3& p, const Vec3& n, float max_radius);

struct PhotonMapSettings {
  std::string file;        // a .nyp; empty: shoot in the preparation pass
  int gather_rays = 16;    // final-gather rays per camera sample's diffuse hit
  int k = 100;             // photons per density estimate
  float max_radius = 0.f;  // 0: 1/20 of the scene's bounding-sphere radius
  bool cone = true;
  bool precomputed_irradiance = false;  // gather hits answered from precompute_irradiance's records
  int irradiance_stride = 4;            // every n-th global photon gets a record
  int threads = 0;  // threads of the records made by the constructor (0: all cores); not a scene key
  ShootSettings shoot;
};
PhotonMapSettings parse_photon_map_settings(const nlohmann::json& block, const std::string& file,
                                            const std::string& path);

// The gather radius photon_map uses: `max_radius`, or 1/20 of the scene's bounding radius for 0.
float default_max_radius(const world::World& w, float max_radius);
// What a .nyp's irradiance records were made with (its metadata "irradiance"): stride, k, the
// radius used and the filter.
nlohmann::json irradiance_settings_json(const PhotonMapSettings& s, float max_radius);

class PhotonMapIntegrator : public Integrator {
 public:
  PhotonMapIntegrator() = default;
  PhotonMapIntegrator(const world::World& w, std::vector<Photon> global, std::vector<Photon> caustic,
                      PhotonMapSettings s);
  // Reads integrator.photons (when given); the shooting and the precomputed irradiance are the
  // preparation passes.
  void attach(const world::World& w) override;
  // Rounds of photon shooting (no "photons" file), then the precomputed irradiance records.
  std::optional<PreparationPass> next_pass() const override;
  std::vector<uint8_t> run_pass_task(const world::World& w, uint32_t task) const override;
  void finish_pass(const world::World& w, std::vector<std::vector<uint8_t>> results, int threads) override;
  // Before a shooting round: its (map, first batch); before the records: the global map (unless
  // read from the file); before the tiles: both maps (unless from the file) and the records.
  std::vector<uint8_t> prepared_state() const override;
  void restore_prepared_state(const world::World& w, const uint8_t* data, size_t size) override;
  void render_tile(const world::World& w, const Tile& tile, TileOutput& out) const override;
  std::string name() const override { return "photon_map"; }

 private:
  Color gather(const world::World& w, const Vec3& p, const Vec3& n, const Vec3& ng, const pbs::BSDF& bsdf,
               const Vec3& wo, sampling::Sampler& sampler, uint64_t& rays) const;
  // The global map's radiance at a gather hit: the precomputed irradiance record when enabled and
  // found, the k-nearest density estimate otherwise.
  Color global_radiance(const world::SurfaceInteraction& si, const Vec3& wo, const pbs::BSDF& b) const;
  void prepare_irradiance(const world::World& w);
  void set_maps(std::vector<Photon> global, std::vector<Photon> caustic);
  void set_records(std::vector<Photon> records);
  enum class Stage : uint32_t { shooting = 0, irradiance = 1, tiles = 2 };
  PhotonMapSettings settings_;
  Stage stage_ = Stage::tiles;
  std::unique_ptr<Shooting> shooting_;
  std::unique_ptr<photons::PhotonMapFile> file_;
  std::vector<Photon> global_store_, caustic_store_;
  PhotonTree global_, caustic_;
  std::vector<Photon> irradiance_store_;
  PhotonTree irradiance_;
  float max_radius_ = 1.f;
  bool attached_ = false;  // photons read or shot (attach) or given (constructor)
};

}  // namespace nytr::integrators::photon
