#include "render/render.h"

#include <sys/resource.h>
#include <unistd.h>

#include <chrono>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <mutex>
#include <optional>
#include <set>

#include "core/error.h"
#include "core/file.h"
#include "core/log.h"
#include "core/tool.h"
#include "film/film.h"
#include "geometry/nyg.h"
#include "heightmap/nyh.h"
#include "integrators/integrator.h"
#include "integrators/splat.h"
#include "polatsk/interrupt.h"
#include "polatsk/pool.h"
#include "scene/params.h"
#include "scene/remote.h"
#include "scene/scene.h"

namespace nytr::render {
namespace {

double process_cpu_seconds() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return double(u.ru_utime.tv_sec + u.ru_stime.tv_sec) + 1e-6 * double(u.ru_utime.tv_usec + u.ru_stime.tv_usec);
}

// The argument record of one tile task (well under polatsk's 512 bytes). `state` names the blob of
// the integrator's prepared state (integrator.h); 0: nothing beyond attach() (every local render).
struct TileArgs {
  polatsk::BlobId world, state;
  integrators::Tile tile;
};
// One task of a preparation pass (`pass` counts the passes from 0: a check that the state is the
// pass's).
struct PrepareArgs {
  polatsk::BlobId world, state;
  uint32_t pass, task;
};

// What a render task needs, materialised once per process from the world blob.
struct RenderJob {
  const world::World* world;
  std::unique_ptr<world::World> owned;                  // on a cluster node: the world rebuilt from the blob
  std::shared_ptr<integrators::Integrator> integrator;  // attached (the tool's own: prepared as well)
  film::FilmLayout layout;
  int layers = 0;  // the integrator's extra layers
  // The integrator restored from the prepared state the tasks last named. One at a time: a batch's
  // tasks all name one state, and states are as large as a pass's product (sppm's visible points).
  mutable std::mutex state_mutex;
  mutable polatsk::BlobId state_id;
  mutable std::shared_ptr<const integrators::Integrator> state_integrator;
  // The threads of this process that ran preparation tasks (RenderStats::preparation_threads).
  mutable std::mutex workers_mutex;
  mutable std::set<int> prepare_workers;
};

// The world blob of a cluster render: the scene (scene/remote.h) and the film layout.
std::string cluster_world_blob(const world::World& w, const film::FilmLayout& layout, polatsk::BlobStore& blobs) {
  return scene::remote_scene_blob(w.desc, blobs,
                                  {{"width", layout.width},
                                   {"height", layout.height},
                                   {"light_groups", layout.light_groups},
                                   {"effect_channels", layout.effect_channels}});
}

// On a cluster node: the world built as the tool built it, and the integrator made and attached.
std::shared_ptr<const RenderJob> rebuild_job(polatsk::BlobStore& blobs, const polatsk::BlobStore::Bytes& bytes) {
  scene::RemoteScene remote = scene::rebuild_remote_scene(blobs, bytes, "render.tile");
  const nlohmann::json& j = remote.extra;
  if (!j.contains("width") || !j.contains("height") || !j.contains("light_groups") || !j.contains("effect_channels"))
    throw RuntimeError("render.tile: the scene blob has no film layout");
  auto job = std::make_shared<RenderJob>();
  job->owned = world::build_world(std::move(remote.desc));
  job->world = job->owned.get();
  job->integrator = std::shared_ptr(integrators::configure(job->world->desc));
  job->integrator->attach(*job->world);
  job->layout = film::FilmLayout{j["width"].get<int>(), j["height"].get<int>(),
                                 j["light_groups"].get<std::vector<std::string>>(), j["effect_channels"].get<bool>()};
  job->layers = int(job->integrator->extra_layers().size());
  return job;
}

std::shared_ptr<const RenderJob> job_of(polatsk::TaskContext& ctx, polatsk::BlobId id) {
  return ctx.blobs().materialise<RenderJob>(
      id, [&ctx](const polatsk::BlobStore::Bytes& bytes) -> std::shared_ptr<const RenderJob> {
        return rebuild_job(ctx.blobs(), bytes);  // locally the job is always pre-seeded by render()
      });
}

// The integrator in prepared state `state`: the job's own for 0 and on the tool's process (which
// published the state from it; finish_pass changes it only after the pass's batch, and a batch is
// over when polatsk's run() returns: no copy of its tasks still runs here), else one made from the
// scene, attached and restored from the state's bytes.
std::shared_ptr<const integrators::Integrator> prepared_integrator(polatsk::TaskContext& ctx, const RenderJob& job,
                                                                   polatsk::BlobId state) {
  if (state.hash == 0 || !job.owned) return job.integrator;
  polatsk::SetupScope setup;  // restoring is the node's, once per state; waiting for another thread's too
  std::lock_guard lock(job.state_mutex);
  if (job.state_integrator && job.state_id == state) return job.state_integrator;
  polatsk::BlobStore::BytesPtr bytes = ctx.blobs().get(state);
  const world::World& w = *job.world;
  std::shared_ptr<integrators::Integrator> integ =
      integrators::integrator_info(w.desc.integrator.type).make(scene::integrator_params(w.desc));
  integ->attach(w);
  integ->restore_prepared_state(w, bytes->data(), bytes->size());
  // A node keeps the restored integrator, not the bytes (the tool keeps its blobs until the pass
  // is over: the nodes fetch them from it).
  if (job.owned) ctx.blobs().erase(state);
  job.state_id = state;
  job.state_integrator = std::move(integ);
  return job.state_integrator;
}

// A task's result: u64 length + bytes of the tile stats, of the splats, then the film tile.
void put_part(std::vector<uint8_t>& out, const std::vector<uint8_t>& part) {
  const uint64_t n = part.size();
  const auto* p = reinterpret_cast<const uint8_t*>(&n);
  out.insert(out.end(), p, p + 8);
  out.insert(out.end(), part.begin(), part.end());
}
std::pair<const uint8_t*, size_t> get_part(const std::vector<uint8_t>& in, size_t& pos, const char* what) {
  uint64_t n = 0;
  if (in.size() - pos < 8) throw RuntimeError(std::string("render.tile: malformed result (no ") + what + ")");
  std::memcpy(&n, in.data() + pos, 8);
  pos += 8;
  if (n > in.size() - pos) throw RuntimeError(std::string("render.tile: malformed result (truncated ") + what + ")");
  std::pair<const uint8_t*, size_t> r{in.data() + pos, size_t(n)};
  pos += size_t(n);
  return r;
}

std::vector<uint8_t> render_tile_task(polatsk::TaskContext& ctx, const polatsk::TaskArgs& args) {
  TileArgs a = args.as<TileArgs>();
  auto job = job_of(ctx, a.world);
  auto integrator = prepared_integrator(ctx, *job, a.state);
  const world::World& w = *job->world;
  film::Film tile(job->layout, film::PixelRect{a.tile.x0, a.tile.y0, a.tile.x1, a.tile.y1});
  integrators::TileStats stats;
  integrators::Splats splats;
  integrators::TileOutput out{tile, splats, stats};
  integrator->render_tile(w, a.tile, out);
  std::vector<uint8_t> result;
  put_part(result, stats.serialize());
  put_part(result, splats.serialize());
  std::vector<uint8_t> bytes = tile.serialize();
  result.insert(result.end(), bytes.begin(), bytes.end());
  return result;
}

std::vector<uint8_t> prepare_task(polatsk::TaskContext& ctx, const polatsk::TaskArgs& args) {
  PrepareArgs a = args.as<PrepareArgs>();
  auto job = job_of(ctx, a.world);
  auto integrator = prepared_integrator(ctx, *job, a.state);
  std::optional<integrators::PreparationPass> pass = integrator->next_pass();
  if (!pass || a.task >= pass->tasks)
    throw RuntimeError("render.prepare: the prepared state has no pass " + std::to_string(a.pass) + " with task " +
                       std::to_string(a.task));
  {
    std::lock_guard lock(job->workers_mutex);
    job->prepare_workers.insert(ctx.worker_index());
  }
  return integrator->run_pass_task(*job->world, a.task);
}

}  // namespace

