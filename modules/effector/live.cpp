#include "effector/live.h"

#include <algorithm>
#include <chrono>
#include <memory>

#include "core/error.h"
#include "core/file.h"
#include "effector/cached.h"
#include "effector/filter.h"
#include "effector/through_specular.h"
#include "film/effect_frame.h"
#include "film/film.h"
#include "integrators/integrator.h"
#include "polatsk/interrupt.h"
#include "render/render.h"

namespace nytr::effector {

LiveStats live_to_files(const EffectScene& scene, const std::string& exr_path, const std::string& png_path,
                        const LiveOptions& options, const ProgressFn& progress, double load_seconds) {
  const world::World& w = *scene.world;
  check_programs_for_frame(scene);
  if (!w.desc.film.effect_channels)
    throw UsageError("path C live needs the world's film.effect_channels on (the light breakdown)");
  AtomicOutput exr_probe(exr_path);
  std::unique_ptr<AtomicOutput> png_probe;
  if (!png_path.empty()) png_probe = std::make_unique<AtomicOutput>(png_path);

  LiveStats stats;
  auto t0 = std::chrono::steady_clock::now();
  // The film nytr-render would write for the same document: same layout, same tiles, same samples.
  film::Film physical(film::FilmLayout{w.desc.film.width, w.desc.film.height, w.light_group_names, true});
  // The scene's integrator, made here so that its light queries (below) use what its preparation
  // passes made (the irradiance cache's records).
  std::shared_ptr<integrators::Integrator> integrator = integrators::configure(w.desc);
  render::RenderOptions ro;
  ro.integrator = integrator;
  ro.threads = options.threads;
  ro.cluster = options.cluster;
  ro.tile_size = options.tile_size;
  polatsk::InterruptGuard interrupt;
  render::RenderStats rs = render::render(w, physical, ro, [&](double f, const std::string& label) {
    if (interrupt.requested()) return false;
    return progress ? progress(f, label) : true;
  });
  if (rs.cancelled || interrupt.requested()) throw RuntimeError("interrupted: nothing was written");
  auto t1 = std::chrono::steady_clock::now();
  stats.physical_seconds = std::chrono::duration<double>(t1 - t0).count();
  stats.threads = rs.threads;
  stats.camera_samples = rs.camera_samples;
  stats.rays = rs.rays;

  // The cached path's code on the film's effect record: what write_exr stores as the effect part.
  film::EffectFrame frame = physical.effect_frame();
  // The filter before anything reads the breakdown, as the cached path does.
  if (options.filter) filter_frame(frame, FilterOptions{}, options.threads);
  // Points seen through mirrors and glass: their own effects, on light queries to the physical part
  // with the pixel's physical sample budget spread over the effect samples.
  SpecularStats ss;
  const int per_query = std::max(1, (w.desc.film.spp + options.spp - 1) / options.spp);
  const std::unique_ptr<integrators::RadianceQuery> query = integrator->radiance_query(w);
  const std::vector<SpecularReplacement> through = effects_through_specular(
      scene, frame, options.spp, per_query, options.max_depth, options.threads, &ss, query.get());
  stats.specular_pixels = ss.pixels;
  stats.light_queries = ss.queries;
  stats.rays += ss.rays;
  const BigScratch<float> rgba = apply_to_frame(scene, frame, options.spp, options.threads, &through);
  stats.effect_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t1).count();
  write_effect_frame(scene, rgba, exr_path, png_path, options.spp,
                     {{"nytr/renderer", std::string("nytr-effect (path C: live)")},
                      {"nytr/physical_spp", w.desc.film.spp},
                      {"nytr/filter", std::string(options.filter ? "a-trous" : "none")},
                      {"nytr/render_seconds", stats.physical_seconds + stats.effect_seconds},
                      {"nytr/physical_seconds", stats.physical_seconds},
                      {"nytr/effect_seconds", stats.effect_seconds},
                      {"nytr/specular_pixels", double(stats.specular_pixels)},
                      {"nytr/light_queries", double(stats.light_queries)},
                      {"nytr/load_seconds", load_seconds}});
  return stats;
}

}  // namespace nytr::effector
