// nytr-render as a library function: tests and pipelines call it in-process, main() only parses.
#pragma once

#include <nlohmann/json.hpp>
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
  float exposure = 0.f;           // PNG preview: EV
  std::string view = "standard";  // PNG preview: standard | filmic
  int threads = 0;
  std::string cluster;  // --cluster HOST:PORT, "" = local
  int tile_size = 32;
};

// Renders and writes the outputs; returns the process exit code (errors are thrown).
int run_render(const RenderCommand& cmd);

}  // namespace nytr::tools
