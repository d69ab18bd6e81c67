// integrators/irrcache/irradiance_cache.h — irradiance caching with gradients (Ward, Rubinstein &
// Clear 1988; Ward & Heckbert 1992), neighbour clamping and min/max record spacing (Křivánek et al.
// 2006), records in a uniform grid over their spheres of influence. See modules/integrators/irrcache/README.md.
//
// The cache holds *indirect* irradiance: light that reached a record through at least one
// scattering. Direct light is the direct-lighting module's; the renderer (IrradianceCacheIntegrator)
// adds f_diffuse × E from the cache for the diffuse part of each hit.
//
// A record's hemisphere integral comes from a terminal estimator chosen at run time
// (TerminalEstimator: path tracing, or final gathering over a photon map): the cache is written
// against that interface, not against one algorithm.
#pragma once

#include <cstdint>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "core/progress.h"
#include "integrators/integrator.h"
#include "integrators/photon/photon_map.h"
#include "irradiance/nyi.h"
#include "photons/nyp.h"
#include "world/world.h"

namespace nytr::integrators::irrcache {

using irradiance::Record;

// Radiance arriving at ray.o from -ray.d, less the emission of what the ray hits (so that the
// integral over the hemisphere is the indirect irradiance), and the hit distance (infinity when the
// ray escapes). `query` numbers the estimate (a pure function of (scene seed, query)).
class TerminalEstimator {
 public:
  virtual ~TerminalEstimator() = default;
  virtual Color incident(const world::World& w, const intersect::Ray& ray, uint32_t query, float* dist,
                         uint64_t& rays) const = 0;
  virtual std::string name() const = 0;
};

// Path tracing from the gather ray's hit (the path tracer's radiance query), `samples` paths per ray.
class PathTraceEstimator : public TerminalEstimator {
 public:
  explicit PathTraceEstimator(uint32_t samples = 1) : samples_(samples) {}
  Color incident(const world::World& w, const intersect::Ray& ray, uint32_t query, float* dist,
                 uint64_t& rays) const override;
  std::string name() const override { return "path"; }

 private:
  uint32_t samples_;
};

// Final gathering over a photon map (Jensen 1996; the classic photon-map final gather feeding an
// irradiance cache): the gather ray is followed through specular bounces (up to 8) to its first
// non-specular hit, whose reflected radiance towards the ray's origin is the global map's density
// estimate there (photon::radiance_estimate: k nearest within max_radius, cone or box filter); light
// emitted by a surface met after a specular bounce is added (it is indirect light at the record).
// Implements the radiance-query interface; `incident` is its radiance less the first hit's emission.
class PhotonGatherEstimator : public TerminalEstimator, public RadianceQuery {
 public:
  // `global` must outlive the estimator unless `owned` holds it (photons shot in the preparation
  // pass) or `file` maps it.
  PhotonGatherEstimator(const world::World& w, photons::PhotonTree global, int k, float max_radius, bool cone,
                        std::vector<photons::Photon> owned = {}, std::unique_ptr<photons::PhotonMapFile> file = {});
  Color incident(const world::World& w, const intersect::Ray& ray, uint32_t query, float* dist,
                 uint64_t& rays) const override;
  std::string name() const override { return "photons"; }
  RadianceEstimate radiance(const Vec3& x, const Vec3& omega, float cone_width, float cone_spread, uint32_t query,
                            uint32_t samples) const override;
  // Σ Φ / (π r²) over the k nearest photons arriving on n's side (cone or box filter as set).
  RadianceEstimate irradiance(const Vec3& x, const Vec3& n, uint32_t query, uint32_t samples) const override;
  const photons::PhotonTree& photons() const { return global_; }

