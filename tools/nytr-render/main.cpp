// nytr-render: the physical renderer (path B). See README.md and formats/scene/SPEC.md.
#include <CLI/CLI.hpp>
#include <cstdint>
#include <cstdio>

#include "core/error.h"
#include "core/tool.h"
#include "integrators/integrator.h"
#include "pbs/node.h"
#include "polatsk/cli.h"
#include "render_tool.h"

namespace {

nytr::Vec3 parse_vec3(const std::string& s, const std::string& flag) {
  std::vector<float> v = nytr::parse_float_list(s, flag, 3);  // finite, no overflow
  return {v[0], v[1], v[2]};
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"nytr-render: physically based rendering of a scene (.json) or a geometry file (.nyg)"};
  nytr::CommonOptions common;
  nytr::add_common_options(app, common);
  nytr::tools::RenderCommand cmd;
  std::string pos, look, up, list, describe;
  float fov = -1;
  int spp = 0;
  int64_t seed = -1;
  std::string size, integrator;
  app.add_option("input", cmd.input, "Scene file (.json) or geometry file (.nyg, quick form)");
  app.add_option("-o,--output", cmd.output, "Output multi-channel EXR; a PNG preview is written beside it");
  app.add_option("--camera-pos", pos, "Camera position X,Y,Z");
  app.add_option("--camera-look", look, "Point the camera looks at X,Y,Z");
  app.add_option("--camera-up", up, "Camera up vector X,Y,Z");
  app.add_option("--fov", fov, "Vertical field of view in degrees");
  app.add_option("--size", size, "Image size WxH");
  app.add_option("--spp", spp, "Samples per pixel")->check(CLI::Range(1, 1 << 24));
  app.add_option("--seed", seed, "Sampler seed (0 to 2147483647)")->check(CLI::Range(int64_t(0), int64_t(INT32_MAX)));
  app.add_option("--integrator", integrator, "Light-transport algorithm: " + nytr::integrators::integrator_names());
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
  app.add_option("--list", list, "List things and exit: nodes | integrators");
  app.add_option("--describe", describe, "Print the manual of a shade-tree node or an integrator and exit");
  return nytr::run_tool("nytr-render", app, argc, argv, common, [&]() -> int {
    if (!list.empty()) {
      if (list == "nodes")
        std::fputs(nytr::pbs::list_nodes_text().c_str(), stdout);
      else if (list == "integrators")
        std::fputs(nytr::integrators::list_integrators_text().c_str(), stdout);
      else
        throw nytr::UsageError("--list takes nodes or integrators");
      return 0;
    }
    if (!describe.empty()) {
      bool integrator = false;
      for (const auto& i : nytr::integrators::integrator_registry()) integrator = integrator || i.name == describe;
      std::fputs(
          (integrator ? nytr::integrators::describe_integrator_text(describe) : nytr::pbs::describe_node_text(describe))
              .c_str(),
          stdout);
      return 0;
    }
    if (cmd.input.empty()) throw nytr::UsageError("no input given (a scene .json or a .nyg); see --help");
    if (cmd.output.empty()) throw nytr::UsageError("no output given (-o OUT.exr)");
    if (!pos.empty()) cmd.camera_pos = parse_vec3(pos, "--camera-pos");
    if (!look.empty()) cmd.camera_look = parse_vec3(look, "--camera-look");
    if (!up.empty()) cmd.camera_up = parse_vec3(up, "--camera-up");
    if (fov != -1) cmd.fov = fov;  // range checked with the scene (camera.fov)
    if (!size.empty()) cmd.size = size;
    if (spp > 0) cmd.spp = spp;
    if (seed >= 0) cmd.seed = seed;
    if (!integrator.empty()) cmd.integrator = integrator;
    cmd.sets = common.sets;
    cmd.threads = common.threads;
    return nytr::tools::run_render(cmd);
  });
}
