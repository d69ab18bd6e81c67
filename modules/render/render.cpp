#include "render/render.h"

#include <sys/resource.h>

#include <chrono>
#include <cstring>
#include <filesystem>
#include <mutex>

#include "core/error.h"
#include "core/file.h"
#include "core/log.h"
#include "core/tool.h"
#include "film/film.h"
#include "geometry/nyg.h"
#include "heightmap/nyh.h"
#include "integrators/integrator.h"
#include "polatsk/interrupt.h"
#include "polatsk/pool.h"

namespace nytr::render {
namespace {

double process_cpu_seconds() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return double(u.ru_utime.tv_sec + u.ru_stime.tv_sec) + 1e-6 * double(u.ru_utime.tv_usec + u.ru_stime.tv_usec);
}

// The argument record of one tile task (well under polatsk's 512 bytes).
struct TileArgs {
  polatsk::BlobId world;
  integrators::Tile tile;
};

// What a render task needs, materialised once per process from the world blob.
struct RenderJob {
  const world::World* world;
  std::unique_ptr<integrators::Integrator> integrator;
  film::FilmLayout layout;
};

std::vector<uint8_t> render_tile_task(polatsk::TaskContext& ctx, const polatsk::TaskArgs& args) {
  TileArgs a = args.as<TileArgs>();
  auto job = ctx.blobs().materialise<RenderJob>(
      a.world, [](const polatsk::BlobStore::Bytes&) -> std::shared_ptr<const RenderJob> {
        // Rebuilding a world from its blob (scene document + geometry hashes) is the cluster backend's
        // job; locally the job is always pre-seeded by render().
        throw RuntimeError("render.tile: the scene is not available in this process");
      });
  const world::World& w = *job->world;
  film::Film tile(job->layout, film::PixelRect{a.tile.x0, a.tile.y0, a.tile.x1, a.tile.y1});
  integrators::TileStats stats;
  job->integrator->render_tile(w, a.tile, tile, stats);
  std::vector<uint8_t> out(sizeof(stats));
  std::memcpy(out.data(), &stats, sizeof(stats));
  std::vector<uint8_t> bytes = tile.serialize();
  out.insert(out.end(), bytes.begin(), bytes.end());
  return out;
}

}  // namespace

void register_render_tasks() {
  static const bool once = [] {
    polatsk::register_task("render.tile", render_tile_task);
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
  auto pool = polatsk::make_pool({options.threads, options.cluster, nullptr});
  stats.threads = pool->worker_count();

  // The world blob names the scene by content: the final document and the geometry it uses.
  std::string identity = world.desc.document.dump();
  for (const auto& g : world.geometry_files) identity += "|" + g->source_hash();
  for (const auto& h : world.heightmap_files) identity += "|" + h->source_hash();
  polatsk::BlobId id = pool->blobs().put(identity.data(), identity.size());
  auto job = std::make_shared<RenderJob>();
  job->world = &world;
  job->integrator = integrators::make_integrator(world.desc.integrator.type, world);
  job->layout = film.layout();
  pool->blobs().put_materialised<RenderJob>(id, job);

  const int W = world.desc.film.width, H = world.desc.film.height, T = std::max(8, options.tile_size);
  std::vector<integrators::Tile> tiles;
  for (int y = 0; y < H; y += T)
    for (int x = 0; x < W; x += T)
      tiles.push_back({x, y, std::min(W, x + T), std::min(H, y + T), 0, uint32_t(world.desc.film.spp)});
  std::vector<polatsk::Task> tasks;
  for (const auto& t : tiles) {
    TileArgs a{id, t};
    tasks.push_back({"render.tile", polatsk::TaskArgs::of(a), float((t.x1 - t.x0) * (t.y1 - t.y0))});
  }
  polatsk::RunStatus status = pool->run(
      std::move(tasks),
      [&](polatsk::TaskId, std::vector<uint8_t> result) {
        integrators::TileStats ts;
        if (result.size() < sizeof(ts)) throw RuntimeError("render.tile: malformed result");
        std::memcpy(&ts, result.data(), sizeof(ts));
        stats.camera_samples += ts.camera_samples;
        stats.rays += ts.rays;
        film.merge_tile(film::Film::deserialize(result.data() + sizeof(ts), result.size() - sizeof(ts)));
      },
      [&](double f, const std::string& label) { return progress ? progress(f, label) : true; });
  stats.cancelled = status == polatsk::RunStatus::cancelled;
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
      {"nytr/spp", d.film.spp},
      {"nytr/seed", int(d.seed)},
      {"nytr/max_depth", d.integrator.max_depth},
      {"nytr/rr_depth", d.integrator.rr_depth},
      {"nytr/clamp", double(d.integrator.clamp)},
      {"nytr/threads", s.threads},
      {"nytr/load_seconds", s.load_seconds},
      {"nytr/render_seconds", s.render_seconds},
      {"nytr/render_cpu_seconds", s.render_cpu_seconds},
      {"nytr/camera_samples", double(s.camera_samples)},
      {"nytr/rays", double(s.rays)},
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
