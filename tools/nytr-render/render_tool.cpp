#include "render_tool.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>

#include "core/error.h"
#include "core/file.h"
#include "core/json.h"
#include "core/log.h"
#include "core/tool.h"
#include "effector/effect_render.h"
#include "effector/effects.h"
#include "film/film.h"
#include "geotiff.h"
#include "integrators/integrator.h"
#include "pbs/texture.h"
#include "render/render.h"
#include "scene/scene.h"
#include "scene/source.h"

namespace nytr::tools {

using json = nlohmann::json;

int run_render(const RenderCommand& cmd) {
  check_output_extension(cmd.output, {"exr"});
  check_output_not_input(cmd.output, {cmd.input});
  film::set_preview_settings({cmd.exposure, film::parse_view_transform(cmd.view)});
  auto t0 = std::chrono::steady_clock::now();
  scene::SceneSource src = scene::scene_source(cmd);
  check_output_not_input(cmd.output, src.inputs);
  if (!cmd.geotiff.empty()) check_output_not_input(cmd.geotiff, src.inputs);
  scene::SceneDesc desc = scene::parse_scene(json::parse(src.document_json), src.file, src.base_dir);
  // An unknown integrator named in the scene file is bad input (exit 3 at its JSON path); one given
  // with --integrator is a usage error.
  bool known = false;
  for (const auto& i : integrators::integrator_registry()) known = known || i.name == desc.integrator.type;
  if (!known && cmd.integrator)
    throw UsageError("--integrator: unknown integrator '" + *cmd.integrator +
                     "'; valid integrators: " + integrators::integrator_names());
  if (!known)
    throw InputError(
        src.file, "/integrator/type",
        "unknown integrator '" + desc.integrator.type + "'; valid integrators: " + integrators::integrator_names());
  // Path B renders the light of materials that end in effect nodes; nytr-effect applies the effects.
  // Their effect nodes are checked now, as nytr-effect checks them, so that a path-C frame is not
  // rendered for a scene nytr-effect then refuses (issue 16, class 13).
  std::vector<std::string> groups;
  for (const auto& [group, members] : desc.light_groups) groups.push_back(group);
  if (!desc.light_groups.empty()) groups.push_back("default");
  for (const auto& [name, graph] : effector::split_effect_materials(desc)) {
    (void)effector::compile_effects(graph, groups, pbs::TextureFiles::shared());
    log::info("material '" + name + "': its effect nodes (output '" + graph.output +
              "') are left to nytr-effect; rendering the light-integration node beneath them");
  }
  std::string png;
  if (!cmd.no_preview) {
    std::filesystem::path p(cmd.output);
    png = (p.parent_path() / (p.stem().string() + ".png")).string();
  }
  check_output_not_input(png, src.inputs);  // the preview beside the output
  if (!cmd.geotiff.empty() && file_extension(cmd.geotiff) != "tif" && file_extension(cmd.geotiff) != "tiff")
    throw UsageError("--geotiff must name a .tif file (got '" + cmd.geotiff + "')");
  {
    // Fail on an unwritable output before loading anything heavy.
    AtomicOutput probe(cmd.output);
    if (!cmd.geotiff.empty()) AtomicOutput geotiff_probe(cmd.geotiff);
  }
  // The integrator from its settings: bad ones fail here, before any geometry is loaded.
  std::shared_ptr<integrators::Integrator> integrator = integrators::configure(desc);
  TerminalProgress load_progress("loading");
  auto world = world::build_world(std::move(desc), load_progress.fn());
  load_progress.finish();
  std::optional<GeoTiffPlan> geotiff;
  if (!cmd.geotiff.empty()) geotiff = plan_geotiff(*world);  // refuses before anything is rendered
  double load_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

  render::RenderOptions opts;
  opts.threads = cmd.threads;
  opts.cluster = cmd.cluster;
  opts.tile_size = cmd.tile_size;
  opts.integrator = integrator;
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