void register_render_tasks() {
  static const bool once = [] {
    polatsk::register_task("render.tile", render_tile_task, polatsk::Grain::coarse);
    polatsk::register_task("render.prepare", prepare_task, polatsk::Grain::coarse);
    return true;
  }();
  (void)once;
}

RenderStats render(const world::World& world, film::Film& film, const RenderOptions& options,
                   const ProgressFn& progress) {
  register_render_tasks();
  RenderStats stats;
  auto start = std::chrono::steady_clock::now();
  double cpu_start = process_cpu_seconds();
  auto integrator = options.integrator ? options.integrator : std::shared_ptr(integrators::configure(world.desc));
  integrator->attach(world);
  const std::string& cluster = options.cluster;
  auto pool = polatsk::make_pool({options.threads, cluster, nullptr});
  stats.threads = pool->worker_count();

  // The world blob names the scene by content: the final document and the geometry it uses. On a
  // cluster it is the whole description a node rebuilds the world from.
  std::string identity;
  if (cluster.empty()) {
    identity = world.desc.document.dump();
    for (const auto& g : world.geometry_files) identity += "|" + g->source_hash();
    for (const auto& h : world.heightmap_files) identity += "|" + h->source_hash();
  } else {
    identity = cluster_world_blob(world, film.layout(), pool->blobs());
  }
  polatsk::BlobId id = pool->blobs().put(identity.data(), identity.size());
  auto job = std::make_shared<RenderJob>();
  job->world = &world;
  job->integrator = integrator;
  job->layout = film.layout();
  const std::vector<std::string> layers = job->integrator->extra_layers();
  job->layers = int(layers.size());
  pool->blobs().put_materialised<RenderJob>(id, job);

  // The prepared state the next batch's tasks read, published on a cluster (integrator.h). Locally
  // every task uses this integrator itself: nothing is serialised.
  polatsk::BlobId state{};
  auto publish_state = [&] {
    if (cluster.empty()) return;
    if (state.hash != 0) pool->blobs().erase(state);  // its batch is over
    const std::vector<uint8_t> bytes = integrator->prepared_state();
    state = bytes.empty() ? polatsk::BlobId{} : pool->blobs().put(bytes.data(), bytes.size());
    stats.state_bytes += bytes.size();
  };

  // Preparation passes, one batch each; results delivered in task-id order.
  for (uint32_t p = 0; !stats.cancelled; ++p) {
    const std::optional<integrators::PreparationPass> pass = integrator->next_pass();
    if (!pass) break;
    publish_state();
    std::vector<polatsk::Task> tasks;
    for (uint32_t t = 0; t < pass->tasks; ++t)
      tasks.push_back({"render.prepare", polatsk::TaskArgs::of(PrepareArgs{id, state, p, t}), pass->task_cost});
    std::vector<std::vector<uint8_t>> results(pass->tasks);
    polatsk::RunStatus st = pool->run(
        std::move(tasks), [&](polatsk::TaskId t, std::vector<uint8_t> r) { results[size_t(t)] = std::move(r); },
        [&](double f, const std::string&) { return progress ? progress(f, pass->name) : true; });
    if (st == polatsk::RunStatus::cancelled) {
      stats.cancelled = true;
      break;
    }
    integrator->finish_pass(world, std::move(results), options.threads);
    ++stats.preparation_passes;
    stats.preparation_tasks += pass->tasks;
  }
  {
    std::lock_guard lock(job->workers_mutex);
    stats.preparation_threads = int(job->prepare_workers.size());
  }
  stats.preparation_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  stats.preparation_cpu_seconds = process_cpu_seconds() - cpu_start;
  if (!stats.cancelled) publish_state();

  const int W = world.desc.film.width, H = world.desc.film.height, T = std::max(8, options.tile_size);
  const bool fx = film.layout().effect_channels;
  integrators::SplatImage splats(W, H, int(film.layout().light_groups.size()), layers, fx);
  if (!stats.cancelled) {
    std::vector<integrators::Tile> tiles;
    for (int y = 0; y < H; y += T)
      for (int x = 0; x < W; x += T)
        tiles.push_back({x, y, std::min(W, x + T), std::min(H, y + T), 0, uint32_t(world.desc.film.spp)});
    std::vector<polatsk::Task> tasks;
    for (const auto& t : tiles) {
      TileArgs a{id, state, t};
      tasks.push_back({"render.tile", polatsk::TaskArgs::of(a), float((t.x1 - t.x0) * (t.y1 - t.y0))});
    }
    polatsk::RunStatus status = pool->run(
        std::move(tasks),
        [&](polatsk::TaskId, std::vector<uint8_t> result) {
          size_t pos = 0;
          auto [sp, sn] = get_part(result, pos, "tile stats");
          integrators::TileStats ts = integrators::TileStats::deserialize(sp, sn);
          auto [pp, pn] = get_part(result, pos, "splats");
          splats.add(integrators::Splats::deserialize(pp, pn, W, H, int(film.layout().light_groups.size()),
                                                      int(layers.size()), fx));
          stats.camera_samples += ts.camera_samples;
          stats.rays += ts.rays;
          stats.light_paths += ts.light_paths;
          stats.nonfinite += ts.nonfinite;
          film.merge_tile(film::Film::deserialize(result.data() + pos, result.size() - pos));
        },
        [&](double f, const std::string& label) { return progress ? progress(f, label) : true; });
    stats.cancelled = status == polatsk::RunStatus::cancelled;
  }
  // Splat sums are exact integers: adding them once, after every tile, gives the same bits for any
  // order the tiles finished in.
  splats.add_to(film);
  stats.nonfinite += splats.dropped();
  if (!layers.empty()) {
    const film::PixelRect& r = film.rect();
    std::vector<Color> px(size_t(r.width()) * size_t(r.height()) * layers.size());
    size_t k = 0;
    for (size_t l = 0; l < layers.size(); ++l)
      for (int y = r.y0; y < r.y1; ++y)
        for (int x = r.x0; x < r.x1; ++x) px[k++] = splats.layer_value(int(l), x, y, double(film.sample_count(x, y)));
    film.set_extra_layers(layers, std::move(px));
  }
  stats.render_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  stats.render_cpu_seconds = process_cpu_seconds() - cpu_start;
  return stats;
}

