#include "effect_tool.h"

#include <chrono>
#include <cstdio>
#include <filesystem>

#include "core/error.h"
#include "core/file.h"
#include "core/log.h"
#include "effector/cached.h"
#include "effector/effect_render.h"
#include "effector/filter.h"
#include "effector/live.h"
#include "film/film.h"
#include "pbs/texture.h"
#include "scene/scene.h"
#include "scene/source.h"

namespace nytr::tools {

int run_effect(const EffectCommand& cmd) {
  check_output_extension(cmd.output, {"exr"});
  check_output_not_input(cmd.output, {cmd.input, cmd.physical});
  if (cmd.filter && !cmd.live && cmd.physical.empty())
    throw UsageError("--filter denoises path C's light breakdown: give it with --physical FRAME.exr or --live");
  if (!cmd.cluster.empty() && !cmd.physical.empty())
    log::warn("--cluster: path C cached re-runs the effects on this machine (its work is a pass over the frame)");
  if (cmd.live && !cmd.physical.empty())
    throw UsageError("--live and --physical exclude each other (live renders the frame --physical reads)");
  film::set_preview_settings({cmd.exposure, film::parse_view_transform(cmd.view)});
  auto t0 = std::chrono::steady_clock::now();
  // The scene document as nytr-render builds it from the same options.
  scene::SourceOptions rc;
  rc.input = cmd.input;
  rc.size = cmd.size;
  // Path C cached renders at the frame's size: read from its header (a few kilobytes) unless given.
  if (!cmd.physical.empty() && !cmd.size) {
    film::ExrHeader h = film::read_exr_header(cmd.physical);
    rc.size = std::to_string(h.width) + "x" + std::to_string(h.height);
  }
  rc.sets = cmd.sets;
  rc.env = cmd.env;
  rc.sky = cmd.sky;
  // Live renders what `nytr-render --set film.effect_channels=true` renders: the same document.
  if (cmd.live) rc.sets.push_back("film.effect_channels=true");
  scene::SceneSource src = scene::scene_source(rc);
  src.inputs.push_back(cmd.physical);
  check_output_not_input(cmd.output, src.inputs);
  scene::SceneDesc desc = scene::parse_scene(nlohmann::json::parse(src.document_json), src.file, src.base_dir);
  std::string png;
  if (!cmd.no_preview) {
    std::filesystem::path p(cmd.output);
    png = (p.parent_path() / (p.stem().string() + ".png")).string();
  }
  check_output_not_input(png, src.inputs);  // the preview beside the output
  {
    AtomicOutput probe(cmd.output);  // fail on an unwritable output before loading anything heavy
  }
  // A cached re-run evaluates no physical material: its image textures need not be read (nor
  // OpenImageIO loaded), only be there.
  if (!cmd.physical.empty()) pbs::TextureFiles::shared().defer_opening(true);
  TerminalProgress load_progress("loading");
  effector::EffectScene scene = effector::load_effect_scene(std::move(desc), load_progress.fn());
  load_progress.finish();
  double load_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

  if (!cmd.physical.empty()) {
    const effector::FilterOptions filter;
    effector::CachedStats s = effector::cached_to_files(scene, cmd.physical, cmd.output, png, cmd.spp, cmd.threads,
                                                        cmd.filter ? &filter : nullptr);
    char line[512];
    std::snprintf(
        line, sizeof line,
        "%dx%d, path C cached from %s: read %.3f s, filter %.3f s, effects %.3f s, write %.3f s (load %.3f s)",
        scene.world->desc.film.width, scene.world->desc.film.height, cmd.physical.c_str(), s.read_seconds,
        s.filter_seconds, s.effect_seconds, s.write_seconds, load_s);
    log::info(line);
    return 0;
  }
  if (cmd.live) {
    effector::LiveOptions lo;
    lo.threads = cmd.threads;
    lo.cluster = cmd.cluster;
    lo.tile_size = cmd.tile_size;
    lo.spp = cmd.spp;
    lo.max_depth = cmd.max_depth;
    lo.filter = cmd.filter;
    TerminalProgress progress("rendering");
    effector::LiveStats s = effector::live_to_files(scene, cmd.output, png, lo, progress.fn(), load_s);
    progress.finish();
    char line[512];
    std::snprintf(line, sizeof line,
                  "%dx%d, path C live, %d physical spp, %d threads: physical %.3f s, effects %.3f s (%llu pixels "
                  "through mirrors and glass, %llu light queries) (load %.3f s)",
                  scene.world->desc.film.width, scene.world->desc.film.height, scene.world->desc.film.spp, s.threads,
                  s.physical_seconds, s.effect_seconds, (unsigned long long)s.specular_pixels,
                  (unsigned long long)s.light_queries, load_s);
    log::info(line);
    return 0;
  }
  effector::EffectOptions opts;
  opts.threads = cmd.threads;
  opts.cluster = cmd.cluster;
  opts.spp = cmd.spp;
  opts.max_depth = cmd.max_depth;
  opts.tile_size = cmd.tile_size;
  TerminalProgress progress("rendering");
  effector::EffectStats s = effector::render_effects_to_files(scene, cmd.output, png, opts, progress.fn(), load_s);
  progress.finish();
  char line[256];
  std::snprintf(line, sizeof line,
                "%dx%d, %d spp, Whitted depth %d, %d threads: render %.3f s (load %.3f s), %.2f Mrays/s",
                scene.world->desc.film.width, scene.world->desc.film.height, opts.spp, opts.max_depth, s.threads,
                s.render_seconds, load_s, double(s.rays) / std::max(1e-9, s.render_seconds) * 1e-6);
  log::info(line);
  return 0;
}

}  // namespace nytr::tools
