// nytr-mesh's entry point: the command line as one struct and the function main() calls (the
// import itself is the library of mesh_lib.h, which tests and polatsk tasks also call).
#pragma once

#include <string>

#include "core/progress.h"
#include "mesh_lib.h"

namespace nytr::tools {

struct MeshCommand : mesh::MeshOptions {
  std::string input, output;  // the mesh to import, the .nyg to write
};

// mesh::build_geometry with the command's files; returns the exit code (errors are thrown).
int run_mesh(const MeshCommand& cmd, const ProgressFn& progress = {});

}  // namespace nytr::tools
