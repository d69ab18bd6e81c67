#include "render_tool.h"

#include <chrono>
#include <cstdio>
#include <filesystem>

#include "core/error.h"
#include "core/file.h"
#include "core/log.h"
#include "effector/effect_render.h"
#include "film/film.h"
#include "geotiff.h"
#include "render/render.h"
#include "scene/scene.h"
#include "scene/source.h"

namespace nytr::tools {

using json = nlohmann::json;

int run_render(const RenderCommand& cmd) {
  if (file_extension(cmd.output) != "exr") throw UsageError("-o must name an .exr file (got '" + cmd.output + "')");
  auto t0 = std::chrono::steady_clock::now();
  scene::SceneSource src = scene::scene_source(cmd);
  scene::SceneDesc desc = scene::parse_scene(json::parse(src.document_json), src.file, src.base_dir);
  // Path B renders the light of materials that end in effect nodes; nytr-effect applies the effects.
  for (const auto& [name, graph] : effector::split_effect_materials(desc))
    log::info("material '" + name + "': its effect nodes (output '" + graph.output +
              "') are left to nytr-effect; rendering the light-integration node beneath them");
  std::string png;
  if (!cmd.no_preview) {
    std::filesystem::path p(cmd.output);
    png = (p.parent_path() / (p.stem().string() + ".png")).string();
  }
  if (!cmd.geotiff.empty() && file_extension(cmd.geotiff) != "tif" && file_extension(cmd.geotiff) != "tiff")
    throw UsageError("--geotiff must name a .tif file (got '" + cmd.geotiff + "')");
  {
    // Fail on an unwritable output before loading anything heavy.
    AtomicOutput probe(cmd.output);
    if (!cmd.geotiff.empty()) AtomicOutput geotiff_probe(cmd.geotiff);
  }
  TerminalProgress load_progress("loading");
  auto world = world::build_world(std::move(desc), load_progress.fn());
  load_progress.finish();
  std::optional<GeoTiffPlan> geotiff;
  if (!cmd.geotiff.empty()) geotiff = plan_geotiff(*world);  // refuses before anything is rendered
  double load_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

  render::RenderOptions opts;
  opts.threads = cmd.threads;
  opts.tile_size = cmd.tile_size;
  TerminalProgress progress("rendering");
  render::RenderStats s = render::render_to_files(*world, cmd.output, png, opts, progress.fn(), load_s);
  progress.finish();
  if (geotiff) write_geotiff(cmd.geotiff, film::read_exr(cmd.output), *geotiff);
  char line[256];
  std::snprintf(line, sizeof line,
                "%dx%d, %d spp, %s, %d threads: render %.3f s (load %.3f s), %.3f Msamples/s, %.2f Mrays/s; "
                "cpu %.3f s, %.3f Msamples per cpu-second",
                world->desc.film.width, world->desc.film.height, world->desc.film.spp,
                world->desc.integrator.type.c_str(), s.threads, s.render_seconds, load_s,
                double(s.camera_samples) / s.render_seconds * 1e-6, double(s.rays) / s.render_seconds * 1e-6,
                s.render_cpu_seconds, double(s.camera_samples) / std::max(1e-9, s.render_cpu_seconds) * 1e-6);
  log::info(line);
  return 0;
}

}  // namespace nytr::tools
