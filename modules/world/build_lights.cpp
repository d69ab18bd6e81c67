// world/build_lights.cpp — the world's lights (build.h): the scene's lights (a sky is an environment
// and a sun), the emissive triangles of the instances as area lights, and the light groups.
#include <algorithm>
#include <cstdio>
#include <glm/gtc/matrix_transform.hpp>
#include <map>

#include "core/error.h"
#include "core/log.h"
#include "geometry/nyg.h"
#include "imageio/image.h"
#include "lights/sky.h"
#include "lights/solar_position.h"
#include "world/build.h"

namespace nytr::world::build {

namespace {

// Light groups: every light belongs to exactly one group, so the groups sum to the beauty. A light
// that no group names goes to "default", a group that exists only once some light needs it.
class LightGroups {
 public:
  explicit LightGroups(World& w) : d_(w.desc) {
    for (const auto& [group, members] : d_.light_groups) {
      w.light_group_names.push_back(group);
      for (const std::string& m : members) group_of_[m] = uint32_t(w.light_group_names.size() - 1);
    }
  }

  // The group of the light `name`, else of `alt` (the scene object or light it comes from), else
  // the default group (kDefault until assign_default).
  uint32_t operator()(const std::string& name, const std::string& alt) {
    if (auto g = group_of_.find(name); g != group_of_.end()) return g->second;
    if (auto g = group_of_.find(alt); g != group_of_.end()) return g->second;
    used_default_ = true;
    return kDefault;
  }

  // A member that names nothing is a typo that would silently move its light to "default".
  void check_members(const World& w) const {
    for (const auto& [group, members] : d_.light_groups)
      for (size_t m = 0; m < members.size(); ++m) {
        const std::string& member = members[m];
        bool known = std::find(w.light_names.begin(), w.light_names.end(), member) != w.light_names.end() ||
                     std::find(w.object_names.begin(), w.object_names.end(), member) != w.object_names.end() ||
                     std::any_of(d_.objects.begin(), d_.objects.end(),
                                 [&](const scene::ObjectDesc& o) { return o.name == member; }) ||
                     std::any_of(d_.lights.begin(), d_.lights.end(),
                                 [&](const scene::LightDesc& l) { return l.name == member; });
        if (!known)
          throw InputError(d_.file, "/light_groups/" + group + "/" + std::to_string(m),
                           "'" + member + "' is no light and no object of the scene");
      }
  }

  // Adds the default group when a light needs it and moves the lights without a group into it
  // (they were added before it existed). Without light groups every light is in group 0.
  void assign_default(World& w) const {
    if (!d_.light_groups.empty() && used_default_) w.light_group_names.push_back("default");
    lights::LightSet patched;
    for (size_t i = 0; i < w.lights.size(); ++i) {
      lights::Light l = w.lights[i];
      if (l.group == kDefault) l.group = d_.light_groups.empty() ? 0 : uint32_t(w.light_group_names.size() - 1);
      patched.add(l);
    }
    w.lights = std::move(patched);
  }

