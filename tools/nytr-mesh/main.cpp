// nytr-mesh INPUT -o OUT.nyg — imports OBJ+MTL, PLY or glTF 2.0 into a .nyg geometry file.
#include <CLI/CLI.hpp>

#include "core/progress.h"
#include "core/tool.h"
#include "mesh_tool.h"

int main(int argc, char** argv) {
  CLI::App app{"Imports a triangle mesh (Wavefront OBJ+MTL, PLY, glTF 2.0 .gltf/.glb) into a .nyg geometry file.",
               "nytr-mesh"};
  nytr::CommonOptions common;
  nytr::add_common_options(app, common, /*with_set=*/false);
  nytr::tools::MeshCommand cmd;
  app.add_option("INPUT", cmd.input, "Mesh to import (.obj, .ply, .gltf, .glb)")->required();
  app.add_option("-o,--output", cmd.output, "Geometry file to write (.nyg)")->required();
  app.add_option("--crease-angle", cmd.crease_angle_deg,
                 "Where the file has no normals: edges whose faces meet at more than DEG stay sharp "
                 "(0 = flat, 180 = smooth)")
      ->type_name("DEG")
      ->check(CLI::Range(0.0, 180.0))
      ->capture_default_str();
  app.add_flag("--allow-outside-files", cmd.allow_outside_files,
               "Read material libraries, textures and buffers that the model names outside its own folder "
               "(../, absolute paths, symbolic links out of it); refused by default");
  return nytr::run_tool("nytr-mesh", app, argc, argv, common, [&] {
    nytr::TerminalProgress progress("nytr-mesh");
    int code = nytr::tools::run_mesh(cmd, progress.fn());
    progress.finish();
    return code;
  });
}
