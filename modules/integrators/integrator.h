// integrators/integrator.h — the interface every light-transport algorithm implements, and the
// registry that makes them run-time modules (DESIGN.md §4; modules/integrators/README.md).
//
// An integrator is made from its own settings (the scene's `integrator` object, read through
// scene::Params: a wrong value is an InputError naming its JSON path, an unknown key a warning) at
// scene load, before the world is built. It then renders tiles: the samples of a rectangle of
// pixels into a film tile, plus splats (contributions to other pixels: integrators/splat.h). A tile
// must be a pure function of (world, tile, sample range, the prepared state of its preparation passes):
// samples come from sampling::Sampler, which depends only on (seed, pixel, sample index,
// dimension), so tiles may run in any order, on any thread or machine, and the image is the same
// bits. Each integrator lives in its own folder (pt/, lt/, bdpt/, whitted/) and registers in
// registry.cpp.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "core/math.h"

namespace nytr::film {
class Film;
struct EffectSample;
}  // namespace nytr::film
namespace nytr::world {
struct World;
}
namespace nytr::scene {
class Params;
struct SceneDesc;
}  // namespace nytr::scene

namespace nytr::integrators {

class Splats;
class RadianceQuery;

struct Tile {
  int x0, y0, x1, y1;         // pixel rectangle [x0, x1) x [y0, y1)
  uint32_t sample_begin = 0;  // sample indices [begin, end) of every pixel
  uint32_t sample_end = 1;
};

// What a tile task counted. Sent with the tile's film as explicit little-endian fields with a
// checksum ("NYTS", u32 version, u64 camera_samples, rays, light_paths, nonfinite); deserialize()
// validates and throws InputError ("tile stats", "byte N").
struct TileStats {
  uint64_t camera_samples = 0;
  uint64_t rays = 0;         // every ray traced: camera, bounce, shadow and connection rays
  uint64_t light_paths = 0;  // light subpaths traced (lt, bdpt)
  uint64_t nonfinite = 0;    // contributions that were NaN or infinite, dropped (a bug upstream)
  TileStats& operator+=(const TileStats& o);
  bool operator==(const TileStats&) const = default;
  std::vector<uint8_t> serialize() const;
  static TileStats deserialize(const uint8_t* data, size_t size);
};

// Where a tile's results go.
struct TileOutput {
  film::Film& film;  // covers at least the tile, in image pixel coordinates
  Splats& splats;    // contributions to any pixel of the image
  TileStats& stats;
};

// A pass run before the tiles (photon shooting, cache baking): `tasks` independent tasks, run as
// polatsk tasks ("render.prepare") like the tiles, each by Integrator::run_pass_task; their results,
// in task-id order, go to Integrator::finish_pass once all are done (serially, on the render's
// thread), which keeps whatever later passes and the tiles need.
struct PreparationPass {
  std::string name;  // in logs and progress ("photons")
  uint32_t tasks = 0;
  // The expected run time of one task, in units the integrator keeps the same over all its passes
  // (a cluster learns seconds per unit per node and places the tasks by it: polatsk::Task::cost).
  float task_cost = 1.f;
};

// The life cycle (modules/integrators/README.md): made from its settings; attach(world); then, as
// long as next_pass() returns a pass, that pass's tasks (run_pass_task, anywhere) and its
// finish_pass (here); then render_tile for every tile, anywhere.
//
// The preparation product. What the passes have made so far is the integrator's *prepared state*.
// A render on a polatsk cluster does not run finish_pass on the nodes: before each pass and before
// the tiles the render driver takes prepared_state() on its own machine, publishes the bytes as a
// blob (content-hashed: it crosses the network once per node), and names it in the tasks'
// arguments; a node restores it with restore_prepared_state() into an integrator it made from the
// same scene and attached, and runs the tasks with that (the tool's own process runs its share on
// this integrator, and calls finish_pass only once none of them runs). So:
// * prepared_state() holds everything the next pass's tasks (or, when next_pass() is empty, the
//   tiles and extra_layers()) read of what earlier passes made, and what next_pass() depends on:
//   an integrator restored from it returns the same next_pass() and its run_pass_task / render_tile
//   return the same bytes. It may leave out what only later finish_pass calls need (the
//   coordinator's integrator keeps that); empty means "nothing beyond attach()".
// * restore_prepared_state() is called once, on an integrator just attached to the same world; it
//   validates what it reads (a magic number, version and sizes; integrators/prepared_state.h does it
//   with a checksum) and throws RuntimeError on malformed bytes, never reading past them.
// * attach() must be cheap and must not run the preparation itself (every node calls it): the work
//   belongs in passes, which run on the render's pool (`--threads`, `--cluster`).
// Locally (no cluster) the state is never serialised: the tasks use this integrator directly.
class Integrator {
 public:
  virtual ~Integrator() = default;
  virtual std::string name() const = 0;
  // Called once the world is built, before the preparation passes.
  virtual void attach(const world::World& world) { (void)world; }
  // The next pass to run, or none once the tiles can run (the default: no passes). Called after
  // attach() and after each finish_pass(); a pure function of the prepared state.
  virtual std::optional<PreparationPass> next_pass() const { return std::nullopt; }
  // Task `task` of the pass next_pass() returns: a pure function of (world, task, prepared state),
  // called concurrently from many threads and machines.
  virtual std::vector<uint8_t> run_pass_task(const world::World& world, uint32_t task) const;
  // The results of that pass's tasks in task-id order; keeps what later passes and the tiles need.
  // `threads` is the render's budget (its --threads; 0: every core) for parallel loops run here
  // (a kd-tree build); the product must be the same bits for any value.
  virtual void finish_pass(const world::World& world, std::vector<std::vector<uint8_t>> results, int threads);
  // The prepared state as bytes (above). Empty by default.
  virtual std::vector<uint8_t> prepared_state() const { return {}; }
  // Restores prepared_state()'s bytes (above). The default accepts empty bytes only.
  virtual void restore_prepared_state(const world::World& world, const uint8_t* data, size_t size);
  // Renders one tile. Called concurrently from many threads after the passes have finished.
  virtual void render_tile(const world::World& world, const Tile& tile, TileOutput& out) const = 0;
  // Radiance layers written beside the film's own (EXR layer names, e.g. bdpt's "strategy.s2t1"),
  // filled through Splats::add_layer_only / add with a layer index into this list.
  virtual std::vector<std::string> extra_layers() const { return {}; }
  // Radiance queries answered as this integrator renders, with what its preparation passes made
  // (the irradiance cache's records), for path C live's light queries; valid while the integrator
  // lives. Null (the default): make_radiance_query's (path tracing).
  virtual std::unique_ptr<RadianceQuery> radiance_query(const world::World& world) const;
};

// The radiance-query interface (path C live, the final gather, tests): estimates of the light
// arriving at a point, from any integrator that can answer it. Every estimate is a pure function of
// (scene seed, query number, sample count), so callers may ask for any points in any order on any
// thread.
struct RadianceEstimate {
  Color L{0.f}, emission{0.f}, direct{0.f}, indirect{0.f};  // means; direct + indirect + emission = L
  // The light breakdown at the first hit, as the film's effect channels (film::EffectSample).
  Color direct_diffuse{0.f}, direct_specular{0.f}, indirect_diffuse{0.f}, indirect_specular{0.f};
  Color unshadowed{0.f}, diffuse_albedo{0.f};
  std::vector<Color> groups;  // per light group, summing to L
  bool hit = false;           // radiance(): false when the ray escaped (L = what the environment sends)
  uint64_t rays = 0;

