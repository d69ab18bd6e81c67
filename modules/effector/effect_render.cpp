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
  int x0, y0, x1, y1;
};

// One pixel of the G-buffer as a task returns it.
struct GPixel {
  float depth, nx, ny, nz;
  uint32_t object_id, material_id;
};

struct EffectJob {
  const EffectScene* scene = nullptr;
  std::unique_ptr<WhittedTracer> tracer;
  EffectOptions options;
  film::FilmLayout layout;
  // Filled between the two batches.
  BigVector<float> outline;          // coverage per pixel
  std::vector<Color> outline_color;  // per pixel
};

std::shared_ptr<const EffectJob> job_of(polatsk::TaskContext& ctx, polatsk::BlobId id) {
  return ctx.blobs().materialise<EffectJob>(
      id, [](const polatsk::BlobStore::Bytes&) -> std::shared_ptr<const EffectJob> {
        // Rebuilding the scene from its blob is the cluster backend's job; locally it is pre-seeded.
        throw RuntimeError("effect tasks: the scene is not available in this process");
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
  film::Film tile(job->layout, film::PixelRect{a.x0, a.y0, a.x1, a.y1});
  uint64_t rays = 0;
  for (int y = a.y0; y < a.y1; ++y) {
    ctx.throw_if_cancelled();
    for (int x = a.x0; x < a.x1; ++x) {
      size_t pix = size_t(y) * size_t(job->layout.width) + size_t(x);
      float cov = job->outline[pix];
      for (int s = 0; s < job->options.spp; ++s) {
        Vec2 film_pos = Vec2(float(x), float(y)) + sample_offset(s);
        intersect::Ray ray = w.camera.generate(film_pos);
        LightBreakdown light;
        bool hit = false;
        world::SurfaceInteraction si;
        effector::RayCone cone{w.camera.cone_width(), w.camera.cone_spread()};
        Color L = job->tracer->trace(ray, cone, film_pos, 0, &light, &hit, &si, rays);
        film::SampleRecord rec;
        rec.L = L * (1.f - cov) + job->outline_color[pix] * cov;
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
  auto pool = polatsk::make_pool({options.threads, "", nullptr});
  stats.threads = pool->worker_count();

  std::string identity = "nytr-effect|" + w.desc.document.dump() + "|" + std::to_string(options.spp) + "|" +
                         std::to_string(options.max_depth);
  for (const auto& g : w.geometry_files) identity += "|" + g->source_hash();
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
    for (int x = 0; x < W; x += T) tiles.push_back({id, x, y, std::min(W, x + T), std::min(H, y + T)});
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
  job->outline = outline_coverage(g, outline_of, options.threads);
  job->outline_color.assign(job->outline.size(), Color(0.f));
  for (size_t i = 0; i < job->outline.size(); ++i)
    if (job->outline[i] > 0.f) job->outline_color[i] = outline_of[g.material_id[i]]->color;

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
