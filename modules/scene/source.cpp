#include "scene/source.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>

#include "core/error.h"
#include "core/file.h"
#include "core/json.h"
#include "core/log.h"
#include "core/tool.h"
#include "geometry/nyg.h"
#include "scene/params.h"
#include "scene/scene.h"

namespace nytr::scene {

using json = nlohmann::json;

namespace {

json vec(const Vec3& v) { return json::array({v.x, v.y, v.z}); }

// The image's aspect ratio as the command and the film defaults give it.
float quick_aspect(const SourceOptions& cmd) {
  int w = FilmDesc{}.width, h = FilmDesc{}.height;
  char extra = 0;
  if (cmd.size) std::sscanf(cmd.size->c_str(), "%dx%d%c", &w, &h, &extra);  // checked in scene_source
  return w > 0 && h > 0 ? float(w) / float(h) : 4.f / 3.f;
}

// The quick form: one .nyg with its own materials, camera from the flags or framing the bounds.
// The automatic camera looks at the model's front, from +Z towards -Z with +Y up (the glTF
// convention, and what --camera-pos 0,0,d shows): the bounding sphere fits the narrower of the two
// fields of view.
json quick_document(const SourceOptions& cmd) {
  json doc;
  doc["objects"] = json::array({json{{"geometry", std::filesystem::absolute(cmd.input).string()}}});
  json cam;
  if (!cmd.camera_pos || !cmd.camera_look) {
    auto g = geometry::GeometryFile::open(cmd.input);
    Bounds3 b = g.bounds();
    Vec3 c = b.center(), e = b.extent();
    float fov = cmd.fov.value_or(40.f);
    float tan_half = std::tan(glm::radians(std::clamp(fov, 1e-3f, 179.f)) * 0.5f) * std::min(1.f, quick_aspect(cmd));
    float radius = std::max(0.5f * glm::length(e), 1e-6f);
    float dist = radius / std::sin(std::atan(tan_half));
    cam["position"] = vec(cmd.camera_pos.value_or(c + Vec3(0.f, 0.f, dist)));
    cam["look_at"] = vec(cmd.camera_look.value_or(c));
  } else {
    cam["position"] = vec(*cmd.camera_pos);
    cam["look_at"] = vec(*cmd.camera_look);
  }
  doc["camera"] = cam;
  doc["film"] = json::object();
  return doc;
}

// Adds every string of `j` that names an existing regular file (relative to `base_dir`) to `out`.
void collect_file_references(const json& j, const std::string& base_dir, std::vector<std::string>& out) {
  std::vector<const json*> todo = {&j};
  size_t visited = 0;  // bounded: a 256 MiB document of short strings costs no more than a second
  while (!todo.empty() && out.size() < 65536 && ++visited < (size_t(1) << 20)) {
    const json* v = todo.back();
    todo.pop_back();
    if (v->is_structured()) {
      for (const json& c : *v) todo.push_back(&c);
    } else if (v->is_string()) {
      const std::string& s = v->get_ref<const std::string&>();
      std::error_code ec;
      if (!s.empty() && s.size() < 4096 && std::filesystem::is_regular_file(resolve_path(base_dir, s), ec))
        out.push_back(resolve_path(base_dir, s));
    }
  }
}

bool tree_emits(const json& tree) {
  if (!tree.is_object() || !tree.contains("nodes") || !tree["nodes"].is_object()) return false;
  for (const auto& [name, node] : tree["nodes"].items())
    if (node.is_object() && node.value("type", json()) == "emission") return true;
  return false;
}

std::optional<Vec3> vec3_of(const json& j) {
  if (!j.is_array() || j.size() != 3) return std::nullopt;
  for (const json& c : j)
    if (!c.is_number()) return std::nullopt;
  return Vec3(j[0].get<float>(), j[1].get<float>(), j[2].get<float>());
}

}  // namespace

bool scene_has_light(const json& doc, const std::string& base_dir) {
  if (!doc.is_object()) return true;
  if (doc.contains("lights") && !(doc["lights"].is_array() && doc["lights"].empty())) return true;
  if (!doc.contains("objects") || !doc["objects"].is_array()) return true;  // parse_scene reports it
  const json no_materials = json::object();
  const json& materials = doc.contains("materials") && doc["materials"].is_object() ? doc["materials"] : no_materials;
  auto scene_material_emits = [&](const json& name) {
    return name.is_string() && materials.contains(name.get<std::string>()) &&
           tree_emits(materials[name.get<std::string>()]);
  };
  for (const json& o : doc["objects"]) {
    if (!o.is_object() || !o.contains("geometry") || !o["geometry"].is_string()) return true;
    if (o.contains("material")) {
      if (scene_material_emits(o["material"])) return true;
      continue;
    }
    const std::string path = resolve_path(base_dir, o["geometry"].get<std::string>());
    if (file_extension(path) != "nyg") continue;  // heightmaps never emit
    try {
      auto g = geometry::GeometryFile::open(path);
      const json* map = o.contains("materials") && o["materials"].is_object() ? &o["materials"] : nullptr;
      for (const geometry::MaterialRecord& m : g.materials()) {
        if (map && map->contains(m.name)) {
          if (scene_material_emits((*map)[m.name])) return true;
        } else if (tree_emits(json::parse(m.tree_json, nullptr, false))) {
          return true;
        }
      }
    } catch (const Error&) {
      return true;  // the world build names the file and what is wrong with it
    }
  }
  return false;
}

void add_default_lighting(json& doc) {
  const json& cam = doc.at("camera");
  Vec3 pos = vec3_of(cam.value("position", json())).value_or(Vec3(0.f, 0.f, 1.f));
  Vec3 look = vec3_of(cam.value("look_at", json())).value_or(Vec3(0.f));
  Vec3 up = vec3_of(cam.value("up", json())).value_or(Vec3(0.f, 1.f, 0.f));
  Vec3 fwd = look - pos;
  if (!(glm::length(fwd) > 0.f)) fwd = Vec3(0.f, 0.f, -1.f);
  fwd = glm::normalize(fwd);
  Vec3 right = glm::cross(fwd, up);
  if (!(glm::length(right) > 1e-6f)) right = glm::cross(fwd, std::abs(fwd.y) < 0.9f ? Vec3(0, 1, 0) : Vec3(1, 0, 0));
  right = glm::normalize(right);
  Vec3 cam_up = glm::cross(right, fwd);
  // Towards the key: behind the camera, 45° above its view and 35° to its left (a three-quarter key).
  Vec3 to_key = glm::normalize(-fwd * std::cos(glm::radians(45.f)) * std::cos(glm::radians(35.f)) -
                               right * std::cos(glm::radians(45.f)) * std::sin(glm::radians(35.f)) +
                               cam_up * std::sin(glm::radians(45.f)));
  // A white Lambert surface facing the key reads about 0.8 (0.6 from the key, 0.25 from the sky).
  json lights = json::array();
  lights.push_back({{"name", "default_environment"}, {"type", "environment"}, {"radiance", 0.25}});
  lights.push_back({{"name", "default_key"},
                    {"type", "directional"},
                    {"direction", vec(-to_key)},
                    {"irradiance", 0.6f * kPi},
                    {"angular_diameter", 4}});
  doc["lights"] = lights;
}

SceneSource scene_source(const SourceOptions& cmd) {
  if (cmd.fov && !(*cmd.fov >= 1e-3f && *cmd.fov <= 179.f))
    throw UsageError("--fov must be within [0.001, 179] degrees, got " + std::to_string(*cmd.fov));
  SceneSource src;
  src.file = cmd.input;
  src.base_dir = parent_directory(cmd.input);
  std::string ext = file_extension(cmd.input);
  json doc;
  if (ext == "nyg") {
    doc = quick_document(cmd);
    // The quick form has no scene file: paths given with --set are the user's, relative to here.
    src.base_dir = std::filesystem::current_path().string();
  } else if (ext == "json") {
    doc = read_json_file(cmd.input);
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
    parse_size_option(*cmd.size, "--size", 65536, &w, &h);  // the film's limit
    sets.push_back("film.width=" + std::to_string(w));
    sets.push_back("film.height=" + std::to_string(h));
  }
  if (cmd.spp) sets.push_back("film.spp=" + std::to_string(*cmd.spp));
  if (cmd.seed) sets.push_back("seed=" + std::to_string(*cmd.seed));
  if (cmd.integrator) sets.push_back("integrator.type=" + json(*cmd.integrator).dump());
  for (const std::string& s : sets) apply_override(doc, s);
  // --env and --sky add to the scene's lights, before --set (which may edit them).
  auto add_light = [&](json light) {
    if (!doc.contains("lights") || !doc["lights"].is_array()) doc["lights"] = json::array();
    doc["lights"].push_back(std::move(light));
  };
  if (!cmd.env.empty()) {
    std::string ext_env = file_extension(cmd.env);
    if (ext_env != "exr" && ext_env != "hdr")
      throw UsageError("--env takes a lat-long environment image (.exr or .hdr), got '" + cmd.env + "'");
    add_light({{"name", "env"}, {"type", "environment"}, {"file", std::filesystem::absolute(cmd.env).string()}});
  }
  if (cmd.sky)
    add_light({{"name", "sky"},
               {"type", "sky"},
               {"scale", 0.02},
               {"ground_albedo", 0.2},
               {"sun", {{"azimuth", 215}, {"elevation", 40}}}});
  for (const std::string& s : cmd.sets) apply_override(doc, s);
  if (doc.is_object() && doc.contains("camera") && doc["camera"].is_object() && !scene_has_light(doc, src.base_dir)) {
    add_default_lighting(doc);
    log::info(
        "the scene has no light: lit by a neutral default (a grey environment and a key light from above "
        "the camera's left, 'default_environment' and 'default_key' in the EXR's nytr/scene_json); "
        "--env FILE.exr|.hdr or --sky light it otherwise");
  }
  src.document_json = doc.dump();
  src.inputs = {cmd.input};
  collect_file_references(doc, src.base_dir, src.inputs);
  return src;
}

}  // namespace nytr::scene