namespace {

std::vector<film::Film::Attribute> header(const world::World& w, const RenderStats& s) {
  const auto& d = w.desc;
  return {
      {"nytr/version", version_string()},
      {"nytr/scene", d.file},
      {"nytr/scene_hash", d.source_hash},
      {"nytr/scene_json", d.document.dump()},
      {"nytr/integrator", d.integrator.type},
      {"nytr/integrator_settings", d.document.contains("integrator") ? d.document["integrator"].dump() : "{}"},
      {"nytr/filter", d.integrator.filter.type + " " + std::to_string(d.integrator.filter.radius)},
      {"nytr/spp", d.film.spp},
      {"nytr/seed", int(d.seed)},
      {"nytr/max_depth", d.integrator.max_depth},
      {"nytr/rr_depth", d.integrator.rr_depth},
      {"nytr/clamp", double(d.integrator.clamp)},
      {"nytr/threads", s.threads},
      {"nytr/load_seconds", s.load_seconds},
      {"nytr/render_seconds", s.render_seconds},
      {"nytr/render_cpu_seconds", s.render_cpu_seconds},
      {"nytr/preparation_seconds", s.preparation_seconds},
      {"nytr/preparation_cpu_seconds", s.preparation_cpu_seconds},
      {"nytr/preparation_passes", s.preparation_passes},
      {"nytr/camera_samples", double(s.camera_samples)},
      {"nytr/rays", double(s.rays)},
      {"nytr/light_paths", double(s.light_paths)},
      {"nytr/nonfinite_samples", double(s.nonfinite)},
      {"nytr/light_groups", nlohmann::json(w.light_group_names).dump()},
      {"nytr/partial", int(s.cancelled)},
  };
}

}  // namespace

