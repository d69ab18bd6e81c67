// nytr-render: the physical renderer (path B). See README.md and formats/scene/SPEC.md.
#include <CLI/CLI.hpp>
#include <cstdint>
#include <cstdio>

#include "core/error.h"
#include "core/tool.h"
#include "integrators/catalogue.h"
#include "integrators/integrator.h"
#include "pbs/node.h"
#include "pbs/node_catalogue.h"
#include "polatsk/cli.h"
#include "render_tool.h"

namespace {

// An X,Y,Z option read straight into `field` (finite, no overflow: parse_float_list's UsageError).
void add_vec3_option(CLI::App& app, const std::string& flag, std::optional<nytr::Vec3>& field,
                     const std::string& help) {
  app.add_option_function<std::string>(
         flag,
         [&field, flag](const std::string& s) {
           std::vector<float> v = nytr::parse_float_list(s, flag, 3);
           field = nytr::Vec3(v[0], v[1], v[2]);
         },
         help)
      ->type_name("X,Y,Z");
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"nytr-render: physically based rendering of a scene (.json) or a geometry file (.nyg)"};
  nytr::CommonOptions common;
  nytr::add_common_options(app, common);
  nytr::tools::RenderCommand cmd;
  app.add_option("input", cmd.input, "Scene file (.json) or geometry file (.nyg, quick form)");
  app.add_option("-o,--output", cmd.output, "Output multi-channel EXR; a PNG preview is written beside it");
  add_vec3_option(app, "--camera-pos", cmd.camera_pos, "Camera position X,Y,Z");
  add_vec3_option(app, "--camera-look", cmd.camera_look, "Point the camera looks at X,Y,Z");
  add_vec3_option(app, "--camera-up", cmd.camera_up, "Camera up vector X,Y,Z");
  app.add_option("--fov", cmd.fov, "Vertical field of view in degrees");  // range checked with the scene (camera.fov)
  app.add_option("--size", cmd.size, "Image size WxH");
  app.add_option("--spp", cmd.spp, "Samples per pixel")->check(CLI::Range(1, 1 << 24));
  app.add_option("--seed", cmd.seed, "Sampler seed (0 to 2147483647)")
      ->check(CLI::Range(int64_t(0), int64_t(INT32_MAX)));
  app.add_option("--integrator", cmd.integrator, "Light-transport algorithm: " + nytr::integrators::integrator_names());
  app.add_option("--tile-size", cmd.tile_size, "Tile edge in pixels (work unit of a task)")->check(CLI::Range(8, 1024));
  app.add_option(
         "--geotiff", cmd.geotiff,
         "Also write the image as a GeoTIFF with the heightmap's georeference (orthographic top-down view of one "
         "georeferenced .nyh, north up)")
      ->type_name("FILE.tif");
  polatsk::add_cluster_options(app, cmd.cluster);
  app.add_option("--env", cmd.env, "Light the scene with a lat-long environment image (HDRI), added to its lights")
      ->type_name("FILE.exr|.hdr");
  app.add_flag("--sky", cmd.sky, "Light the scene with a physical daylight sky and sun, added to its lights");
  app.add_flag("--no-preview", cmd.no_preview, "Do not write the PNG preview");
  app.add_option("--exposure", cmd.exposure, "PNG preview: scale the light by 2^EV before the view transform")
      ->type_name("EV")
      ->check(CLI::Range(-30.f, 30.f));
  app.add_option("--view", cmd.view,
                 "PNG preview: view transform, standard (sRGB, clipped at 1) or filmic (AgX-like, highlights roll "
                 "off); recorded in the EXR's nytr/preview")
      ->check(CLI::IsMember({"standard", "filmic"}));
  nytr::CatalogueOptions catalogues(app, {nytr::pbs::node_catalogue(), nytr::integrators::integrator_catalogue()});
  return nytr::run_tool("nytr-render", app, argc, argv, common, [&]() -> int {
    if (catalogues.print()) return 0;
    if (cmd.input.empty()) throw nytr::UsageError("no input given (a scene .json or a .nyg); see --help");
    if (cmd.output.empty()) throw nytr::UsageError("no output given (-o OUT.exr)");
    cmd.sets = common.sets;
    cmd.threads = common.threads;
    return nytr::tools::run_render(cmd);
  });
}
