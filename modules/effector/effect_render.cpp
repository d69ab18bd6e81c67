#include "effector/effect_render.h"

#include <chrono>
#include <cmath>
#include <cstring>
#include <map>

#include "core/error.h"
#include "core/file.h"
#include "core/tool.h"
#include "effector/whitted.h"
#include "film/film.h"
#include "geometry/nyg.h"
#include "pbs/graph.h"
#include "polatsk/interrupt.h"
#include "polatsk/pool.h"
#include "scene/remote.h"

namespace nytr::effector {

std::map<std::string, pbs::Graph> split_effect_materials(scene::SceneDesc& desc) {
  std::map<std::string, pbs::Graph> effect_graphs;
  for (auto& [name, m] : desc.materials) {
    pbs::Graph g = pbs::Graph::parse(m.tree, name, desc.file, m.json_path, desc.base_dir);
    if (g.nodes.at(g.output).spec->kind != pbs::NodeKind::effector) continue;
    m.tree = physical_tree(g, m.tree);
    effect_graphs.emplace(name, std::move(g));
  }
  return effect_graphs;
}

EffectScene load_effect_scene(scene::SceneDesc desc, const ProgressFn& progress) {
  // Materials whose output is an effector node: the world gets their physical part.
  std::map<std::string, pbs::Graph> effect_graphs = split_effect_materials(desc);
  // Check the effect nodes before the heavy loading, against every light group the world can have
  // (it adds "default" only when some light is in no group); compiled for real below.
  pbs::TextureFiles& images = pbs::TextureFiles::shared();
  {
    std::vector<std::string> groups;
    for (const auto& [group, members] : desc.light_groups) groups.push_back(group);
    if (!desc.light_groups.empty()) groups.push_back("default");
    for (const auto& [name, g] : effect_graphs) compile_effects(g, groups, images);
  }
  EffectScene s;
  s.world = world::build_world(std::move(desc), progress);
  const world::World& w = *s.world;
  // Scene materials come first in the world, in name order (render/world.cpp).
  size_t i = 0;
  for (const auto& [name, m] : w.desc.materials) {
    auto g = effect_graphs.find(name);
    if (g == effect_graphs.end())
      s.programs.push_back(EffectProgram::plain(w.materials[i]));
    else
      s.programs.push_back(compile_effects(g->second, w.light_group_names, images));
    ++i;
  }
  for (; i < w.materials.size(); ++i) s.programs.push_back(EffectProgram::plain(w.materials[i]));
  return s;
}

Vec2 sample_offset(int s) {
  // The plastic number's reciprocal powers (Roberts 2018, "The unreasonable effectiveness of
  // quasirandom sequences").
  const double a1 = 0.7548776662466927, a2 = 0.5698402909980532;
  double u = 0.5 + a1 * s, v = 0.5 + a2 * s;
  return Vec2(float(u - std::floor(u)), float(v - std::floor(v)));
}

namespace {

struct TileArgs {
  polatsk::BlobId job;
  polatsk::BlobId outline;  // the shading batch's outline coverage (zero for the G-buffer batch)
  int x0, y0, x1, y1;
};

// One pixel of the G-buffer as a task returns it.
struct GPixel {
  float depth, nx, ny, nz;
  uint32_t object_id, material_id;
};

struct EffectJob {
  const EffectScene* scene = nullptr;
  std::unique_ptr<EffectScene> owned;  // on a cluster node: the scene rebuilt from the blob
  std::unique_ptr<WhittedTracer> tracer;
  EffectOptions options;
  film::FilmLayout layout;
};

// The outline coverage of the whole image, made between the two batches from the G-buffer. As a
// blob: the covered pixels only, each u32 index, f32 coverage, f32 r g b.
struct Outline {
  BigVector<float> coverage;  // per pixel
  std::vector<Color> color;   // per pixel
};
struct OutlineEntry {
  uint32_t index;
  float coverage, r, g, b;
};
static_assert(sizeof(OutlineEntry) == 20);

std::vector<uint8_t> outline_bytes(const Outline& o) {
  std::vector<OutlineEntry> entries;
  for (size_t i = 0; i < o.coverage.size(); ++i)
    if (o.coverage[i] > 0.f) entries.push_back({uint32_t(i), o.coverage[i], o.color[i].r, o.color[i].g, o.color[i].b});
  const uint64_t pixels = o.coverage.size();
  std::vector<uint8_t> out(8 + entries.size() * sizeof(OutlineEntry));
  std::memcpy(out.data(), &pixels, 8);
  if (!entries.empty()) std::memcpy(out.data() + 8, entries.data(), entries.size() * sizeof(OutlineEntry));
  return out;
}

std::shared_ptr<const Outline> outline_of_bytes(const polatsk::BlobStore::Bytes& bytes, size_t pixels) {
  uint64_t n = 0;
  if (bytes.size() < 8 || (bytes.size() - 8) % sizeof(OutlineEntry) != 0)
    throw RuntimeError("effect.tile: the outline blob is malformed");
  std::memcpy(&n, bytes.data(), 8);
  if (n != pixels) throw RuntimeError("effect.tile: the outline blob is for another image size");
  auto o = std::make_shared<Outline>();
  o->coverage.assign(pixels, 0.f);
  o->color.assign(pixels, Color(0.f));
  const size_t count = (bytes.size() - 8) / sizeof(OutlineEntry);
  for (size_t k = 0; k < count; ++k) {
    OutlineEntry e;
    std::memcpy(&e, bytes.data() + 8 + k * sizeof(OutlineEntry), sizeof(e));
    if (e.index >= pixels || !(e.coverage > 0.f && e.coverage <= 1.f))
      throw RuntimeError("effect.tile: the outline blob is malformed");
    o->coverage[e.index] = e.coverage;
    o->color[e.index] = Color(e.r, e.g, e.b);
  }
  return o;
}

// On a cluster node: the scene as nytr-effect loaded it (scene/remote.h), the tracer and the options.
std::shared_ptr<const EffectJob> rebuild_job(polatsk::BlobStore& blobs, const polatsk::BlobStore::Bytes& bytes) {
  scene::RemoteScene remote = scene::rebuild_remote_scene(blobs, bytes, "effect.tile", /*tool_trees=*/false);
  const nlohmann::json& x = remote.extra;
  for (const char* key : {"spp", "max_depth", "tile_size", "width", "height", "light_groups", "effect_channels"})
    if (!x.contains(key)) throw RuntimeError(std::string("effect.tile: the scene blob has no ") + key);
  auto job = std::make_shared<EffectJob>();
  job->owned = std::make_unique<EffectScene>(load_effect_scene(std::move(remote.desc)));
  job->scene = job->owned.get();
  job->options.spp = x["spp"].get<int>();
  job->options.max_depth = x["max_depth"].get<int>();
  job->options.tile_size = x["tile_size"].get<int>();
  job->options.threads = 1;
  job->tracer = std::make_unique<WhittedTracer>(*job->scene->world, job->scene->programs,
                                                WhittedSettings{job->options.max_depth});
  job->layout = film::FilmLayout{x["width"].get<int>(), x["height"].get<int>(),
                                 x["light_groups"].get<std::vector<std::string>>(), x["effect_channels"].get<bool>()};
  return job;
}

std::shared_ptr<const EffectJob> job_of(polatsk::TaskContext& ctx, polatsk::BlobId id) {
  return ctx.blobs().materialise<EffectJob>(
      id, [&ctx](const polatsk::BlobStore::Bytes& bytes) -> std::shared_ptr<const EffectJob> {
        return rebuild_job(ctx.blobs(), bytes);  // locally the job is always pre-seeded
      });
}

// The id most samples saw; escaped samples vote for the background, ties go to the smaller id (as
// the film resolves IndexOB.X).
uint32_t majority(std::vector<uint32_t>& ids) {
  std::sort(ids.begin(), ids.end());
  uint32_t best = film::kBackgroundId;
  size_t best_n = 0;
  for (size_t i = 0; i < ids.size();) {
    size_t j = i;
    while (j < ids.size() && ids[j] == ids[i]) ++j;
    if (j - i > best_n) {
      best_n = j - i;
      best = ids[i];
    }
    i = j;
  }
  return best;
}

std::vector<uint8_t> gbuffer_task(polatsk::TaskContext& ctx, const polatsk::TaskArgs& args) {
  TileArgs a = args.as<TileArgs>();
  auto job = job_of(ctx, a.job);
  const world::World& w = *job->scene->world;
  std::vector<GPixel> out;
  std::vector<uint32_t> objects, materials;
  for (int y = a.y0; y < a.y1; ++y) {
    for (int x = a.x0; x < a.x1; ++x) {
      double depth = 0;
      Vec3 N(0.f);
      int hits = 0;
      objects.clear();
      materials.clear();
      for (int s = 0; s < job->options.spp; ++s) {
        intersect::Ray ray = w.camera.generate(Vec2(float(x), float(y)) + sample_offset(s));
        intersect::Hit h;
        if (!w.intersector->intersect(ray, h)) {
          objects.push_back(film::kBackgroundId);
          materials.push_back(film::kBackgroundId);
          continue;
        }
        world::SurfaceInteraction si = w.interaction(ray, h);
        depth += w.camera.depth_of(si.P);
        N += si.N;
        ++hits;
        objects.push_back(si.object_id);
        materials.push_back(si.material_id);
      }
      GPixel p;
      p.depth = hits ? float(depth / hits) : kInfinity;
      N = hits ? N / float(hits) : Vec3(0.f);
      p.nx = N.x;
      p.ny = N.y;
      p.nz = N.z;
      p.object_id = majority(objects);
      p.material_id = majority(materials);
      out.push_back(p);
    }
  }
  return polatsk::result_of_span(std::span<const GPixel>(out));
}

std::vector<uint8_t> tile_task(polatsk::TaskContext& ctx, const polatsk::TaskArgs& args) {
  TileArgs a = args.as<TileArgs>();
  auto job = job_of(ctx, a.job);
  const world::World& w = *job->scene->world;
  const size_t pixels = size_t(job->layout.width) * size_t(job->layout.height);
  auto outline = ctx.blobs().materialise<Outline>(
      a.outline, [pixels](const polatsk::BlobStore::Bytes& bytes) { return outline_of_bytes(bytes, pixels); });
  film::Film tile(job->layout, film::PixelRect{a.x0, a.y0, a.x1, a.y1});
  uint64_t rays = 0;
  for (int y = a.y0; y < a.y1; ++y) {
    ctx.throw_if_cancelled();
    for (int x = a.x0; x < a.x1; ++x) {
      size_t pix = size_t(y) * size_t(job->layout.width) + size_t(x);
      float cov = outline->coverage[pix];
      for (int s = 0; s < job->options.spp; ++s) {
        Vec2 film_pos = Vec2(float(x), float(y)) + sample_offset(s);
        intersect::Ray ray = w.camera.generate(film_pos);
        LightBreakdown light;
        bool hit = false;
        world::SurfaceInteraction si;
        effector::RayCone cone{w.camera.cone_width(), w.camera.cone_spread()};
        Color L = job->tracer->trace(ray, cone, film_pos, 0, &light, &hit, &si, rays);
        film::SampleRecord rec;
        rec.L = L * (1.f - cov) + outline->color[pix] * cov;
        rec.alpha = hit ? 1.f : 0.f;
        // The light channels hold the Whitted light before effects (README.md).
        rec.emission = light.emission;
        rec.direct = light.direct();
        rec.indirect = light.indirect();
        rec.light_groups = job->layout.light_groups.empty() ? nullptr : light.group.data();
        rec.hit = hit;
        if (hit) {
          rec.depth = w.camera.depth_of(si.P);
          rec.P = si.P;
          rec.N = si.N;
          rec.albedo = light.albedo;
          rec.object_id = si.object_id;
          rec.material_id = si.material_id;
        }
        tile.add_sample(x, y, rec);
      }
    }
  }
  std::vector<uint8_t> out(sizeof(rays));
  std::memcpy(out.data(), &rays, sizeof(rays));
  std::vector<uint8_t> bytes = tile.serialize();
  out.insert(out.end(), bytes.begin(), bytes.end());
  return out;
}

}  // namespace

void register_effect_tasks() {
  static const bool once = [] {
    polatsk::register_task("effect.gbuffer", gbuffer_task);
    polatsk::register_task("effect.tile", tile_task);
    return true;
  }();
  (void)once;
}

EffectStats render_effects(const EffectScene& scene, film::Film& film, GBuffer* gbuffer_out,
                           const EffectOptions& options, const ProgressFn& progress) {
  register_effect_tasks();
  const world::World& w = *scene.world;
  if (w.light_group_names.size() > size_t(kMaxLightGroups))
    throw InputError(w.desc.file, "/light_groups",
                     "nytr-effect handles at most " + std::to_string(kMaxLightGroups) + " light groups");
  if (options.spp < 1) throw UsageError("samples per pixel must be at least 1");
  EffectStats stats;
  auto start = std::chrono::steady_clock::now();
  auto pool = polatsk::make_pool({options.threads, options.cluster, nullptr});
  stats.threads = pool->worker_count();

  // The job's blob: locally a key for the pre-seeded job; on a cluster the scene nodes rebuild.
  std::string identity;
  if (options.cluster.empty()) {
    identity = "nytr-effect|" + w.desc.document.dump() + "|" + std::to_string(options.spp) + "|" +
               std::to_string(options.max_depth);
    for (const auto& g : w.geometry_files) identity += "|" + g->source_hash();
  } else {
    const film::FilmLayout layout = film.layout();
    identity = scene::remote_scene_blob(w.desc, pool->blobs(),
                                        {{"spp", options.spp},
                                         {"max_depth", options.max_depth},
                                         {"tile_size", options.tile_size},
                                         {"width", layout.width},
                                         {"height", layout.height},
                                         {"light_groups", layout.light_groups},
                                         {"effect_channels", layout.effect_channels}});
  }
  polatsk::BlobId id = pool->blobs().put(identity.data(), identity.size());
  auto job = std::make_shared<EffectJob>();
  job->scene = &scene;
  job->tracer = std::make_unique<WhittedTracer>(w, scene.programs, WhittedSettings{options.max_depth});
  job->options = options;
  job->layout = film.layout();
  pool->blobs().put_materialised<EffectJob>(id, job);

  const int W = w.desc.film.width, H = w.desc.film.height, T = std::max(8, options.tile_size);
  std::vector<TileArgs> tiles;
  for (int y = 0; y < H; y += T)
    for (int x = 0; x < W; x += T)
      tiles.push_back({id, polatsk::BlobId{}, x, y, std::min(W, x + T), std::min(H, y + T)});
  auto batch = [&](const char* name) {
    std::vector<polatsk::Task> tasks;
    for (const TileArgs& t : tiles)
      tasks.push_back({name, polatsk::TaskArgs::of(t), float((t.x1 - t.x0) * (t.y1 - t.y0))});
    return tasks;
  };

  // Batch 1: primary visibility channels, then the outline coverage on the whole image.
  GBuffer g;
  g.resize(W, H);
  ProgressFn p1 = progress ? scaled_progress(progress, 0.0, 0.15) : ProgressFn();
  ProgressFn p2 = progress ? scaled_progress(progress, 0.15, 1.0) : ProgressFn();
  polatsk::RunStatus status = pool->run(
      batch("effect.gbuffer"),
      [&](polatsk::TaskId tid, std::vector<uint8_t> result) {
        const TileArgs& t = tiles[tid];
        std::vector<GPixel> px = polatsk::result_as_vector<GPixel>(result);
        if (px.size() != size_t(t.x1 - t.x0) * size_t(t.y1 - t.y0))
          throw RuntimeError("effect.gbuffer: malformed result");
        size_t k = 0;
        for (int y = t.y0; y < t.y1; ++y)
          for (int x = t.x0; x < t.x1; ++x, ++k) {
            size_t i = g.index(x, y);
            g.depth[i] = px[k].depth;
            g.N[i] = Vec3(px[k].nx, px[k].ny, px[k].nz);
            g.object_id[i] = px[k].object_id;
            g.material_id[i] = px[k].material_id;
          }
      },
      [&](double f, const std::string& label) { return p1 ? p1(f, label) : true; });
  if (status == polatsk::RunStatus::cancelled) throw polatsk::Cancelled();
  std::vector<const OutlineParams*> outline_of(scene.programs.size(), nullptr);
  for (size_t m = 0; m < scene.programs.size(); ++m)
    if (scene.programs[m].outline) outline_of[m] = &*scene.programs[m].outline;
  auto outline = std::make_shared<Outline>();
  outline->coverage = outline_coverage(g, outline_of, options.threads);
  outline->color.assign(outline->coverage.size(), Color(0.f));
  for (size_t i = 0; i < outline->coverage.size(); ++i)
    if (outline->coverage[i] > 0.f) outline->color[i] = outline_of[g.material_id[i]]->color;
  const polatsk::BlobId outline_id = pool->blobs().put(outline_bytes(*outline));
  pool->blobs().put_materialised<Outline>(outline_id, outline);
  for (TileArgs& t : tiles) t.outline = outline_id;

  // Batch 2: shading.
  status = pool->run(
      batch("effect.tile"),
      [&](polatsk::TaskId, std::vector<uint8_t> result) {
        uint64_t rays;
        if (result.size() < sizeof(rays)) throw RuntimeError("effect.tile: malformed result");
        std::memcpy(&rays, result.data(), sizeof(rays));
        stats.rays += rays;
        film.merge_tile(film::Film::deserialize(result.data() + sizeof(rays), result.size() - sizeof(rays)));
      },
      [&](double f, const std::string& label) { return p2 ? p2(f, label) : true; });
  if (status == polatsk::RunStatus::cancelled) throw polatsk::Cancelled();
  stats.camera_samples = uint64_t(W) * uint64_t(H) * uint64_t(options.spp);
  stats.render_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  if (gbuffer_out) *gbuffer_out = std::move(g);
  return stats;
}

EffectStats render_effects_to_files(const EffectScene& scene, const std::string& exr_path, const std::string& png_path,
                                    const EffectOptions& options, const ProgressFn& progress, double load_seconds) {
  // Check the outputs can be written before spending time on the render.
  AtomicOutput exr_probe(exr_path);
  std::unique_ptr<AtomicOutput> png_probe;
  if (!png_path.empty()) png_probe = std::make_unique<AtomicOutput>(png_path);
  const world::World& w = *scene.world;
  film::Film film(film::FilmLayout{w.desc.film.width, w.desc.film.height, w.light_group_names});
  polatsk::InterruptGuard interrupt;
  EffectStats stats;
  try {
    stats = render_effects(scene, film, nullptr, options, [&](double f, const std::string& label) {
      if (interrupt.requested()) return false;
      return progress ? progress(f, label) : true;
    });
  } catch (const polatsk::Cancelled&) {
    throw RuntimeError("interrupted: nothing was written");
  }
  stats.load_seconds = load_seconds;
  const auto& d = w.desc;
  std::vector<film::Film::Attribute> header = {
      {"nytr/version", version_string()},
      {"nytr/renderer", std::string("nytr-effect (path A: Whitted)")},
      {"nytr/scene", d.file},
      {"nytr/scene_hash", d.source_hash},
      {"nytr/scene_json", d.document.dump()},
      {"nytr/spp", options.spp},
      {"nytr/max_depth", options.max_depth},
      {"nytr/threads", stats.threads},
      {"nytr/load_seconds", stats.load_seconds},
      {"nytr/render_seconds", stats.render_seconds},
      {"nytr/camera_samples", double(stats.camera_samples)},
      {"nytr/rays", double(stats.rays)},
      {"nytr/light_groups", nlohmann::json(w.light_group_names).dump()},
  };
  film.write_exr(exr_path, w.object_names, w.material_names, header);
  if (!png_path.empty()) film.write_png(png_path);
  return stats;
}

}  // namespace nytr::effector