 private:
  static constexpr uint32_t kDefault = UINT32_MAX;
  const scene::SceneDesc& d_;
  std::map<std::string, uint32_t> group_of_;
  bool used_default_ = false;
};

// A physical sky light (formats/scene/SPEC.md, "sky"): Preetham's sky tabulated into an
// environment map in the sky frame (up, north), and the sun as a directional light of 0.53°.
void add_sky(World& w, const scene::LightDesc& ld, LightGroups& groups) {
  const scene::SceneDesc& d = w.desc;
  if (w.lights.environment_index() >= 0)
    throw InputError(d.file, ld.json_path, "a scene has at most one environment light (a sky is one)");
  double azimuth = ld.sun.azimuth, elevation = ld.sun.elevation;
  if (ld.sun.from_time) {
    const scene::SunPositionDesc& s = ld.sun;
    lights::SunAngles a = lights::solar_position(
        s.latitude, s.longitude, lights::SolarTime{s.year, s.month, s.day, s.hour, s.minute, s.second, s.utc_offset});
    azimuth = a.azimuth_deg;
    elevation = a.elevation_deg;
    char line[160];
    std::snprintf(line, sizeof line, "%s: sun at azimuth %.3f°, elevation %.3f°", (d.file + ":" + ld.json_path).c_str(),
                  azimuth, elevation);
    log::debug(line);
  }
  if (elevation < 0.0) {
    char msg[160];
    std::snprintf(msg, sizeof msg,
                  "the sun is below the horizon (elevation %.2f°): the Preetham sky models daylight only", elevation);
    throw InputError(d.file, ld.json_path + "/sun", msg);
  }
  lights::SkySettings ss;
  ss.turbidity = ld.turbidity;
  ss.sun_azimuth_deg = azimuth;
  ss.sun_elevation_deg = elevation;
  ss.ground_albedo = ld.ground_albedo;
  ss.sun_scale = ld.sun_scale;
  ss.width = ld.resolution;
  lights::Sky sky = lights::make_sky(ss);
  const Mat4 frame = lights::sky_to_world(ld.up, ld.north);
  w.environment_maps.push_back(std::make_unique<lights::EnvironmentMap>(sky.map, Color(ld.scale), frame));
  lights::Light env;
  env.type = lights::LightType::image_environment;
  env.env = w.environment_maps.back().get();
  env.group = groups(ld.name, ld.name);
  w.light_names.push_back(ld.name);
  w.lights.add(env);
  if (ld.sun_scale > 0.f && !is_black(sky.sun_irradiance)) {
    lights::Light sun;
    sun.type = lights::LightType::directional;
    sun.axis = glm::normalize(Vec3(frame * Vec4(sky.sun_direction, 0.f)));
    sun.irradiance = sky.sun_irradiance * (ld.scale * ld.sun_scale);
    sun.cos_max = float(std::cos(glm::radians(0.5 * lights::kSunAngularDiameterDeg)));
    const std::string name = ld.name + "/sun";
    sun.group = groups(name, ld.name);
    w.light_names.push_back(name);
    w.lights.add(sun);
  }
}

// One light of the scene's `lights` list.
void add_scene_light(World& w, const scene::LightDesc& ld, LightGroups& groups, imageio::ImageCache& images) {
  const scene::SceneDesc& d = w.desc;
  if (ld.type == "sky") {
    add_sky(w, ld, groups);
    return;
  }
  lights::Light l;
  if (ld.type == "point") {
    l.type = lights::LightType::point;
    l.position = ld.position;
    l.intensity = ld.intensity;
  } else if (ld.type == "spot") {
    l.type = lights::LightType::spot;
    l.position = ld.position;
    l.axis = ld.direction;
    l.intensity = ld.intensity;
    l.cos_outer = std::cos(glm::radians(ld.cone_angle));
    l.cos_inner = std::cos(glm::radians(ld.cone_angle - ld.cone_falloff));
  } else if (ld.type == "directional") {
    l.type = lights::LightType::directional;
    l.axis = -ld.direction;
    l.irradiance = ld.irradiance;
    l.cos_max = ld.angular_diameter > 0.f ? std::cos(glm::radians(0.5f * ld.angular_diameter)) : 1.f;
  } else if (!ld.file.empty()) {
    l.type = lights::LightType::image_environment;
    auto img = images.load(ld.file, "linear", d.file, ld.json_path + "/file");
    w.environment_maps.push_back(std::make_unique<lights::EnvironmentMap>(
        img, Color(ld.scale), glm::rotate(Mat4(1.f), glm::radians(ld.rotation), Vec3(0, 1, 0)), ld.file));
    l.env = w.environment_maps.back().get();
  } else {
    l.type = lights::LightType::constant_environment;
    l.radiance = ld.radiance;
  }
  if (l.is_environment() && w.lights.environment_index() >= 0)
    throw InputError(d.file, ld.json_path, "a scene has at most one environment light");
  l.group = groups(ld.name, ld.name);
  w.light_names.push_back(ld.name);
  w.lights.add(l);
}

// The emissive triangles of instance `ii` (of scene object `ii`) as area lights, named after their
// objects; degenerate ones are left out (a ray never hits them).
void add_emissive_triangles(World& w, size_t ii, LightGroups& groups) {
  Instance& inst = w.instances[ii];
  if (!inst.geometry) return;  // heightfields never emit (build_objects.cpp refuses them)
  const geometry::GeometryFile& g = *inst.geometry;
  bool any = false;
  for (uint32_t m : inst.material_ids) any = any || w.materials[m].has_emission();
  if (!any) return;
  inst.triangle_light.assign(g.triangle_count(), -1);
  for (uint32_t t = 0; t < g.triangle_count(); ++t) {
    const pbs::CompiledMaterial& mat = w.materials[inst.material_ids[g.triangle_material()[t]]];
    if (!mat.has_emission()) continue;
    lights::Light l;
    l.type = lights::LightType::triangle;
    const uint32_t* idx = g.indices() + size_t(t) * 3;
    Vec3 v[3];
    Vec2 uv[3];
    for (int k = 0; k < 3; ++k) {
      const float* p = g.positions() + size_t(idx[k]) * 3;
      v[k] = Vec3(inst.to_world * Vec4(p[0], p[1], p[2], 1.f));
      uv[k] = g.uvs() ? Vec2(g.uvs()[2 * idx[k]], g.uvs()[2 * idx[k] + 1]) : Vec2(k == 1, k == 2);
    }
    l.v0 = v[0];
    l.v1 = v[1];
    l.v2 = v[2];
    l.uv0 = uv[0];
    l.uv1 = uv[1];
    l.uv2 = uv[2];
    l.material = &mat;
    l.two_sided = mat.emission_two_sided();
    l.object_id = inst.object_id_base + g.triangle_object()[t];
    if (!(glm::length(glm::cross(v[1] - v[0], v[2] - v[0])) > 0.f)) continue;  // degenerate: never hit
    const std::string& oname = w.object_names[l.object_id];
    l.group = groups(oname, w.desc.objects[ii].name);
    inst.triangle_light[t] = int32_t(w.lights.size());
    w.light_names.push_back(oname);
    w.lights.add(l);
  }
}

}  // namespace

void add_lights(World& w) {
  LightGroups groups(w);
  imageio::ImageCache images;
  for (const scene::LightDesc& ld : w.desc.lights) add_scene_light(w, ld, groups, images);
  for (size_t ii = 0; ii < w.instances.size(); ++ii) add_emissive_triangles(w, ii, groups);
  groups.check_members(w);
  groups.assign_default(w);
  w.lights.finalize(w.bounds);
  if (w.lights.size() == 0) log::warn(w.desc.file + ": the scene has no lights; the image will be black");
}

}  // namespace nytr::world::build
