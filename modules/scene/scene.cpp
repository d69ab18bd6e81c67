#include "scene/scene.h"

#include <cmath>
#include <glm/gtc/matrix_transform.hpp>
#include <optional>
#include <regex>

#include "core/error.h"
#include "core/file.h"
#include "core/json.h"
#include "core/log.h"
#include "scene/params.h"

namespace nytr::scene {

using json = nlohmann::json;

json parse_json_text(const std::string& text, const std::string& file) { return parse_json(text, file); }

namespace {

Mat4 parse_transform(const Params& obj, const std::string& key) {
  const json* t = obj.get_json(key);
  if (!t) return Mat4(1.f);
  const std::string where = obj.path_of(key);
  auto fail = [&](const std::string& w, const std::string& m) { throw InputError(obj.file(), w, m); };
  auto vec3 = [&](const json& v, const std::string& w) {
    if (!v.is_array() || v.size() != 3) fail(w, "expected [x, y, z]");
    for (const json& c : v)
      if (!c.is_number() || !std::isfinite(float(c.get<double>())))
        fail(w, "expected finite numbers (within the float range)");
    return Vec3(v[0].get<float>(), v[1].get<float>(), v[2].get<float>());
  };
  if (t->is_array() && t->size() == 16 && (*t)[0].is_number()) {
    Mat4 m;
    for (int r = 0; r < 4; ++r)
      for (int c = 0; c < 4; ++c) {
        const json& v = (*t)[size_t(r * 4 + c)];
        if (!v.is_number() || !std::isfinite(float(v.get<double>())))
          fail(where, "expected 16 finite numbers (row-major)");
        m[c][r] = v.get<float>();
      }
    if (m[0][3] != 0.f || m[1][3] != 0.f || m[2][3] != 0.f || m[3][3] != 1.f)
      fail(where, "the last row of a transform must be [0, 0, 0, 1]");
    if (!(std::abs(glm::determinant(glm::mat3(m))) > 1e-12f)) fail(where, "the transform is singular");
    return m;
  }
  if (!t->is_array()) fail(where, "expected 16 numbers (row-major matrix) or a list of {translate|rotate|scale} steps");
  // Steps apply in order to the object's points:
  // [{"scale":2},{"rotate":{"axis":[0,1,0],"angle":90}},{"translate":[..]}]
  Mat4 m(1.f);
  for (size_t i = 0; i < t->size(); ++i) {
    const json& step = (*t)[i];
    const std::string w = where + "/" + std::to_string(i);
    if (!step.is_object() || step.size() != 1)
      fail(w,
           "expected one of {\"translate\": [x,y,z]}, {\"rotate\": {\"axis\": [x,y,z], \"angle\": deg}}, {\"scale\": s "
           "or [x,y,z]}");
    const std::string op = step.begin().key();
    const json& v = step.begin().value();
    Mat4 s(1.f);
    if (op == "translate") {
      s = glm::translate(Mat4(1.f), vec3(v, w + "/translate"));
    } else if (op == "scale") {
      Vec3 k = v.is_number() ? Vec3(v.get<float>()) : vec3(v, w + "/scale");
      if (!(std::abs(k.x * k.y * k.z) > 0.f) || !is_finite(k)) fail(w + "/scale", "scale must be finite and non-zero");
      s = glm::scale(Mat4(1.f), k);
    } else if (op == "rotate") {
      if (!v.is_object() || !v.contains("axis") || !v.contains("angle") || !v["angle"].is_number())
        fail(w + "/rotate", "expected {\"axis\": [x, y, z], \"angle\": degrees}");
      Vec3 axis = vec3(v["axis"], w + "/rotate/axis");
      if (!(glm::length(axis) > 0.f)) fail(w + "/rotate/axis", "axis must be non-zero");
      s = glm::rotate(Mat4(1.f), glm::radians(v["angle"].get<float>()), glm::normalize(axis));
    } else {
      fail(w, "unknown transform step '" + op + "' (translate, rotate, scale)");
    }
    m = s * m;
  }
  return m;
}

bool leap_year(int y) { return (y % 4 == 0 && y % 100 != 0) || y % 400 == 0; }

// "YYYY-MM-DD" (years 1800-2100, the solar-position algorithm's range).
void parse_date(const Params& p, const std::string& key, SunPositionDesc& s) {
  const std::string v = p.get_string(key);
  static const std::regex re(R"(^(\d{4})-(\d{2})-(\d{2})$)");
  std::smatch m;
  if (!std::regex_match(v, m, re)) p.fail(key, "expected a date \"YYYY-MM-DD\", got \"" + v + "\"");
  const int y = std::stoi(m[1]), mo = std::stoi(m[2]), d = std::stoi(m[3]);
  static const int days[12] = {31, 28, 31, 30, 31, 30, 31, 31, 30, 31, 30, 31};
  if (mo < 1 || mo > 12 || d < 1 || d > days[mo - 1] + (mo == 2 && leap_year(y)))
    p.fail(key, "no such date: \"" + v + "\"");
  if (y < 1800 || y > 2100)
    p.fail(key, "years 1800 to 2100 only (the solar-position algorithm's range), got " + std::to_string(y));
  s.year = y;
  s.month = mo;
  s.day = d;
}

// "HH:MM", "HH:MM:SS" or "HH:MM:SS.sss", local clock time.
void parse_time(const Params& p, const std::string& key, SunPositionDesc& s) {
  const std::string v = p.get_string(key);
  static const std::regex re(R"(^(\d{2}):(\d{2})(:(\d{2}(\.\d+)?))?$)");
  std::smatch m;
  if (!std::regex_match(v, m, re)) p.fail(key, "expected a time \"HH:MM\" or \"HH:MM:SS\", got \"" + v + "\"");
  const int h = std::stoi(m[1]), mi = std::stoi(m[2]);
  const double sec = m[4].matched ? std::stod(m[4]) : 0.0;
  if (h > 23 || mi > 59 || !(sec < 60)) p.fail(key, "no such time of day: \"" + v + "\"");
  s.hour = h;
  s.minute = mi;
  s.second = sec;
}

void parse_sky(const Params& l, LightDesc& d) {
  d.turbidity = l.get_float("turbidity", 3.f, 1.7f, 10.f);
  d.scale = l.get_float("scale", 1.f, 0.f);
  d.sun_scale = l.get_float("sun_scale", 1.f, 0.f);
  d.resolution = l.get_int("resolution", 512, 16, 16384);
  if (d.resolution % 2) l.fail("resolution", "the lat-long width must be even (the height is half of it)");
  d.ground_albedo = l.get_color("ground_albedo", Color(0.f));
  if (max_component(d.ground_albedo) > 1.f) l.fail("ground_albedo", "an albedo is at most 1");
  d.up = l.get_vec3("up", Vec3(0, 1, 0));
  if (!(glm::length(d.up) > 0.f)) l.fail("up", "up is zero");
  d.up = glm::normalize(d.up);
  if (l.has("north")) {
    d.north = l.get_vec3("north");
  } else if (glm::length(d.up - Vec3(0, 1, 0)) < 1e-6f) {
    d.north = Vec3(0, 0, -1);
  } else if (glm::length(d.up - Vec3(0, 0, 1)) < 1e-6f) {
    d.north = Vec3(0, 1, 0);
  } else {
    l.fail("north", "give \"north\" for an up other than [0, 1, 0] or [0, 0, 1]");
  }
  if (!(glm::length(glm::cross(d.up, d.north)) > 1e-6f * glm::length(d.north)))
    l.fail("north", "north is zero or parallel to up");
  if (!l.has("sun"))
    l.fail("sun",
           "missing sun position: {\"azimuth\", \"elevation\"} or {\"latitude\", \"longitude\", \"date\", \"time\", "
           "\"utc_offset\"}");
  Params sun = l.child("sun");
  SunPositionDesc& s = d.sun;
  if (sun.has("azimuth") || sun.has("elevation")) {
    s.azimuth = sun.get_float("azimuth", std::nullopt, -360.f, 360.f);
    s.elevation = sun.get_float("elevation", std::nullopt, -90.f, 90.f);
    for (const char* k : {"latitude", "longitude", "date", "time", "utc_offset"})
      if (sun.has(k)) sun.fail(k, "give either azimuth and elevation or latitude, longitude, date and time, not both");
  } else {
    s.from_time = true;
    s.latitude = sun.get_float("latitude", std::nullopt, -90.f, 90.f);
    s.longitude = sun.get_float("longitude", std::nullopt, -180.f, 180.f);
    parse_date(sun, "date", s);
    parse_time(sun, "time", s);
    s.utc_offset = sun.get_float("utc_offset", 0.f, -18.f, 18.f);
  }
  sun.report_unused();
}

}  // namespace

IntegratorDesc parse_integrator(const Params& g) {
  IntegratorDesc d;
  d.type = g.get_string("type", "pt");
  d.max_depth = g.get_int("max_depth", 1024, 1, 1 << 16);
  d.rr_depth = g.get_int("rr_depth", 2, 0, 1 << 16);
  d.clamp = g.get_float("clamp", 0.f, 0.f);
  if (g.has("filter")) {
    // "filter": "gaussian" or {"type": "gaussian", "radius": 1.5}.
    const json& f = g.raw().at("filter");
    std::optional<Params> fp;
    if (f.is_string()) {
      d.filter.type = g.get_string("filter");
    } else {
      if (!f.is_object()) g.fail("filter", "expected a filter name or an object {\"type\", \"radius\"}");
      fp.emplace(g.child("filter"));
      d.filter.type = fp->get_string("type", "box");
    }
    static const std::pair<const char*, float> kDefaults[] = {
        {"box", 0.5f}, {"triangle", 1.f}, {"gaussian", 1.5f}, {"mitchell", 2.f}, {"blackman_harris", 2.f}};
    float def = -1.f;
    for (const auto& [name, radius] : kDefaults)
      if (d.filter.type == name) def = radius;
    if (def < 0.f) {
      std::string key = fp ? "filter/type" : "filter";
      g.fail(key, "unknown filter '" + d.filter.type +
                      "'; valid filters: box, triangle, gaussian, mitchell, blackman_harris");
    }
    d.filter.radius = fp ? fp->get_float("radius", def, 0.05f, 16.f) : def;
    if (fp) fp->report_unused();
  }
  return d;
}

Params integrator_params(const SceneDesc& desc) {
  static const json kEmpty = json::object();
  auto it = desc.document.find("integrator");
  if (it == desc.document.end()) return Params(kEmpty, desc.file, "/integrator");
  return Params(*it, desc.file, "/integrator");
}

SceneDesc parse_scene(json document, const std::string& file, const std::string& base_dir) {
  SceneDesc s;
  s.file = file;
  s.base_dir = base_dir;
  s.document = std::move(document);
  std::string dumped = s.document.dump();
  s.source_hash = hash_hex(hash_bytes(dumped.data(), dumped.size()));
  Params root(s.document, file, "");

  if (root.has("camera")) {
    Params c = root.child("camera");
    s.camera.type = c.get_string("type", "perspective");
    if (s.camera.type != "perspective" && s.camera.type != "orthographic")
      c.fail("type", "unknown camera type '" + s.camera.type + "' (valid: perspective, orthographic)");
    if (s.camera.type == "orthographic") s.camera.ortho_height = c.get_float("height", std::nullopt, 1e-30f);
    s.camera.position = c.get_vec3("position");
    s.camera.look_at = c.get_vec3("look_at");
    s.camera.up = c.get_vec3("up", Vec3(0, 1, 0));
    if (s.camera.type == "perspective") s.camera.fov = c.get_float("fov", 40.f, 1e-3f, 179.f);
    // Beyond this, the viewing direction's length and cross products overflow float.
    constexpr float kMaxCoordinate = 1e18f;
    for (const auto& [key, v] : {std::pair{"position", s.camera.position}, std::pair{"look_at", s.camera.look_at}})
      if (!(std::fabs(v.x) <= kMaxCoordinate && std::fabs(v.y) <= kMaxCoordinate && std::fabs(v.z) <= kMaxCoordinate))
        c.fail(key, "coordinates beyond ±1e18 scene units: too far for float arithmetic");
    Vec3 fwd = s.camera.look_at - s.camera.position;
    if (!(glm::length(fwd) > 0.f)) c.fail("look_at", "look_at equals position");
    if (!(glm::length(glm::cross(fwd, s.camera.up)) > 1e-6f * glm::length(fwd) * glm::length(s.camera.up)))
      c.fail("up", "up is parallel to the viewing direction (or zero)");
    c.report_unused();
  } else {
    root.fail("camera", "missing camera");
  }
  if (root.has("film")) {
    Params f = root.child("film");
    s.film.width = f.get_int("width", 640, 1, 65536);
    s.film.height = f.get_int("height", 480, 1, 65536);
    s.film.spp = f.get_int("spp", 64, 1, 1 << 24);
    s.film.effect_channels = f.get_bool("effect_channels", false);
    f.report_unused();
  }
  // The integrator's own keys are read, and unread ones warned about, when it is configured
  // (integrators::configure); here only the shared ones.
  if (root.has("integrator")) s.integrator = parse_integrator(root.child("integrator"));
  s.seed = uint32_t(root.get_int("seed", 0, 0, INT32_MAX));

  int index = 0;
  for (const Params& l : root.children("lights")) {
    LightDesc d;
    d.json_path = l.path();
    d.type = l.get_string("type");
    d.name = l.get_string("name", d.type + std::to_string(index++));
    if (d.type == "point") {
      d.position = l.get_vec3("position");
      d.intensity = l.get_color("intensity") * l.get_float("power_scale", 1.f, 0.f);
    } else if (d.type == "spot") {
      d.position = l.get_vec3("position");
      Vec3 target = l.has("look_at") ? l.get_vec3("look_at") : d.position + l.get_vec3("direction");
      d.direction = target - d.position;
      if (!(glm::length(d.direction) > 0.f)) l.fail("direction", "spot direction is zero");
      d.direction = glm::normalize(d.direction);
      d.intensity = l.get_color("intensity");
      d.cone_angle = l.get_float("cone_angle", 30.f, 0.01f, 90.f);
      d.cone_falloff = l.get_float("cone_falloff", 5.f, 0.f, d.cone_angle);
    } else if (d.type == "directional") {
      d.direction = l.get_vec3("direction");
      if (!(glm::length(d.direction) > 0.f)) l.fail("direction", "direction is zero");
      d.direction = glm::normalize(d.direction);
      d.irradiance = l.get_color("irradiance");
      d.angular_diameter = l.get_float("angular_diameter", 0.f, 0.f, 90.f);
    } else if (d.type == "environment") {
      if (l.has("file")) {
        d.file = resolve_path(base_dir, l.get_string("file"));
        d.scale = l.get_float("scale", 1.f, 0.f);
        d.rotation = l.get_float("rotation", 0.f);
      } else {
        d.radiance = l.get_color("radiance");
      }
    } else if (d.type == "sky") {
      parse_sky(l, d);
    } else {
      l.fail("type", "unknown light type '" + d.type + "' (valid: point, spot, directional, environment, sky)");
    }
    l.report_unused();
    for (const LightDesc& other : s.lights)
      if (other.name == d.name)
        l.fail("name", "light name '" + d.name + "' is also the name of " + other.json_path +
                           " (light groups and channels name lights: names must be unique)");
    s.lights.push_back(std::move(d));
  }

  index = 0;
  for (const Params& o : root.children("objects")) {
    ObjectDesc d;
    d.json_path = o.path();
    d.geometry = resolve_path(base_dir, o.get_string("geometry"));
    d.name = o.get_string("name", "");
    ++index;
    d.transform = parse_transform(o, "transform");
    if (o.has("material")) d.material = o.get_string("material");
    d.smooth_normals = o.get_bool("smooth_normals", true);
    if (const json* mm = o.get_json("materials")) {
      if (!mm->is_object()) o.fail("materials", "expected an object: geometry material name -> scene material name");
      for (auto it = mm->begin(); it != mm->end(); ++it) {
        if (!it.value().is_string()) o.fail("materials", "value for '" + it.key() + "' must be a material name");
        d.material_map[it.key()] = it.value().get<std::string>();
      }
    }
    o.report_unused();
    s.objects.push_back(std::move(d));
  }
  if (s.objects.empty()) root.fail("objects", "the scene has no objects");

  if (const json* mats = root.get_json("materials")) {
    if (!mats->is_object()) root.fail("materials", "expected an object of named materials");
    for (auto it = mats->begin(); it != mats->end(); ++it)
      s.materials[it.key()] = MaterialDesc{it.key(), "/materials/" + it.key(), it.value()};
  }
  for (const ObjectDesc& o : s.objects) {
    if (!o.material.empty() && !s.materials.count(o.material))
      throw InputError(file, o.json_path + "/material", "unknown material '" + o.material + "'");
    for (const auto& [from, to] : o.material_map)
      if (!s.materials.count(to))
        throw InputError(file, o.json_path + "/materials/" + from, "unknown material '" + to + "'");
  }

  if (const json* groups = root.get_json("light_groups")) {
    if (!groups->is_object()) root.fail("light_groups", "expected an object: group name -> [light or object names]");
    // The film holds at most kMaxLightGroups groups, the "default" group of unlisted lights included.
    if (groups->size() > kMaxLightGroups - 1)
      root.fail("light_groups", std::to_string(groups->size()) + " light groups; at most " +
                                    std::to_string(kMaxLightGroups - 1) + " (the film holds " +
                                    std::to_string(kMaxLightGroups) + " with the default group)");
    std::map<std::string, std::string> group_of_member;  // every light belongs to exactly one group
    for (auto it = groups->begin(); it != groups->end(); ++it) {
      std::vector<std::string> members;
      const std::string w = "/light_groups/" + it.key();
      if (it.key().empty() || it.key().find('.') != std::string::npos)
        throw InputError(file, w, "light-group name '" + it.key() + "' must be non-empty and contain no '.'");
      if (!it.value().is_array()) throw InputError(file, w, "expected an array of light or object names");
      for (size_t i = 0; i < it.value().size(); ++i) {
        const json& m = it.value()[i];
        if (!m.is_string()) throw InputError(file, w + "/" + std::to_string(i), "expected names (strings)");
        std::string name = m.get<std::string>();
        auto [prev, fresh] = group_of_member.emplace(name, it.key());
        if (!fresh)
          throw InputError(file, w + "/" + std::to_string(i),
                           "'" + name + "' is already in light group '" + prev->second +
                               "'; every light belongs to exactly one group");
        members.push_back(std::move(name));
      }
      s.light_groups.emplace_back(it.key(), std::move(members));
    }
  }
  root.get_json("outputs");  // reserved for the effector's channel requests
  root.report_unused();
  return s;
}

SceneDesc load_scene(const std::string& path, const std::vector<std::string>& overrides) {
  json doc = read_json_file(path);
  if (!doc.is_object()) throw InputError(path, "/", "a scene file must be a JSON object");
  for (const std::string& o : overrides) apply_override(doc, o);
  return parse_scene(std::move(doc), path, parent_directory(path));
}

}  // namespace nytr::scene
