#include "render/render.h"

#include <sys/resource.h>
#include <unistd.h>

#include <chrono>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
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
#include "scene/scene.h"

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
  std::unique_ptr<world::World> owned;  // on a cluster node: the world rebuilt from the blob
  std::unique_ptr<integrators::Integrator> integrator;
  film::FilmLayout layout;
};

// Every "file" and "geometry" string of a scene document that names an existing file, resolved.
void scene_files(const nlohmann::json& j, const std::string& base_dir, std::vector<std::string>& out) {
  if (j.is_object()) {
    for (auto it = j.begin(); it != j.end(); ++it) {
      if ((it.key() == "file" || it.key() == "geometry") && it->is_string()) {
        std::string path = resolve_path(base_dir, it->get<std::string>());
        if (std::filesystem::is_regular_file(path) && std::find(out.begin(), out.end(), path) == out.end())
          out.push_back(path);
      } else {
        scene_files(*it, base_dir, out);
      }
    }
  } else if (j.is_array()) {
    for (const auto& v : j) scene_files(v, base_dir, out);
  }
}

void rewrite_files(nlohmann::json& j, const std::string& base_dir, const std::map<std::string, std::string>& to) {
  if (j.is_object()) {
    for (auto it = j.begin(); it != j.end(); ++it) {
      if ((it.key() == "file" || it.key() == "geometry") && it->is_string()) {
        auto f = to.find(resolve_path(base_dir, it->get<std::string>()));
        if (f != to.end()) *it = f->second;
      } else {
        rewrite_files(*it, base_dir, to);
      }
    }
  } else if (j.is_array()) {
    for (auto& v : j) rewrite_files(v, base_dir, to);
  }
}

// The world blob of a cluster render: the final scene document, the film layout and the content
// hash of every file the scene reads (each put as a blob of its own, fetched once per node).
std::string cluster_world_blob(const world::World& w, const film::FilmLayout& layout, polatsk::BlobStore& blobs) {
  nlohmann::json files = nlohmann::json::object();
  std::vector<std::string> paths;
  scene_files(w.desc.document, w.desc.base_dir, paths);
  for (const auto& path : paths) files[path] = blobs.put(read_file_bytes(path)).hex();
  nlohmann::json j = {{"document", w.desc.document},
                      {"file", w.desc.file},
                      {"base_dir", w.desc.base_dir},
                      {"width", layout.width},
                      {"height", layout.height},
                      {"light_groups", layout.light_groups},
                      {"effect_channels", layout.effect_channels},
                      {"files", files}};
  return j.dump();
}

// On a cluster node: the files go to a cache named by content, the document is pointed at them and
// the world is built as the tool built it.
std::shared_ptr<const RenderJob> rebuild_job(polatsk::BlobStore& blobs, const polatsk::BlobStore::Bytes& bytes) {
  nlohmann::json j = nlohmann::json::parse(bytes.begin(), bytes.end(), nullptr, false);
  if (j.is_discarded() || !j.contains("document") || !j.contains("files"))
    throw RuntimeError("render.tile: the scene blob is not a cluster render description");
  const char* tmp = std::getenv("TMPDIR");
  std::filesystem::path cache = std::filesystem::path(tmp && *tmp ? tmp : "/tmp") / "polatsk-cache";
  std::map<std::string, std::string> to;
  for (auto it = j["files"].begin(); it != j["files"].end(); ++it) {
    polatsk::BlobId id = polatsk::BlobId::from_hex(it->get<std::string>());
    std::filesystem::path dir = cache / id.hex();
    std::filesystem::path target = dir / std::filesystem::path(it.key()).filename();
    if (!std::filesystem::exists(target)) {
      auto data = blobs.get(id);
      std::filesystem::create_directories(dir);
      std::filesystem::path part = target;
      part += ".part" + std::to_string(::getpid());
      {
        std::ofstream out(part, std::ios::binary | std::ios::trunc);
        out.write(reinterpret_cast<const char*>(data->data()), std::streamsize(data->size()));
        if (!out.flush()) throw RuntimeError("render.tile: cannot write the cached file " + part.string());
      }
      std::filesystem::rename(part, target);
      blobs.erase(id);  // on disk now; the bytes are not needed twice
    }
    to[it.key()] = target.string();
  }
  std::string base_dir = j["base_dir"].get<std::string>();
  nlohmann::json document = j["document"];
  rewrite_files(document, base_dir, to);
  scene::SceneDesc desc = scene::parse_scene(document, j["file"].get<std::string>(), base_dir);
  auto job = std::make_shared<RenderJob>();
  job->owned = world::build_world(std::move(desc));
  job->world = job->owned.get();
  job->integrator = integrators::make_integrator(job->world->desc.integrator.type, *job->world);
  job->layout = film::FilmLayout{j["width"].get<int>(), j["height"].get<int>(),
                                 j["light_groups"].get<std::vector<std::string>>(), j["effect_channels"].get<bool>()};
  return job;
}

std::vector<uint8_t> render_tile_task(polatsk::TaskContext& ctx, const polatsk::TaskArgs& args) {
  TileArgs a = args.as<TileArgs>();
  polatsk::BlobStore& blobs = ctx.blobs();
  auto job = blobs.materialise<RenderJob>(a.world, [&blobs](const polatsk::BlobStore::Bytes& bytes) {
    return rebuild_job(blobs, bytes);  // locally the job is always pre-seeded by render()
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
    polatsk::register_task("render.tile", render_tile_task, polatsk::Grain::coarse);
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

  // The world blob names the scene by content: the final document and the geometry it uses. On a
  // cluster it is the whole description a node rebuilds the world from.
  std::string identity;
  if (options.cluster.empty()) {
    identity = world.desc.document.dump();
    for (const auto& g : world.geometry_files) identity += "|" + g->source_hash();
    for (const auto& h : world.heightmap_files) identity += "|" + h->source_hash();
  } else {
    identity = cluster_world_blob(world, film.layout(), pool->blobs());
  }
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
