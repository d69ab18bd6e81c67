// scene/source.h — the scene document a tool's command line describes: the scene file (or, for a
// .nyg, the quick form's document) with the command-line settings applied, --set last. nytr-render
// and nytr-effect build it the same way from the same options.
#pragma once

#include <cstdint>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "core/math.h"

namespace nytr::scene {

// The options that change the scene document (each tool declares its own flags for them).
struct SourceOptions {
  std::string input;  // scene .json, or a .nyg for the quick form
  std::optional<Vec3> camera_pos, camera_look, camera_up;
  std::optional<float> fov;
  std::optional<std::string> size;  // "WxH"
  std::optional<int> spp;
  std::optional<int64_t> seed;
  std::optional<std::string> integrator;
  std::string env;   // --env FILE.exr|.hdr: an image environment light (lat-long), added to the scene's lights
  bool sky = false;  // --sky: a physical sky with its sun (Preetham), added to the scene's lights
  std::vector<std::string> sets;  // --set PATH=VALUE, applied last
};

struct SceneSource {
  std::string file, base_dir;
  std::string document_json;
  // The scene file and every existing file its document names (geometry, textures, environment
  // maps), resolved as the scene resolves paths: what no output may overwrite.
  std::vector<std::string> inputs;
};
// Throws UsageError for an input that is neither .json nor .nyg and for a malformed size,
// InputError for a scene file that is not a JSON object.
SceneSource scene_source(const SourceOptions& options);

// True when the scene document has a light: a `lights` entry, or an object whose materials (the
// scene's, or those its .nyg carries) hold an emission node. Geometry that cannot be opened counts
// as lit (the world build reports it). Relative paths resolve against `base_dir`.
bool scene_has_light(const nlohmann::json& doc, const std::string& base_dir);

// Lights a scene that has none, the way a studio does: a neutral grey environment and a key light
// (directional, 4° wide) from above the camera's left shoulder, named "default_environment" and
// "default_key" (so the EXR header's nytr/scene_json records them). The camera must be in the
// document.
void add_default_lighting(nlohmann::json& doc);

}  // namespace nytr::scene
