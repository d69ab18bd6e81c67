#include "mesh_tool.h"

namespace nytr::tools {

int run_mesh(const MeshCommand& cmd, const ProgressFn& progress) {
  mesh::build_geometry(cmd.input, cmd.output, cmd, progress);
  return 0;
}

}  // namespace nytr::tools
