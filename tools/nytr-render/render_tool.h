// nytr-render as a library function: tests and pipelines call it in-process, main() only parses.
#pragma once

#include <nlohmann/json.hpp>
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
  std::string env;   // --env FILE.exr|.hdr: an image environment light (lat-long), added to the scene's lights
  bool sky = false;  // --sky: a physical sky with its sun (Preetham), added to the scene's lights
  std::vector<std::string> sets;
  std::string geotiff;  // also write the beauty as a GeoTIFF (top-down orthographic view of a georeferenced .nyh)
  bool no_preview = false;
  float exposure = 0.f;           // PNG preview: EV
  std::string view = "standard";  // PNG preview: standard | filmic
  int threads = 0;
  std::string cluster;  // --cluster HOST:PORT, "" = local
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

// True when the scene document has a light: a `lights` entry, or an object whose materials (the
// scene's, or those its .nyg carries) hold an emission node. Geometry that cannot be opened counts
// as lit (the world build reports it). Relative paths resolve against `base_dir`.
bool scene_has_light(const nlohmann::json& doc, const std::string& base_dir);

// Lights a scene that has none, the way a studio does: a neutral grey environment and a key light
// (directional, 4° wide) from above the camera's left shoulder, named "default_environment" and
// "default_key" (so the EXR header's nytr/scene_json records them). The camera must be in the
// document.
void add_default_lighting(nlohmann::json& doc);

// Renders and writes the outputs; returns the process exit code (errors are thrown).
int run_render(const RenderCommand& cmd);

}  // namespace nytr::tools