 private:
  RadianceEstimate trace(const intersect::Ray& ray, uint32_t query, float* dist) const;
  const world::World* world_;
  std::vector<photons::Photon> owned_;
  std::unique_ptr<photons::PhotonMapFile> file_;
  photons::PhotonTree global_;
  int k_;
  float max_radius_;
  bool cone_;
};

// Settings of baking and lookup, read from the scene's `integrator.indirect` block (SPEC in
// README.md) or set by nytr-irradiance's flags.
struct CacheSettings {
  float accuracy = 0.25f;          // Ward's a: a record is used within error a (smaller: more records)
  int theta_samples = 16;          // M, hemisphere strata in θ; N = round(π M) in φ (Ward & Heckbert)
  int estimator_samples = 1;       // paths per gather ray
  float min_spacing_px = 1.5f;     // R ≥ this many pixel footprints at the record (Křivánek 2006)
  float max_spacing_px = 40.f;     // R ≤ this many pixel footprints
  int coarse_step_px = 32;         // first placement pass: one candidate every 32 pixels
  int fine_step_px = 2;            // last pass
  bool gradients = true;           // rotational and translational gradients in the interpolation
  std::string estimator = "path";  // "path" or "photons"
  // The "photons" estimator: a .nyp (its global map; made for this scene, refused otherwise), or
  // when empty `global_photons` shot before the records; k nearest photons within max_radius (0:
  // 1/20 of the scene's bounding radius, as photon_map), cone filter or box.
  std::string photons;
  int k = 100;
  float max_radius = 0.f;
  bool cone = true;
  uint64_t global_photons = 200000;
  nlohmann::json to_json() const;
};
// Reads the block (InputError naming the JSON path on a bad value); unknown keys warn.
CacheSettings parse_cache_settings(const nlohmann::json& block, const std::string& file, const std::string& path);

// One record at (p, n): M × N stratified cosine-weighted gather rays through the estimator; E, the
// harmonic mean distance and both gradients. `footprint` is a pixel's size at p (world units),
// `index` numbers the record (its gather rays' queries). R is clamped to the spacing limits and to
// E / |∇t E| (the gradient limit, Křivánek 2006).
Record compute_record(const world::World& w, const TerminalEstimator& est, const Vec3& p, const Vec3& n,
                      float footprint, uint32_t index, const CacheSettings& s, uint64_t& rays);

// The records with a uniform grid over their spheres of influence: interpolation with Ward's weights.
// A record can count at (p, n) only where |p − p_i| < a R_i (its weight is at most R_i / |p − p_i|),
// so the grid holds each record in every cell its sphere of radius max_accuracy · R_i touches; a
// lookup at accuracy a ≤ max_accuracy reads one cell (a contiguous run of compact probes, no
// allocation), a larger a scans every record.
class IrradianceCache {
 public:
  IrradianceCache() = default;
  explicit IrradianceCache(std::vector<Record> records, float max_accuracy = 2.f);
  void add(const std::vector<Record>& records);  // rebuilds the grid
  const std::vector<Record>& records() const { return records_; }
  size_t size() const { return records_.size(); }
  float max_accuracy() const { return max_accuracy_; }

  // Ward's interpolation at (p, n) with accuracy a: the weighted mean of the records of weight
  // w > 1/a, each extrapolated by its gradients (when `gradients`). False when no record applies.
  bool interpolate(const Vec3& p, const Vec3& n, float a, bool gradients, Color* E, float* weight_sum = nullptr) const;
  // Neighbour clamping (Křivánek 2006, §3.2): R_i ≤ R_j + |p_i − p_j| for every pair of records
  // whose spheres of influence overlap, applied in index order (deterministic).
  void clamp_neighbours(float a);

 private:
  // What the lookup reads of a record: its centre, R², normal and index (32 bytes).
  struct Probe {
    float p[3];
    float r2;
    float n[3];
    uint32_t index;
  };
  void build();
  glm::ivec3 cell_of(const Vec3& p) const;
  template <class F>
  void candidates(const Vec3& p, float a, F&& fn) const;
  std::vector<Record> records_;
  float max_accuracy_ = 2.f;
  Vec3 lo_{0.f};
  float inv_cell_ = 0.f;
  glm::ivec3 dims_{0};
  std::vector<uint32_t> cell_start_;  // cells + 1 offsets into probes_ (CSR)
  std::vector<Probe> probes_;         // per cell, its records in index order
};

// Ward's weight of record r at (p, n) (0 when r lies in front of p, Ward 1988's test).
float ward_weight(const Record& r, const Vec3& p, const Vec3& n);
// E of record r extrapolated to (p, n) by its gradients (Ward & Heckbert 1992, eq. 3 and 4).
Color extrapolate(const Record& r, const Vec3& p, const Vec3& n);

struct BakeStats {
  uint64_t records = 0, rays = 0, candidates = 0;
  int passes = 0;
  double seconds = 0;
};

// The passes of nytr-irradiance: coarse to fine over the camera's view (like POV-Ray's pretrace),
// each pass's candidates at pixel centres on a grid of step coarse_step_px / 2^k; a candidate whose
// hit is not yet covered by the records of the earlier passes becomes a record, each one polatsk
// task ("irrcache.record": position and normal in, record out). Deterministic for any thread count.
// Registers the "irrcache.record" polatsk task (idempotent; polatsk-node calls it).
void register_irrcache_tasks();

// A record to compute: a candidate of a placement pass (its pixel's hit) not yet covered.
struct RecordCandidate {
  float p[3], n[3];
  float footprint;
  uint32_t index;  // the record's number (its gather rays' queries)
};
// compute_record's record and rays as a task's bytes (task "irrcache.record", and the integrator's
// baking passes).
std::vector<uint8_t> record_bytes(const world::World& w, const TerminalEstimator& est, const RecordCandidate& c,
                                  const CacheSettings& s);

// The placement passes of bake(), as a state machine that bake() and the irrcache integrator's
// preparation passes both drive: each pass's candidates (one task each), then add_records() with
// their results in task order, which adds them, clamps the neighbours, and finds the next pass's
// candidates (serially: camera rays and cache lookups). The candidates are all a pass's tasks need.
class Baking {
 public:
  Baking(const world::World& w, const CacheSettings& s);
  bool done() const { return pass_ >= steps_.size(); }
  size_t pass() const { return pass_; }
  size_t passes() const { return steps_.size(); }
  const std::vector<RecordCandidate>& candidates() const { return candidates_; }
  // RuntimeError for a malformed result.
  void add_records(const std::vector<std::vector<uint8_t>>& results);
  // Sets the pass and its candidates, for a process that runs a pass's tasks only.
  void restore_pass(size_t pass, std::vector<RecordCandidate> candidates);
  IrradianceCache cache;  // looked up and clamped at the settings' accuracy
  BakeStats stats;        // records, rays, candidates, passes (not seconds)

