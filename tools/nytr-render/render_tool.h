// nytr-render as a library function: tests and pipelines call it in-process, main() only parses.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "core/math.h"

namespace nytr::tools {

struct RenderCommand {
  std::string input;   // scene .json, or a .nyg for the quick form
  std::string output;  // .exr; a .png preview is written beside it unless no_preview
  std::optional<Vec3> camera_pos, camera_look, camera_up;
  std::optional<float> fov;
  std::optional<std::string> size;  // "WxH"
  std::optional<int> spp;
  std::optional<int64_t> seed;
  std::optional<std::string> integrator;
  std::vector<std::string> sets;
  std::string geotiff;  // also write the beauty as a GeoTIFF (top-down orthographic view of a georeferenced .nyh)
  bool no_preview = false;
  int threads = 0;
  int tile_size = 32;
};

// The scene document a command describes: the scene file (or the quick form's document) with the
// command-line settings applied, --set last.
struct SceneSource {
  std::string file, base_dir;
  std::string document_json;
  // The scene file and every existing file its document names (geometry, textures, environment
  // maps), resolved as the scene resolves paths: what no output may overwrite.
  std::vector<std::string> inputs;
};
SceneSource scene_source(const RenderCommand& cmd);

// Renders and writes the outputs; returns the process exit code (errors are thrown).
int run_render(const RenderCommand& cmd);

}  // namespace nytr::tools
