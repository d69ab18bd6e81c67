// scene/source.h — the scene document a tool's command line describes: the scene file (or, for a
// .nyg, the quick form's document) with the command-line settings applied, --set last. nytr-render
// and nytr-effect build it the same way from the same options.
#pragma once

#include <cstdint>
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
  std::vector<std::string> sets;  // --set PATH=VALUE, applied last
};

struct SceneSource {
  std::string file, base_dir;
  std::string document_json;
};
// Throws UsageError for an input that is neither .json nor .nyg and for a malformed size,
// InputError for a scene file that is not a JSON object.
SceneSource scene_source(const SourceOptions& options);

}  // namespace nytr::scene