 private:
  void find_candidates();
  const world::World* w_;
  CacheSettings settings_;
  std::vector<int> steps_;
  size_t pass_ = 0;
  std::vector<RecordCandidate> candidates_;
};

// With `cluster` (HOST:PORT) the record tasks run on that polatsk cluster too (its nodes rebuild the
// scene, scene/remote.h): the same records as on this machine alone.
// `estimator`, when given, answers the gather rays (else one is made from the settings).
std::vector<Record> bake(const world::World& w, const CacheSettings& s, int threads, BakeStats* stats,
                         const ProgressFn& progress = {}, const std::string& cluster = {},
                         const TerminalEstimator* estimator = nullptr);

// The key of what indirect irradiance depends on: the scene document without camera, film,
// integrator and seed, each material by the nodes its light depends on (those reachable from its
// output below any effect nodes: re-tuned effects keep the key), and the hashes of the geometry it
// loads; the document's other files (textures, lights' files) count by the hash of their bytes, not
// their names, so a cluster node's cached copies give the same key. Records of a cache or photons of
// a map made for another key are refused (exit 3).
std::string scene_key(const world::World& w);

// The estimator named in the settings ("path" or "photons"); UsageError listing the names for
// another. "photons" reads the .nyp named by s.photons (resolved against the scene's directory;
// InputError, exit 3, for a file made for another scene or without a global map) or shoots
// s.global_photons with `threads`.
std::unique_ptr<TerminalEstimator> make_estimator(const world::World& w, const CacheSettings& s, int threads = 0);

// Direct light by light sampling at every non-specular hit, the diffuse part of indirect light from
// the cache (f_diffuse × E), glossy and specular lobes by recursion (to `specular_depth`). Reads
// its cache from `integrator.indirect.file` or bakes one when none is given (the preparation pass).
class IrradianceCacheIntegrator : public Integrator {
 public:
  IrradianceCacheIntegrator() = default;
  IrradianceCacheIntegrator(const world::World& w, IrradianceCache cache, CacheSettings s);
  // Reads the cache named by integrator.indirect.file (when given); baking it (and shooting the
  // photons of a "photons" estimator without a file) are the preparation passes.
  void attach(const world::World& w) override;
  std::optional<PreparationPass> next_pass() const override;
  std::vector<uint8_t> run_pass_task(const world::World& w, uint32_t task) const override;
  void finish_pass(const world::World& w, std::vector<std::vector<uint8_t>> results, int threads) override;
  // Before a shooting round: its (map, first batch); before a placement pass: its number and
  // candidates; before the tiles: the records. With photons shot here, those too (after shooting).
  std::vector<uint8_t> prepared_state() const override;
  void restore_prepared_state(const world::World& w, const uint8_t* data, size_t size) override;
  void render_tile(const world::World& w, const Tile& tile, TileOutput& out) const override;
  // The light of its camera paths from a query's ray, with this cache (after attach()).
  std::unique_ptr<RadianceQuery> radiance_query(const world::World& w) const override;
  std::string name() const override { return "irrcache"; }
  const IrradianceCache& cache() const { return cache_; }

 private:
  void set_shot_photons(const world::World& w, std::vector<photons::Photon> global);
  enum class Stage : uint32_t { shooting = 0, baking = 1, tiles = 2 };
  IrradianceCache cache_;
  CacheSettings settings_;
  std::unique_ptr<TerminalEstimator> fallback_;  // also the baking passes' estimator
  bool made_ = false;                            // made with its cache
  bool cache_file_ = false;                      // the records come from integrator.indirect.file
  Stage stage_ = Stage::tiles;
  std::unique_ptr<photon::Shooting> shooting_;
  std::vector<photons::Photon> shot_;  // the photons a "photons" estimator shot here (empty: none)
  std::unique_ptr<Baking> baking_;
};

}  // namespace nytr::integrators::irrcache
