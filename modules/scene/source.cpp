#include "scene/source.h"

#include <cstdio>
#include <filesystem>

#include "core/error.h"
#include "core/file.h"
#include "geometry/nyg.h"
#include "scene/params.h"
#include "scene/scene.h"

namespace nytr::scene {

using json = nlohmann::json;

namespace {

json vec(const Vec3& v) { return json::array({v.x, v.y, v.z}); }

// The quick form: one .nyg with its own materials, camera from the flags or framing the bounds.
json quick_document(const SourceOptions& cmd) {
  json doc;
  doc["objects"] = json::array({json{{"geometry", std::filesystem::absolute(cmd.input).string()}}});
  json cam;
  if (!cmd.camera_pos || !cmd.camera_look) {
    auto g = geometry::GeometryFile::open(cmd.input);
    Bounds3 b = g.bounds();
    Vec3 c = b.center(), e = b.extent();
    float fov = cmd.fov.value_or(40.f);
    float radius = 0.5f * glm::length(e);
    float dist = radius / std::sin(glm::radians(fov) * 0.5f);
    cam["position"] = vec(cmd.camera_pos.value_or(c - Vec3(0.f, 0.f, dist + 0.5f * e.z)));
    cam["look_at"] = vec(cmd.camera_look.value_or(c));
  } else {
    cam["position"] = vec(*cmd.camera_pos);
    cam["look_at"] = vec(*cmd.camera_look);
  }
  doc["camera"] = cam;
  doc["film"] = json::object();
  return doc;
}

}  // namespace

SceneSource scene_source(const SourceOptions& cmd) {
  SceneSource src;
  src.file = cmd.input;
  src.base_dir = parent_directory(cmd.input);
  std::string ext = file_extension(cmd.input);
  json doc;
  if (ext == "nyg") {
    doc = quick_document(cmd);
  } else if (ext == "json") {
    doc = parse_json_text(read_file_text(cmd.input), cmd.input);
    if (!doc.is_object()) throw InputError(cmd.input, "/", "a scene file must be a JSON object");
  } else {
    throw UsageError("input '" + cmd.input + "' must be a scene (.json) or a geometry file (.nyg)");
  }
  std::vector<std::string> sets;
  if (cmd.camera_pos) sets.push_back("camera.position=" + vec(*cmd.camera_pos).dump());
  if (cmd.camera_look) sets.push_back("camera.look_at=" + vec(*cmd.camera_look).dump());
  if (cmd.camera_up) sets.push_back("camera.up=" + vec(*cmd.camera_up).dump());
  if (cmd.fov) sets.push_back("camera.fov=" + json(*cmd.fov).dump());
  if (cmd.size) {
    int w = 0, h = 0;
    char extra = 0;
    if (std::sscanf(cmd.size->c_str(), "%dx%d%c", &w, &h, &extra) != 2 || w <= 0 || h <= 0)
      throw UsageError("--size expects WxH with positive integers, got '" + *cmd.size + "'");
    sets.push_back("film.width=" + std::to_string(w));
    sets.push_back("film.height=" + std::to_string(h));
  }
  if (cmd.spp) sets.push_back("film.spp=" + std::to_string(*cmd.spp));
  if (cmd.seed) sets.push_back("seed=" + std::to_string(*cmd.seed));
  if (cmd.integrator) sets.push_back("integrator.type=" + json(*cmd.integrator).dump());
  for (const std::string& s : cmd.sets) sets.push_back(s);
  for (const std::string& s : sets) apply_override(doc, s);
  src.document_json = doc.dump();
  return src;
}

}  // namespace nytr::scene