  // Adds one sample's values (its light breakdown from `fx`, its groups from `sample_groups`, as many
  // as `groups`); divide(n) then turns the sums of n samples into means.
  void add_sample(const Color& sample_L, const Color& sample_emission, const Color& sample_direct,
                  const Color& sample_indirect, const film::EffectSample& fx, const std::vector<Color>& sample_groups);
  void divide(uint32_t samples);
};
class RadianceQuery {
 public:
  virtual ~RadianceQuery() = default;
  // Radiance arriving at x from direction ω: the light leaving the first surface along the ray
  // (x, ω) back towards x (the ray's origin x, direction ω pointing away from x). `cone_width` and
  // `cone_spread` give the ray's texture footprint.
  virtual RadianceEstimate radiance(const Vec3& x, const Vec3& omega, float cone_width, float cone_spread,
                                    uint32_t query, uint32_t samples) const = 0;
  // Irradiance at x on the side of unit normal n: ∫ L cos dω over the hemisphere (W/m²), by
  // cosine-weighted directions each estimated with radiance() (one sample each).
  virtual RadianceEstimate irradiance(const Vec3& x, const Vec3& n, uint32_t query, uint32_t samples) const = 0;
};

struct SettingDoc {
  std::string key, type, default_value, doc;
};

struct IntegratorInfo {
  std::string name, doc;
  bool unbiased = true;  // converges to the rendering equation's solution (tested against references)
  // The integrator's own keys of the `integrator` object, beyond the shared ones (common_settings()).
  std::vector<SettingDoc> settings;
  // Reads the settings (throws InputError naming the JSON path); does not report unused keys.
  std::function<std::unique_ptr<Integrator>(const scene::Params& settings)> make;
  // Radiance queries, for integrators that answer them (null otherwise).
  std::function<std::unique_ptr<RadianceQuery>(const world::World& world)> query;
  // Whether it writes the light breakdown (film::EffectSample: the fx.* channels of
  // film.effect_channels). A scene that asks for the channels from one that does not is refused:
  // the channels would be written, and black.
  bool breakdown = false;
  // Whether its light-group layers sum to the beauty (every contribution knows its light). A scene
  // with light_groups is refused by one whose estimates do not (photon density, a cache's
  // irradiance): its layers would silently miss that light.
  bool light_groups = true;
};

const std::vector<IntegratorInfo>& integrator_registry();
// The keys every integrator shares (scene::IntegratorDesc): type, max_depth, rr_depth, clamp,
// filter.
const std::vector<SettingDoc>& common_settings();
// Throws UsageError listing the valid names.
const IntegratorInfo& integrator_info(const std::string& name);
std::string integrator_names();
// The integrator the scene's `integrator` object asks for, made from its settings: an unknown type
// is an InputError at /integrator/type, bad values InputErrors at their paths; unread keys are
// warned about (scene::Params::report_unused). Needs only the scene description: call it before
// building the world, so that bad settings fail before any BVH is built.
std::unique_ptr<Integrator> configure(const scene::SceneDesc& desc);
// A radiance query for the world by the integrator of that name ("pt" answers; others throw
// UsageError).
std::unique_ptr<RadianceQuery> make_radiance_query(const world::World& world, const std::string& name = "pt");
// `nytr-render --list integrators` and `--describe NAME` (UsageError for an unknown name).
std::string list_integrators_text();
std::string describe_integrator_text(const std::string& name);

}  // namespace nytr::integrators
