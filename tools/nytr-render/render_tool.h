// nytr-render as a library function: tests and pipelines call it in-process, main() only parses.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "scene/source.h"

namespace nytr::tools {

// The scene options (scene/source.h), then what only nytr-render does with the scene.
struct RenderCommand : scene::SourceOptions {
  std::string output;   // .exr; a .png preview is written beside it unless no_preview
  std::string geotiff;  // also write the beauty as a GeoTIFF (top-down orthographic view of a georeferenced .nyh)
  bool no_preview = false;
  int threads = 0;
  int tile_size = 32;
};

// Renders and writes the outputs; returns the process exit code (errors are thrown).
int run_render(const RenderCommand& cmd);

}  // namespace nytr::tools
