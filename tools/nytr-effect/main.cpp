// nytr-effect: the effector compositor. Path A: a classical Whitted ray tracer evaluating each
// material's view response and its effect nodes (modules/effector/README.md).
#include <CLI/CLI.hpp>
#include <cstdio>

#include "core/error.h"
#include "core/tool.h"
#include "effect_tool.h"
#include "pbs/node.h"
#include "pbs/node_catalogue.h"
#include "polatsk/cli.h"

int main(int argc, char** argv) {
  CLI::App app{"nytr-effect: effector rendering (path A: Whitted ray tracing + effect nodes) of a scene (.json)"};
  nytr::CommonOptions common;
  nytr::add_common_options(app, common);
  nytr::tools::EffectCommand cmd;
  app.add_option("input", cmd.input, "Scene file (.json), or a geometry file (.nyg) with its own materials");
  app.add_option("-o,--output", cmd.output,
                 "Output EXR (path A: every channel; path C: the effected R G B A, the frame keeps the rest); a PNG "
                 "preview is written beside it");
  app.add_option("--size", cmd.size, "Image size WxH (overrides film.width/height)");
  app.add_option("--spp", cmd.spp, "Camera samples per pixel (antialiasing; film.spp is the physical renderer's)")
      ->check(CLI::Range(1, 4096));
  app.add_option("--max-depth", cmd.max_depth,
                 "Mirror and glass bounces followed (path A; path C live, to the surfaces they show)")
      ->check(CLI::Range(0, 64));
  app.add_option("--tile-size", cmd.tile_size, "Tile edge in pixels (work unit of a task)")->check(CLI::Range(8, 1024));
  app.add_option("--physical", cmd.physical,
                 "Path C, cached: re-run the effect nodes on this nytr-render frame (rendered with "
                 "--set film.effect_channels=true) instead of ray tracing");
  app.add_flag("--live", cmd.live,
               "Path C, live: render the physical light breakdown in-process (film.spp samples, as nytr-render "
               "with film.effect_channels=true) and re-run the effect nodes on it as --physical does; mirrors and "
               "glass show the effects of what they reflect and refract");
  app.add_option("--env", cmd.env, "Light the scene with a lat-long environment image (HDRI), added to its lights")
      ->type_name("FILE.exr|.hdr");
  app.add_flag("--sky", cmd.sky, "Light the scene with a physical daylight sky and sun, added to its lights");
  app.add_flag("--filter", cmd.filter,
               "Path C: denoise the light breakdown before the effects (edge-aware a-trous wavelets guided by "
               "albedo, normal, depth and object id), so effects on a frame of few samples follow the converged light");
  app.add_flag("--no-preview", cmd.no_preview, "Do not write the PNG preview");
  app.add_option("--exposure", cmd.exposure, "PNG preview: scale the light by 2^EV before the view transform")
      ->type_name("EV")
      ->check(CLI::Range(-30.f, 30.f));
  app.add_option("--view", cmd.view,
                 "PNG preview: view transform, standard (sRGB, clipped at 1) or filmic (AgX-like, highlights roll "
                 "off); recorded in the EXR's nytr/preview")
      ->check(CLI::IsMember({"standard", "filmic"}));
  polatsk::add_cluster_options(app, cmd.cluster);
  nytr::CatalogueOptions catalogues(app, {nytr::pbs::node_catalogue()});
  return nytr::run_tool("nytr-effect", app, argc, argv, common, [&]() -> int {
    if (catalogues.print()) return 0;
    if (cmd.input.empty()) throw nytr::UsageError("no input given (a scene .json or a .nyg); see --help");
    if (cmd.output.empty()) throw nytr::UsageError("no output given (-o OUT.exr)");
    cmd.sets = common.sets;
    cmd.threads = common.threads;
    return nytr::tools::run_effect(cmd);
  });
}
