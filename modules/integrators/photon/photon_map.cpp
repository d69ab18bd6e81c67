#include "integrators/photon/photon_map.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>

#include "core/check.h"
#include "core/error.h"
#include "core/file.h"
#include "core/log.h"
#include "film/film.h"
#include "integrators/irrcache/irradiance_cache.h"
#include "integrators/photon/photon_path.h"
#include "integrators/prepared_state.h"
#include "integrators/primary_hit.h"
#include "polatsk/pool.h"
#include "sampling/warps.h"
#include "scene/params.h"
#include "scene/remote.h"

namespace nytr::integrators::photon {

nlohmann::json ShootSettings::to_json() const {
  return {{"global_photons", global_photons},
          {"caustic_photons", caustic_photons},
          {"paths_per_batch", paths_per_batch},
          {"max_depth", max_depth}};
}

std::vector<Photon> shoot_batch(const world::World& w, int map, uint32_t batch, const ShootSettings& s,
                                uint64_t& rays) {
  std::vector<Photon> out;
  if (w.lights.size() == 0) return out;
  sampling::Sampler sampler(w.desc.seed, s.paths_per_batch);
  for (uint32_t path = 0; path < s.paths_per_batch; ++path) {
    // Photon paths number their own "pixels": row -3 (global) and -4 (caustic), column = batch.
    sampler.start(IVec2(int(batch & 0x7fffffffu), -3 - map), path);
    rays += trace_photon_path(w, sampler, s.max_depth, [&](const PhotonHit& h) {
      // The caustic map keeps paths L S+ D only and ends each path at its first non-specular hit.
      if (map == 0 || (h.depth > 0 && h.specular_chain))
        out.push_back(Photon{{h.si.P.x, h.si.P.y, h.si.P.z},
                             uint32_t(std::min(h.depth + 1, 255)) << 8,
                             {h.flux.r, h.flux.g, h.flux.b},
                             {h.wo.x, h.wo.y, h.wo.z}});
      return map == 0;
    });
  }
  return out;
}

std::vector<uint8_t> shoot_batch_bytes(const world::World& w, int map, uint32_t batch, const ShootSettings& s) {
  uint64_t rays = 0;
  std::vector<Photon> ph = shoot_batch(w, map, batch, s, rays);
  std::vector<uint8_t> out(8 + ph.size() * sizeof(Photon));
  std::memcpy(out.data(), &rays, 8);
  if (!ph.empty()) std::memcpy(out.data() + 8, ph.data(), ph.size() * sizeof(Photon));
  return out;
}

Shooting::Shooting(const ShootSettings& s) : settings_(s) { start_map(0); }

uint64_t Shooting::target() const { return map_ == 0 ? settings_.global_photons : settings_.caustic_photons; }

// A map whose count is 0 is done at once (no round): on to the next.
void Shooting::start_map(int map) {
  map_ = map;
  used_ = 0;
  round_ = kBatchesPerRound;
  (map_ == 0 ? global : caustic).clear();
  while (map_ < 2 && target() == 0) finish_map(0);
}

void Shooting::finish_map(int threads) {
  std::vector<Photon>& dest = map_ == 0 ? global : caustic;
  const uint64_t emitted = used_ * settings_.paths_per_batch;
  (map_ == 0 ? stats.emitted_global : stats.emitted_caustic) = emitted;
  // Each path carried the light's flux over its densities: the map's photons share it out over
  // every path emitted for the map (stored or not).
  const float inv = 1.f / float(std::max<uint64_t>(1, emitted));
  for (Photon& ph : dest)
    for (float& c : ph.power) c *= inv;
  stats.batches += used_;
  photons::build_kdtree(dest, threads);
  ++map_;
  used_ = 0;
}

void Shooting::add_round(const std::vector<std::vector<uint8_t>>& results, int threads) {
  NYTR_CHECK(!done() && results.size() == round_);
  std::vector<Photon>& dest = map_ == 0 ? global : caustic;
  const uint64_t target = this->target();
  // A scene that stores nothing in a map (no caustics) stops after emitting 64 paths per photon asked.
  const uint64_t max_batches = std::max<uint64_t>(1, 64 * target / settings_.paths_per_batch + 1);
  bool full = false;
  for (uint32_t b = 0; b < round_ && !full; ++b) {  // batch order: any thread count
    const std::vector<uint8_t>& bytes = results[b];
    if (bytes.size() < 8)
      throw RuntimeError("photons.batch: malformed result (" + std::to_string(bytes.size()) + " bytes)");
    uint64_t rays;
    std::memcpy(&rays, bytes.data(), 8);
    const std::vector<Photon> ph = polatsk::result_as_vector<Photon>(std::span(bytes).subspan(8));
    dest.insert(dest.end(), ph.begin(), ph.end());
    stats.rays += rays;
    ++used_;
    full = dest.size() >= target || used_ >= max_batches;
  }
  if (full) {
    finish_map(threads);
    if (map_ < 2) start_map(map_);
    return;
  }
  // The next round: the batches the yield so far says are still needed, 10 % more (one round short
  // would cost a whole barrier), at least the first round's count; four times the batches so far
  // while none stored anything.
  const uint64_t kept = dest.size();
  const double need = kept > 0 ? 1.1 * double(target - kept) * double(used_) / double(kept) + 1.0 : 4.0 * double(used_);
  const double most = double(std::min<uint64_t>(kMaxBatchesPerRound, max_batches - used_));
  round_ = uint32_t(std::max(1.0, std::min(most, std::max(double(kBatchesPerRound), std::ceil(need)))));
}

void Shooting::restore_round(int map, uint64_t first_batch, uint32_t batches) {
  if (map < 0 || map > 2) throw RuntimeError("photon shooting: no map " + std::to_string(map));
  if (batches < 1 || batches > kMaxBatchesPerRound)
    throw RuntimeError("photon shooting: a round of " + std::to_string(batches) + " batches");
  map_ = map;
  used_ = first_batch;
  round_ = batches;
}

namespace {

struct BatchArgs {
  polatsk::BlobId job;
  uint32_t map, batch;
};

struct ShootJob {
  const world::World* world;
  std::unique_ptr<world::World> owned;  // on a cluster node: the world rebuilt from the blob
  ShootSettings settings;
};

// On a cluster node: the world as the tool built it and the shooting settings.
std::shared_ptr<const ShootJob> rebuild_job(polatsk::BlobStore& blobs, const polatsk::BlobStore::Bytes& bytes) {
  scene::RemoteScene remote = scene::rebuild_remote_scene(blobs, bytes, "photons.batch");
  const nlohmann::json& x = remote.extra;
  auto job = std::make_shared<ShootJob>();
  try {
    job->settings.global_photons = x.at("global_photons").get<uint64_t>();
    job->settings.caustic_photons = x.at("caustic_photons").get<uint64_t>();
    job->settings.paths_per_batch = x.at("paths_per_batch").get<uint32_t>();
    job->settings.max_depth = x.at("max_depth").get<int>();
  } catch (const nlohmann::json::exception&) {
    throw RuntimeError("photons.batch: the scene blob has no shooting settings");
  }
  job->owned = world::build_world(std::move(remote.desc));
  job->world = job->owned.get();
  return job;
}

std::vector<uint8_t> batch_task(polatsk::TaskContext& ctx, const polatsk::TaskArgs& args) {
  BatchArgs a = args.as<BatchArgs>();
  auto job = ctx.blobs().materialise<ShootJob>(
      a.job, [&ctx](const polatsk::BlobStore::Bytes& bytes) { return rebuild_job(ctx.blobs(), bytes); });
  return shoot_batch_bytes(*job->world, int(a.map), a.batch, job->settings);
}

void register_tasks() {
  static const bool once = [] {
    polatsk::register_task("photons.batch", batch_task);
    return true;
  }();
  (void)once;
}

}  // namespace

void register_photon_tasks() { register_tasks(); }

void shoot(const world::World& w, const ShootSettings& s, int threads, std::vector<Photon>* global,
           std::vector<Photon>* caustic, ShootStats* stats, const ProgressFn& progress, const std::string& cluster) {
  register_tasks();
  auto t0 = std::chrono::steady_clock::now();
  auto pool = polatsk::make_pool({threads, cluster, nullptr});
  // Locally a key for the pre-seeded job; on a cluster the scene its nodes rebuild.
  const std::string identity = cluster.empty() ? "photons|" + irrcache::scene_key(w) + "|" + s.to_json().dump() + "|" +
                                                     std::to_string(w.desc.seed)
                                               : scene::remote_scene_blob(w.desc, pool->blobs(), s.to_json());
  polatsk::BlobId id = pool->blobs().put(identity.data(), identity.size());
  auto job = std::make_shared<ShootJob>();
  job->world = &w;
  job->settings = s;
  pool->blobs().put_materialised<ShootJob>(id, job);
  Shooting shooting(s);
  while (!shooting.done()) {
    const int map = shooting.map();
    const uint64_t first = shooting.first_batch();
    std::vector<polatsk::Task> tasks;
    for (uint32_t b = 0; b < shooting.round_batches(); ++b)
      tasks.push_back({"photons.batch", polatsk::TaskArgs::of(BatchArgs{id, uint32_t(map), uint32_t(first + b)}),
                       float(s.paths_per_batch)});
    std::vector<std::vector<uint8_t>> results(shooting.round_batches());
    const size_t stored = (map == 0 ? shooting.global : shooting.caustic).size();
    const uint64_t target = shooting.target();
    polatsk::RunStatus status = pool->run(
        std::move(tasks), [&](polatsk::TaskId tid, std::vector<uint8_t> bytes) { results[tid] = std::move(bytes); },
        [&](double f, const std::string&) {
          const double frac = std::min(1.0, (double(stored) + f) / double(std::max<uint64_t>(1, target)));
          return progress ? progress(0.5 * map + 0.5 * frac, "photons") : true;
        });
    if (status == polatsk::RunStatus::cancelled) throw polatsk::Cancelled();
    shooting.add_round(results, threads);
  }
  *global = std::move(shooting.global);
  *caustic = std::move(shooting.caustic);
  ShootStats st = shooting.stats;
  st.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (stats) *stats = st;
}

Color radiance_estimate(const PhotonTree& tree, const Vec3& p, const Vec3& n, const Vec3& wo, const pbs::BSDF& bsdf,
                        int k, float max_radius, bool cone) {
  thread_local std::vector<photons::Neighbour> nb;
  tree.k_nearest(p, size_t(k), max_radius * max_radius, nb);
  if (nb.empty()) return Color(0.f);
  // Fewer than k photons inside the search radius: their density is over the whole search disc (the
  // farthest one's distance would make a lone photon a bright spot).
  const float r2 = nb.size() < size_t(k) ? max_radius * max_radius : std::max(nb.back().dist2, 1e-12f);
  const float r = std::sqrt(r2);
  constexpr float kCone = 1.1f;
  const bool front = glm::dot(wo, n) >= 0.f;
  Color sum(0.f);
  for (const photons::Neighbour& x : nb) {
    const Photon& ph = tree[x.index];
    const Vec3 wi = ph.direction();
    if ((glm::dot(wi, n) >= 0.f) != front && !(bsdf.flags() & pbs::kTransmission)) continue;
    Color c = bsdf.f(wo, wi) * ph.flux();
    if (cone) c *= 1.f - std::sqrt(x.dist2) / (kCone * r);
    sum += c;
  }
  float norm = kPi * r2;
  if (cone) norm *= 1.f - 2.f / (3.f * kCone);
  return sum / norm;
}

Color irradiance_estimate(const PhotonTree& tree, const Vec3& p, const Vec3& n, const Vec3& ng, int k, float max_radius,
                          bool cone) {
  if (tree.size() == 0) return Color(0.f);
  thread_local std::vector<photons::Neighbour> nb;
  tree.k_nearest(p, size_t(k), max_radius * max_radius, nb);
  if (nb.empty()) return Color(0.f);
  const float r2 = nb.size() < size_t(k) ? max_radius * max_radius : std::max(nb.back().dist2, 1e-12f);
  const float r = std::sqrt(r2);
  constexpr float kCone = 1.1f;
  Color sum(0.f);
  for (const photons::Neighbour& x : nb) {
    const Photon& ph = tree[x.index];
    const Vec3 wi = ph.direction();
    if (glm::dot(wi, n) < 0.f || !(glm::dot(wi, ng) > 0.f)) continue;  // the other side
    Color c = ph.flux();
    if (cone) c *= 1.f - std::sqrt(x.dist2) / (kCone * r);
    sum += c;
  }
  float norm = kPi * r2;
  if (cone) norm *= 1.f - 2.f / (3.f * kCone);
  return sum / norm;
}

namespace {

struct IrradianceJob {
  const world::World* world;
  PhotonTree global;
  int stride, k;
  float max_radius;
  bool cone;
};

struct IrradianceArgs {
  polatsk::BlobId job;
  uint64_t begin, end;  // photon indices of the global map
};

// One record: the photon's surface found again along its incoming ray (it was stored where a ray
// arriving along -wi hit; the segment from p + ε wi back to p is the end of that ray, so its first
// hit is the photon's surface), the normal on the photon's side, and the irradiance there.
bool irradiance_record(const world::World& w, const PhotonTree& global, size_t i, int k, float max_radius, bool cone,
                       Photon* out) {
  const Photon& ph = global[i];
  const Vec3 p = ph.position(), wi = ph.direction();
  const float eps = 1e-4f * std::max(1e-3f, w.lights.scene_radius());
  intersect::Ray ray{p + eps * wi, -wi, 0.f, 2.f * eps};
  intersect::Hit hit;
  if (!w.intersector->intersect(ray, hit)) return false;
  const world::SurfaceInteraction si = w.interaction(ray, hit);
  const Vec3 ng = glm::dot(si.Ng, wi) < 0.f ? -si.Ng : si.Ng;
  const Vec3 n = glm::dot(si.N, ng) < 0.f ? -si.N : si.N;
  const Color E = irradiance_estimate(global, p, n, ng, k, max_radius, cone);
  if (!is_finite(E)) return false;
  *out = Photon{{p.x, p.y, p.z}, 0u, {E.r, E.g, E.b}, {n.x, n.y, n.z}};
  return true;
}

std::vector<uint8_t> irradiance_task(polatsk::TaskContext& ctx, const polatsk::TaskArgs& args) {
  IrradianceArgs a = args.as<IrradianceArgs>();
  auto job = ctx.blobs().materialise<IrradianceJob>(
      a.job, [](const polatsk::BlobStore::Bytes&) -> std::shared_ptr<const IrradianceJob> {
        throw RuntimeError("photons.irradiance: the task runs in the process that holds the photons");
      });
  return polatsk::result_of_span<Photon>(
      irradiance_records(*job->world, job->global, a.begin, a.end, job->stride, job->k, job->max_radius, job->cone));
}

void register_irradiance_task() {
  static const bool once = [] {
    polatsk::register_task("photons.irradiance", irradiance_task);
    return true;
  }();
  (void)once;
}

}  // namespace

std::vector<std::pair<uint64_t, uint64_t>> irradiance_ranges(uint64_t n, int stride) {
  const uint64_t chunk = uint64_t(std::max(1, stride)) * 1024;
  std::vector<std::pair<uint64_t, uint64_t>> ranges;
  for (uint64_t b = 0; b < n; b += chunk) ranges.emplace_back(b, std::min<uint64_t>(b + chunk, n));
  return ranges;
}

std::vector<Photon> irradiance_records(const world::World& w, const PhotonTree& global, uint64_t begin, uint64_t end,
                                       int stride, int k, float max_radius, bool cone) {
  std::vector<Photon> out;
  Photon rec;
  for (uint64_t i = begin; i < end && i < global.size(); i += uint64_t(std::max(1, stride)))
    if (irradiance_record(w, global, size_t(i), k, max_radius, cone, &rec)) out.push_back(rec);
  return out;
}

std::vector<Photon> precompute_irradiance(const world::World& w, const PhotonTree& global, int stride, int k,
                                          float max_radius, bool cone, int threads) {
  register_irradiance_task();
  std::vector<Photon> records;
  if (global.size() == 0) return records;
  auto pool = polatsk::make_pool({threads, {}, nullptr});
  const std::string identity = "photons.irradiance";  // the pool is this call's own
  polatsk::BlobId id = pool->blobs().put(identity.data(), identity.size());
  auto job = std::make_shared<IrradianceJob>(IrradianceJob{&w, global, std::max(1, stride), k, max_radius, cone});
  pool->blobs().put_materialised<IrradianceJob>(id, job);
  std::vector<polatsk::Task> tasks;
  for (auto [b, e] : irradiance_ranges(global.size(), job->stride))
    tasks.push_back({"photons.irradiance", polatsk::TaskArgs::of(IrradianceArgs{id, b, e})});
  std::vector<std::vector<Photon>> results(tasks.size());
  polatsk::RunStatus status = pool->run(std::move(tasks), [&](polatsk::TaskId tid, std::vector<uint8_t> bytes) {
    results[tid] = polatsk::result_as_vector<Photon>(bytes);
  });
  if (status == polatsk::RunStatus::cancelled) throw polatsk::Cancelled();
  for (const auto& r : results) records.insert(records.end(), r.begin(), r.end());  // photon order
  photons::build_kdtree(records, threads);
  return records;
}

const Photon* find_irradiance(const PhotonTree& irradiance, const Vec3& p, const Vec3& n, float max_radius) {
  thread_local std::vector<photons::Neighbour> nb;
  irradiance.k_nearest(p, 16, max_radius * max_radius, nb);
  for (const photons::Neighbour& x : nb)  // nearest first
    if (glm::dot(irradiance[x.index].direction(), n) > 0.9f) return &irradiance[x.index];
  return nullptr;
}

PhotonMapSettings parse_photon_map_settings(const nlohmann::json& block, const std::string& file,
                                            const std::string& path) {
  PhotonMapSettings s;
  if (block.is_null()) return s;
  if (!block.is_object()) throw InputError(file, path, "expected an object");
  scene::Params p(block, file, path);
  if (p.has("type")) (void)p.get_string("type");
  s.file = p.get_string("photons", "");
  s.gather_rays = p.get_int("gather_rays", s.gather_rays, 1, 4096);
  s.k = p.get_int("k", s.k, 1, 100000);
  s.max_radius = p.get_float("max_radius", s.max_radius, 0.f);
  const std::string filter = p.get_string("density_filter", "cone");
  if (filter != "cone" && filter != "box") p.fail("density_filter", "expected \"cone\" or \"box\"");
  s.cone = filter == "cone";
  s.precomputed_irradiance = p.get_bool("precomputed_irradiance", false);
  s.irradiance_stride = p.get_int("irradiance_stride", s.irradiance_stride, 1, 1 << 20);
  s.shoot.global_photons = uint64_t(p.get_int("global_photons", int(s.shoot.global_photons), 1, 1 << 30));
  s.shoot.caustic_photons = uint64_t(p.get_int("caustic_photons", int(s.shoot.caustic_photons), 0, 1 << 30));
  return s;  // unknown keys of the integrator block are reported by the scene parser
}

float default_max_radius(const world::World& w, float r) { return r > 0.f ? r : 0.05f * w.lights.scene_radius(); }

nlohmann::json irradiance_settings_json(const PhotonMapSettings& s, float max_radius) {
  return {{"stride", s.irradiance_stride},
          {"k", s.k},
          {"max_radius", double(max_radius)},
          {"density_filter", s.cone ? "cone" : "box"}};
}

void PhotonMapIntegrator::attach(const world::World& w) {
  if (attached_) return;  // made with its photons
  attached_ = true;
  const nlohmann::json& d = w.desc.document;
  static const nlohmann::json none;
  auto it = d.find("integrator");
  settings_ = parse_photon_map_settings(it == d.end() ? none : *it, w.desc.file, "/integrator");
  max_radius_ = default_max_radius(w, settings_.max_radius);
  if (!settings_.file.empty()) {
    const std::string path = resolve_path(w.desc.base_dir, settings_.file);
    file_ = std::make_unique<photons::PhotonMapFile>(photons::PhotonMapFile::open(path));
    file_->require_scene(irrcache::scene_key(w));
    global_ = file_->global();
    caustic_ = file_->caustic();
    stage_ = settings_.precomputed_irradiance && global_.size() > 0 ? Stage::irradiance : Stage::tiles;
    // Records the file holds, made with these settings, need no pass (nytr-photons --irradiance).
    if (stage_ == Stage::irradiance && file_->irradiance().size() > 0) {
      if (file_->info().irradiance == irradiance_settings_json(settings_, max_radius_)) {
        irradiance_ = file_->irradiance();
        stage_ = Stage::tiles;
        log::debug("precomputed irradiance: " + std::to_string(irradiance_.size()) + " records read from " + path);
      } else {
        log::info("the irradiance records of " + path + " were made with " + file_->info().irradiance.dump() +
                  ", not " + irradiance_settings_json(settings_, max_radius_).dump() + ": computing them");
      }
    }
  } else {
    shooting_ = std::make_unique<Shooting>(settings_.shoot);
    stage_ = Stage::shooting;
  }
}

std::optional<PreparationPass> PhotonMapIntegrator::next_pass() const {
  switch (stage_) {
    case Stage::shooting:
      return PreparationPass{shooting_->map() == 0 ? "photons (global)" : "photons (caustic)",
                             shooting_->round_batches(), float(settings_.shoot.paths_per_batch)};
    case Stage::irradiance:
      // A record (a ray and a k-nearest search) costs about what a photon path does.
      return PreparationPass{"precomputed irradiance",
                             uint32_t(irradiance_ranges(global_.size(), settings_.irradiance_stride).size()), 1024.f};
    case Stage::tiles:
      break;
  }
  return std::nullopt;
}

std::vector<uint8_t> PhotonMapIntegrator::run_pass_task(const world::World& w, uint32_t task) const {
  if (stage_ == Stage::shooting)
    return shoot_batch_bytes(w, shooting_->map(), uint32_t(shooting_->first_batch() + task), settings_.shoot);
  NYTR_CHECK(stage_ == Stage::irradiance);
  const auto ranges = irradiance_ranges(global_.size(), settings_.irradiance_stride);
  NYTR_CHECK(task < ranges.size());
  return polatsk::result_of_span<Photon>(irradiance_records(w, global_, ranges[task].first, ranges[task].second,
                                                            settings_.irradiance_stride, settings_.k, max_radius_,
                                                            settings_.cone));
}

void PhotonMapIntegrator::finish_pass(const world::World& w, std::vector<std::vector<uint8_t>> results, int threads) {
  (void)w;
  if (stage_ == Stage::shooting) {
    shooting_->add_round(results, threads);
    if (!shooting_->done()) return;
    set_maps(std::move(shooting_->global), std::move(shooting_->caustic));
    shooting_.reset();
    log::info("photons shot in the preparation pass: " + std::to_string(global_.size()) + " global, " +
              std::to_string(caustic_.size()) + " caustic");
    stage_ = settings_.precomputed_irradiance && global_.size() > 0 ? Stage::irradiance : Stage::tiles;
    return;
  }
  NYTR_CHECK(stage_ == Stage::irradiance);
  std::vector<Photon> records;
  for (const auto& r : results) {  // photon order
    const std::vector<Photon> part = polatsk::result_as_vector<Photon>(r);
    records.insert(records.end(), part.begin(), part.end());
  }
  photons::build_kdtree(records, threads);
  set_records(std::move(records));
  log::info("precomputed irradiance at " + std::to_string(irradiance_.size()) + " photon positions");
  stage_ = Stage::tiles;
}

void PhotonMapIntegrator::set_maps(std::vector<Photon> global, std::vector<Photon> caustic) {
  global_store_ = std::move(global);
  caustic_store_ = std::move(caustic);
  global_ = PhotonTree(global_store_.data(), global_store_.size());
  caustic_ = PhotonTree(caustic_store_.data(), caustic_store_.size());
}

void PhotonMapIntegrator::set_records(std::vector<Photon> records) {
  irradiance_store_ = std::move(records);
  irradiance_ = PhotonTree(irradiance_store_.data(), irradiance_store_.size());
}

namespace {

constexpr char kStateMagic[4] = {'N', 'Y', 'P', 'M'};
constexpr uint32_t kStateVersion = 2;

std::vector<Photon> tree_photons(const PhotonTree& t) {
  std::vector<Photon> v(t.size());
  for (size_t i = 0; i < t.size(); ++i) v[i] = t[i];
  return v;
}

}  // namespace

std::vector<uint8_t> PhotonMapIntegrator::prepared_state() const {
  state::Writer out(kStateMagic, kStateVersion);
  out.put(uint32_t(stage_));
  out.put(uint8_t(file_ ? 1 : 0));
  if (stage_ == Stage::shooting) {
    out.put(uint32_t(shooting_->map()));
    out.put(shooting_->first_batch());
    out.put(shooting_->round_batches());
  } else {
    if (!file_) out.put_vector(tree_photons(global_));
    if (stage_ == Stage::tiles) {
      if (!file_) out.put_vector(tree_photons(caustic_));
      out.put_vector(tree_photons(irradiance_));
    }
  }
  return out.finish();
}

void PhotonMapIntegrator::restore_prepared_state(const world::World& w, const uint8_t* data, size_t size) {
  (void)w;
  state::Reader in(data, size, "photon_map prepared state", kStateMagic, kStateVersion);
  const uint32_t stage = in.get<uint32_t>("stage");
  const bool from_file = in.get<uint8_t>("file") != 0;
  if (stage > uint32_t(Stage::tiles)) in.fail("unknown stage " + std::to_string(stage));
  if (from_file != bool(file_))
    in.fail(from_file ? "made with a photon file, and this scene names none" : "made without the scene's photon file");
  if (from_file && stage == uint32_t(Stage::shooting)) in.fail("a shooting stage with a photon file");
  stage_ = Stage(stage);
  if (stage_ == Stage::shooting) {
    const uint32_t map = in.get<uint32_t>("map");
    const uint64_t first = in.get<uint64_t>("first batch");
    const uint32_t batches = in.get<uint32_t>("round batches");
    if (map > 1) in.fail("no photon map " + std::to_string(map));
    if (batches < 1 || batches > Shooting::kMaxBatchesPerRound)
      in.fail("a round of " + std::to_string(batches) + " batches");
    if (!shooting_) shooting_ = std::make_unique<Shooting>(settings_.shoot);
    shooting_->restore_round(int(map), first, batches);
  } else {
    shooting_.reset();
    std::vector<Photon> global = from_file ? std::vector<Photon>{} : in.get_vector<Photon>("global map");
    std::vector<Photon> caustic;
    std::vector<Photon> records;
    if (stage_ == Stage::tiles) {
      if (!from_file) caustic = in.get_vector<Photon>("caustic map");
      records = in.get_vector<Photon>("irradiance records");
    }
    if (!from_file) set_maps(std::move(global), std::move(caustic));
    set_records(std::move(records));
  }
  in.expect_end();
}

void PhotonMapIntegrator::prepare_irradiance(const world::World& w) {
  if (!settings_.precomputed_irradiance) return;
  auto t0 = std::chrono::steady_clock::now();
  set_records(precompute_irradiance(w, global_, settings_.irradiance_stride, settings_.k, max_radius_, settings_.cone,
                                    settings_.threads));
  const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  log::info("precomputed irradiance at " + std::to_string(irradiance_.size()) + " photon positions in " +
            std::to_string(secs) + " s");
}

PhotonMapIntegrator::PhotonMapIntegrator(const world::World& w, std::vector<Photon> global, std::vector<Photon> caustic,
                                         PhotonMapSettings s)
    : settings_(std::move(s)) {
  attached_ = true;
  max_radius_ = default_max_radius(w, settings_.max_radius);
  set_maps(std::move(global), std::move(caustic));
  prepare_irradiance(w);
}

Color PhotonMapIntegrator::global_radiance(const world::SurfaceInteraction& si, const Vec3& wo,
                                           const pbs::BSDF& b) const {
  // Christensen's records hold irradiance, so they answer the diffuse part alone: a gather hit with
  // glossy lobes keeps the density estimate (the records would lose its glossy reflection).
  if (irradiance_.size() && !(b.flags() & pbs::kGlossy)) {
    const Vec3 ng = glm::dot(si.Ng, wo) < 0.f ? -si.Ng : si.Ng;
    const Vec3 n = glm::dot(si.N, ng) < 0.f ? -si.N : si.N;
    if (const Photon* rec = find_irradiance(irradiance_, si.P, n, max_radius_))
      return b.f_diffuse(wo, n) * rec->flux();  // (ρ/π) E
  }
  return radiance_estimate(global_, si.P, si.N, wo, b, settings_.k, max_radius_, settings_.cone);
}

// Final gathering (Jensen 2001, §9.3): cosine-distributed rays from the diffuse hit; each gather
// hit answered from the global map (through up to 8 specular bounces); emission is left to the
// direct-lighting module.
Color PhotonMapIntegrator::gather(const world::World& w, const Vec3& p, const Vec3& n, const Vec3& ng,
                                  const pbs::BSDF& bsdf, const Vec3& wo, sampling::Sampler& sampler,
                                  uint64_t& rays) const {
  const Frame frame(n);
  Color sum(0.f);
  const int G = settings_.gather_rays;
  for (int g = 0; g < G; ++g) {
    const Vec2 u = sampler.get_2d();
    const Vec3 wi = frame.to_world(sampling::square_to_cosine_hemisphere(u));
    // cosine-weighted: f cos / pdf = f π
    Color beta = bsdf.f_diffuse(wo, wi) * kPi;
    if (is_black(beta)) continue;
    intersect::Ray ray = w.spawn(p, ng, wi);
    for (int depth = 0; depth < 8; ++depth) {
      intersect::Hit hit;
      ++rays;
      if (!w.intersector->intersect(ray, hit)) break;
      world::SurfaceInteraction si = w.interaction(ray, hit);
      const pbs::CompiledMaterial& mat = *si.material;
      pbs::ShadingPoint sp;
      pbs::CompiledMaterial::Registers regs;
      if (mat.reads_shading_point()) {
        sp = w.shading_point(si, ray, 0.1f * hit.t);
        mat.eval_textures(sp, regs);
      }
      pbs::BSDF b(Frame(si.N), si.Ng);
      mat.build_bsdf(sp, regs, b);
      if (b.lobe_count() == 0) break;
      if (b.has_non_specular()) {
        sum += beta * global_radiance(si, -ray.d, b);
        break;
      }
      auto bs = b.sample(-ray.d, 0.5f, Vec2(0.5f), pbs::TransportMode::radiance);
      if (!bs) break;
      beta *= bs->weight;
      ray = w.spawn(si.P, si.Ng, bs->wi);
    }
  }
  return sum / float(G);
}

void PhotonMapIntegrator::render_tile(const world::World& w, const Tile& tile, TileOutput& out) const {
  film::Film& film = out.film;
  TileStats& stats = out.stats;
  sampling::Sampler sampler(w.desc.seed, uint32_t(w.desc.film.spp));
  std::vector<Color> groups(w.light_group_names.size());
  constexpr uint8_t kNonDiffuse = pbs::kReflection | pbs::kTransmission | pbs::kGlossy | pbs::kSpecular;
  uint64_t rays = 0;
  for (int y = tile.y0; y < tile.y1; ++y)
    for (int x = tile.x0; x < tile.x1; ++x)
      for (uint32_t s = tile.sample_begin; s < tile.sample_end; ++s) {
        sampler.start(IVec2(x, y), s);
        intersect::Ray ray = w.camera.generate(Vec2(float(x), float(y)) + sampler.get_pixel_2d());
        std::fill(groups.begin(), groups.end(), Color(0.f));
        film::SampleRecord rec;
        Color L(0.f), emission(0.f), direct(0.f), indirect(0.f);
        auto add = [&](Color c, int light, Color& part) {
          if (!is_finite(c)) return;
          L += c;
          part += c;
          if (!groups.empty() && light >= 0) groups[w.lights[size_t(light)].group] += c;
        };
        Color beta(1.f);
        bool through_specular = true;
        for (int depth = 0; depth < 16; ++depth) {
          intersect::Hit hit;
          ++rays;
          if (!w.intersector->intersect(ray, hit)) {
            if (through_specular)
              for (int li : w.lights.escaped_lights())
                add(beta * w.lights.escaped_Le(w.lights[size_t(li)], ray.d), li, depth == 0 ? emission : direct);
            break;
          }
          world::SurfaceInteraction si = w.interaction(ray, hit);
          const Vec3 wo = -ray.d;
          if (depth == 0) record_primary_hit(w, si, rec);
          const pbs::CompiledMaterial& mat = *si.material;
          pbs::ShadingPoint sp;
          pbs::CompiledMaterial::Registers regs;
          if (mat.reads_shading_point()) {
            sp = w.shading_point(si, ray, w.camera.cone_spread() * hit.t);
            mat.eval_textures(sp, regs);
          }
          if (si.light >= 0 && through_specular)
            add(beta * mat.emission(regs, glm::dot(wo, si.Ng) > 0.f), si.light, depth == 0 ? emission : direct);
          pbs::BSDF bsdf(Frame(si.N), si.Ng);
          mat.build_bsdf(sp, regs, bsdf);
          if (depth == 0) rec.albedo = bsdf.albedo();
          if (bsdf.lobe_count() == 0) break;
          if (bsdf.has_non_specular()) {
            Vec2 u2 = sampler.get_2d();
            float pmf = 0.f;
            const int li = w.lights.size() ? w.lights.choose(u2.x, &pmf, &u2.x) : -1;
            if (li >= 0 && pmf > 0.f) {
              auto ls = w.lights.sample_Li(w.lights[size_t(li)], si.P, u2);
              if (ls && ls->pdf > 0.f && !is_black(ls->L)) {
                Color f = bsdf.f(wo, ls->wi) * std::abs(glm::dot(ls->wi, bsdf.frame().n));
                ++rays;
                if (!is_black(f) && !w.intersector->occluded(w.spawn_to(si.P, si.Ng, ls->wi, ls->dist)))
                  add(beta * f * ls->L / (pmf * ls->pdf), li, direct);
              }
            }
            // Caustics (L S+ D) from the caustic map.
            if (caustic_.size())
              add(beta * radiance_estimate(caustic_, si.P, si.N, wo, bsdf, settings_.k, max_radius_, settings_.cone),
                  -1, indirect);
            if (bsdf.flags() & pbs::kDiffuse) {
              Vec3 n = bsdf.frame().n;
              if (glm::dot(n, wo) < 0.f) n = -n;
              add(beta * gather(w, si.P, n, si.Ng, bsdf, wo, sampler, rays), -1, indirect);
            }
          }
          if (!(bsdf.flags() & (pbs::kGlossy | pbs::kSpecular))) break;
          const float uc = sampler.get_1d();
          const Vec2 u = sampler.get_2d();
          auto bs = bsdf.sample(wo, uc, u, pbs::TransportMode::radiance, kNonDiffuse);
          if (!bs || is_black(bs->weight)) break;
          beta *= bs->weight;
          through_specular = through_specular && bs->is_specular();
          ray = w.spawn(si.P, si.Ng, bs->wi);
          if (max_component(beta) < 1e-4f) break;
        }
        rec.L = L;
        rec.emission = emission;
        rec.direct = direct;
        rec.indirect = indirect;
        rec.light_groups = groups.empty() ? nullptr : groups.data();
        film.add_sample(x, y, rec);
        ++stats.camera_samples;
      }
  stats.rays += rays;
}

}  // namespace nytr::integrators::photon