RenderStats render_to_files(const world::World& world, const std::string& exr_path, const std::string& png_path,
                            const RenderOptions& options, const ProgressFn& progress, double load_seconds) {
  // Check the outputs can be written before spending time on the render.
  AtomicOutput exr_probe(exr_path);
  std::unique_ptr<AtomicOutput> png_probe;
  if (!png_path.empty()) png_probe = std::make_unique<AtomicOutput>(png_path);

  film::Film film(film::FilmLayout{world.desc.film.width, world.desc.film.height, world.light_group_names,
                                   world.desc.film.effect_channels});
  polatsk::InterruptGuard interrupt;
  RenderStats stats = render(world, film, options, [&](double f, const std::string& label) {
    if (interrupt.requested()) return false;
    return progress ? progress(f, label) : true;
  });
  stats.load_seconds = load_seconds;
  if (stats.nonfinite > 0)
    log::warn(std::to_string(stats.nonfinite) +
              " contributions were NaN or infinite (or out of the splat range) and were dropped; the image may be "
              "biased there (nytr/nonfinite_samples in the EXR header)");
  if (stats.cancelled || interrupt.requested()) {
    std::filesystem::path p(exr_path);
    std::string partial = (p.parent_path() / (p.stem().string() + ".partial.exr")).string();
    stats.cancelled = true;
    film.write_exr(partial, world.object_names, world.material_names, header(world, stats));
    throw RuntimeError("interrupted: the tiles finished so far were written to " + partial);
  }
  film.write_exr(exr_path, world.object_names, world.material_names, header(world, stats));
  if (!png_path.empty()) film.write_png(png_path);
  return stats;
}

}  // namespace nytr::render
