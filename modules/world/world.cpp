#include "world/world.h"

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <glm/gtc/matrix_transform.hpp>
#include <map>
#include <set>

#include "core/error.h"
#include "core/file.h"
#include "core/log.h"
#include "geometry/nyg.h"
#include "heightmap/nyh.h"
#include "imageio/image.h"
#include "intersect/heightmap.h"
#include "lights/sky.h"
#include "lights/solar_position.h"
#include "pbs/graph.h"

namespace nytr::world {

Camera::Camera(const scene::CameraDesc& d, int w, int h) : position(d.position), width(w), height(h) {
  forward = glm::normalize(d.look_at - d.position);
  right = glm::normalize(glm::cross(forward, d.up));
  up = glm::cross(right, forward);
  tan_half_fov = std::tan(glm::radians(d.fov) * 0.5f);
  aspect = float(w) / float(h);
  orthographic = d.type == "orthographic";
  half_height = 0.5f * d.ortho_height;
}

intersect::Ray Camera::generate(Vec2 film) const {
  float nx = 2.f * film.x / float(width) - 1.f, ny = 1.f - 2.f * film.y / float(height);
  intersect::Ray r;
  if (orthographic) {
    r.o = position + right * (nx * half_height * aspect) + up * (ny * half_height);
    r.d = forward;
    return r;
  }
  float sx = nx * tan_half_fov * aspect;
  float sy = ny * tan_half_fov;
  r.o = position;
  r.d = glm::normalize(forward + sx * right + sy * up);
  return r;
}

World::~World() = default;

namespace {

// A hit on a height grid: the heightfield gives the local surface; the instance places it.
SurfaceInteraction heightfield_interaction(const World& w, const Instance& inst, const intersect::Hit& hit) {
  intersect::HeightfieldSurface hs = intersect::heightfield_surface(*inst.heightfield, hit);
  SurfaceInteraction si;
  si.P = Vec3(inst.to_world * Vec4(hs.P, 1.f));
  si.Ng = glm::normalize(inst.normal_to_world * hs.Ng);
  si.N = glm::normalize(inst.normal_to_world * hs.N);
  if (glm::dot(si.N, si.Ng) < 0.f) si.N = -si.N;
  si.uv = hs.uv;
  si.instance = hit.instance;
  si.object_id = inst.object_id_base;
  si.material_id = inst.material_ids[0];
  si.material = &w.materials[si.material_id];
  if (si.material->needs_differentials()) {
    // uv spans the grid: u east over (W-1) cells, v north over (H-1) (heights ignored: the footprint
    // only needs the tangent plane's scale).
    const intersect::HeightField& hf = *inst.heightfield;
    glm::mat3 m(inst.to_world);
    si.dpdu = m * Vec3(float(hf.width - 1) * hf.spacing_x, 0.f, 0.f);
    si.dpdv = m * Vec3(0.f, float(hf.height - 1) * hf.spacing_y, 0.f);
  }
  return si;
}

}  // namespace

SurfaceInteraction World::interaction(const intersect::Ray& ray, const intersect::Hit& hit) const {
  const Instance& inst = instances[hit.instance];
  if (inst.heightfield) return heightfield_interaction(*this, inst, hit);
  const geometry::GeometryFile& g = *inst.geometry;
  const uint32_t* idx = g.indices() + size_t(hit.primitive) * 3;
  const float* pos = g.positions();
  auto vertex = [&](uint32_t i) { return Vec3(pos[3 * i], pos[3 * i + 1], pos[3 * i + 2]); };
  Vec3 p0 = vertex(idx[0]), p1 = vertex(idx[1]), p2 = vertex(idx[2]);
  if (!inst.identity) {
    p0 = Vec3(inst.to_world * Vec4(p0, 1.f));
    p1 = Vec3(inst.to_world * Vec4(p1, 1.f));
    p2 = Vec3(inst.to_world * Vec4(p2, 1.f));
  }
  const float b1 = hit.u, b2 = hit.v, b0 = 1.f - b1 - b2;
  SurfaceInteraction si;
  // Barycentric interpolation is more precise than o + t d far from the origin.
  si.P = p0 * b0 + p1 * b1 + p2 * b2;
  Vec3 ng = glm::cross(p1 - p0, p2 - p0);
  float len = glm::length(ng);
  si.Ng = len > 0.f ? ng * (1.f / len) : -ray.d;  // one division, not three
  si.N = si.Ng;
  if (const float* n = g.normals()) {
    auto normal = [&](uint32_t i) { return Vec3(n[3 * i], n[3 * i + 1], n[3 * i + 2]); };
    Vec3 ns = normal(idx[0]) * b0 + normal(idx[1]) * b1 + normal(idx[2]) * b2;
    if (!inst.identity) ns = inst.normal_to_world * ns;
    float l = glm::length(ns);
    if (l > 0.f) {
      ns *= 1.f / l;
      si.N = glm::dot(ns, si.Ng) < 0.f ? -ns : ns;
    }
  }
  Vec2 uv0(0.f, 0.f), uv1(1.f, 0.f), uv2(0.f, 1.f);  // without uvs: the barycentrics
  if (const float* uv = g.uvs()) {
    auto tex = [&](uint32_t i) { return Vec2(uv[2 * i], uv[2 * i + 1]); };
    uv0 = tex(idx[0]);
    uv1 = tex(idx[1]);
    uv2 = tex(idx[2]);
  }
  si.uv = uv0 * b0 + uv1 * b1 + uv2 * b2;
  si.instance = hit.instance;
  si.object_id = inst.object_id_base + g.triangle_object()[hit.primitive];
  si.material_id = inst.material_ids[g.triangle_material()[hit.primitive]];
  si.material = &materials[si.material_id];
  if (si.material->needs_differentials()) {
    // dP/du and dP/dv of the triangle's affine uv parameterisation (pbrt-v4, Triangle::InteractionFromIntersection).
    Vec2 d02 = uv0 - uv2, d12 = uv1 - uv2;
    Vec3 p02 = p0 - p2, p12 = p1 - p2;
    float det = d02.x * d12.y - d02.y * d12.x;
    if (std::abs(det) > 1e-12f) {
      float inv = 1.f / det;
      si.dpdu = (d12.y * p02 - d02.y * p12) * inv;
      si.dpdv = (d02.x * p12 - d12.x * p02) * inv;
    }
    if (!is_finite(si.dpdu) || !is_finite(si.dpdv) || glm::length(glm::cross(si.dpdu, si.dpdv)) == 0.f) {
      Frame f(si.Ng);  // degenerate uvs: any tangent frame
      si.dpdu = f.s;
      si.dpdv = f.t;
    }
  }
  si.light = inst.triangle_light.empty() ? -1 : inst.triangle_light[hit.primitive];
  return si;
}

pbs::ShadingPoint World::shading_point(const SurfaceInteraction& si, const intersect::Ray& ray, float footprint) const {
  pbs::ShadingPoint sp;
  sp.P = si.P;
  sp.N = si.N;
  sp.uv = si.uv;
  sp.object_id = si.object_id;
  sp.wo = -ray.d;
  const pbs::CompiledMaterial& m = *si.material;
  if (m.needs_object_space()) {
    const Instance& inst = instances[si.instance];
    sp.P_object = inst.identity ? si.P : Vec3(inst.to_object * Vec4(si.P, 1.f));
    sp.N_object = inst.identity ? si.N : glm::normalize(inst.normal_to_object * si.N);
  }
  if (m.needs_differentials()) {
    sp.dpdu = si.dpdu;
    sp.dpdv = si.dpdv;
    if (footprint > 0.f) {
      // Two offsets of the cone's width across the ray, carried along the ray onto the tangent plane,
      // then written in the (dP/du, dP/dv) basis by least squares: the footprint's uv axes
      // (the ray-differential construction of Igehy 1999 with a cone's width).
      Frame across(ray.d);
      float cos_n = glm::dot(ray.d, si.Ng);
      if (std::abs(cos_n) < 0.05f) cos_n = std::copysign(0.05f, cos_n);  // bound the grazing stretch
      auto on_plane = [&](const Vec3& e) { return e - ray.d * (glm::dot(e, si.Ng) / cos_n); };
      Vec3 dpdx = on_plane(across.s * footprint), dpdy = on_plane(across.t * footprint);
      float a = glm::dot(sp.dpdu, sp.dpdu), b = glm::dot(sp.dpdu, sp.dpdv), c = glm::dot(sp.dpdv, sp.dpdv);
      float det = a * c - b * b;
      if (det > 0.f) {
        auto solve = [&](const Vec3& d) {
          float pu = glm::dot(d, sp.dpdu), pv = glm::dot(d, sp.dpdv);
          return Vec2((c * pu - b * pv) / det, (a * pv - b * pu) / det);
        };
        sp.duv_dx = solve(dpdx);
        sp.duv_dy = solve(dpdy);
        if (!std::isfinite(sp.duv_dx.x + sp.duv_dx.y + sp.duv_dy.x + sp.duv_dy.y)) sp.duv_dx = sp.duv_dy = Vec2(0.f);
      }
    }
  }
  return sp;
}

intersect::Ray World::spawn(const Vec3& P, const Vec3& Ng, const Vec3& dir) const {
  float scale = ray_epsilon * (1.f + max_component(glm::abs(P)));
  intersect::Ray r;
  r.o = P + Ng * (glm::dot(dir, Ng) > 0.f ? scale : -scale);
  r.d = dir;
  return r;
}

intersect::Ray World::spawn_to(const Vec3& P, const Vec3& Ng, const Vec3& dir, float dist) const {
  intersect::Ray r = spawn(P, Ng, dir);
  float scale = ray_epsilon * (1.f + max_component(glm::abs(P)));
  r.tmax = std::isinf(dist) ? kInfinity : std::max(0.f, dist * (1.f - 1e-4f) - 2.f * scale);
  return r;
}

namespace {

std::string unique_name(std::string name, std::set<std::string>& taken) {
  if (taken.insert(name).second) return name;
  for (int i = 2;; ++i) {
    std::string n = name + "#" + std::to_string(i);
    if (taken.insert(n).second) return n;
  }
}

// A physical sky light (formats/scene/SPEC.md, "sky"): Preetham's sky tabulated into an
// environment map in the sky frame (up, north), and the sun as a directional light of 0.53°.
template <class GroupFor>
void add_sky(World& w, const scene::LightDesc& ld, GroupFor& group_for) {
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
  env.group = group_for(ld.name, ld.name);
  w.light_names.push_back(ld.name);
  w.lights.add(env);
  if (ld.sun_scale > 0.f && !is_black(sky.sun_irradiance)) {
    lights::Light sun;
    sun.type = lights::LightType::directional;
    sun.axis = glm::normalize(Vec3(frame * Vec4(sky.sun_direction, 0.f)));
    sun.irradiance = sky.sun_irradiance * (ld.scale * ld.sun_scale);
    sun.cos_max = float(std::cos(glm::radians(0.5 * lights::kSunAngularDiameterDeg)));
    const std::string name = ld.name + "/sun";
    sun.group = group_for(name, ld.name);
    w.light_names.push_back(name);
    w.lights.add(sun);
  }
}

}  // namespace

std::unique_ptr<World> build_world(scene::SceneDesc desc, const ProgressFn& progress) {
  auto world = std::make_unique<World>();
  World& w = *world;
  w.desc = std::move(desc);
  const scene::SceneDesc& d = w.desc;
  w.camera = Camera(d.camera, d.film.width, d.film.height);
  auto embree = std::make_unique<intersect::EmbreeScene>();
  imageio::ImageCache images;

  // Scene materials first, so their ids are stable.
  std::map<std::string, uint32_t> scene_material;
  std::set<std::string> material_names_taken, object_names_taken;
  for (const auto& [name, m] : d.materials) {
    w.materials.push_back(pbs::compile_material(m.tree, name, d.file, m.json_path, d.base_dir));
    scene_material[name] = uint32_t(w.materials.size() - 1);
    w.material_names.push_back(unique_name(name, material_names_taken));
  }

  // Geometry files, each loaded and handed to the intersector once however often it is instanced.
  struct Loaded {
    size_t file;
    uint32_t mesh;
    std::vector<int64_t> imported;  // the file's material index -> World::materials index (lazily)
  };
  std::map<std::string, Loaded> loaded;
  for (size_t oi = 0; oi < d.objects.size(); ++oi) {
    const scene::ObjectDesc& o = d.objects[oi];
    if (progress) progress(0.8 * double(oi) / double(d.objects.size()), "loading geometry");
    if (file_extension(o.geometry) == "nyh") {
      // A height grid: one object with one material (the scene's, or a grey default).
      std::error_code ec;
      if (!std::filesystem::is_regular_file(o.geometry, ec))
        throw InputError(d.file, o.json_path + "/geometry",
                         "cannot open heightmap file '" + o.geometry + "': No such file or directory");
      w.heightmap_files.push_back(
          std::make_unique<heightmap::HeightmapFile>(heightmap::HeightmapFile::open(o.geometry)));
      w.heightfields.push_back(std::make_unique<intersect::HeightField>(
          intersect::HeightField::from_file(*w.heightmap_files.back(), o.smooth_normals)));
      Instance inst;
      inst.heightfield = w.heightfields.back().get();
      inst.to_world = o.transform;
      inst.identity = o.transform == Mat4(1.f);
      inst.normal_to_world = glm::transpose(glm::inverse(glm::mat3(o.transform)));
      inst.to_object = glm::inverse(o.transform);
      inst.normal_to_object = glm::transpose(glm::mat3(o.transform));
      inst.object_id_base = uint32_t(w.object_names.size());
      w.object_names.push_back(
          unique_name(o.name.empty() ? std::filesystem::path(o.geometry).stem().string() : o.name, object_names_taken));
      if (!o.material_map.empty())
        throw InputError(d.file, o.json_path + "/materials",
                         "a heightmap has no materials of its own to map; use \"material\"");
      if (!o.material.empty()) {
        inst.material_ids.push_back(scene_material.at(o.material));
      } else {
        nlohmann::json tree =
            nlohmann::json::parse(R"({"nodes": {"ground": {"type": "lambert", "color": 0.5}}, "output": "ground"})");
        w.materials.push_back(pbs::compile_material(tree, "terrain", d.file, o.json_path, d.base_dir));
        inst.material_ids.push_back(uint32_t(w.materials.size() - 1));
        w.material_names.push_back(unique_name("terrain", material_names_taken));
      }
      if (w.materials[inst.material_ids[0]].has_emission())
        throw InputError(d.file, o.json_path + "/material",
                         "emissive heightmaps are not supported (use a mesh as the light)");
      uint32_t mesh = intersect::HeightfieldGeometry::add_to(*embree, *inst.heightfield);
      embree->add_instance(mesh, o.transform);
      w.instances.push_back(std::move(inst));
      continue;
    }
    auto it = loaded.find(o.geometry);
    if (it == loaded.end()) {
      if (file_extension(o.geometry) != "nyg")
        throw InputError(
            d.file, o.json_path + "/geometry",
            "'" + o.geometry + "' is neither a .nyg geometry file (nytr-mesh) nor a .nyh heightmap (nytr-heightmap)");
      std::error_code ec;
      if (!std::filesystem::is_regular_file(o.geometry, ec))
        throw InputError(
            d.file, o.json_path + "/geometry",
            "cannot open geometry file '" + o.geometry +
                "': " + (std::filesystem::exists(o.geometry, ec) ? "not a regular file" : "No such file or directory"));
      auto g = std::make_unique<geometry::GeometryFile>(geometry::GeometryFile::open(o.geometry));
      Loaded l;
      l.mesh = embree->add_mesh(g->positions(), g->vertex_count(), g->indices(), g->triangle_count());
      l.imported.assign(g->materials().size(), -1);
      l.file = w.geometry_files.size();
      w.geometry_files.push_back(std::move(g));
      it = loaded.emplace(o.geometry, std::move(l)).first;
    }
    Loaded& l = it->second;
    const geometry::GeometryFile& g = *w.geometry_files[l.file];
    Instance inst;
    inst.geometry = &g;
    inst.to_world = o.transform;
    inst.identity = o.transform == Mat4(1.f);
    inst.normal_to_world = glm::transpose(glm::inverse(glm::mat3(o.transform)));
    inst.to_object = glm::inverse(o.transform);
    inst.normal_to_object = glm::transpose(glm::mat3(o.transform));
    inst.object_id_base = uint32_t(w.object_names.size());
    for (const std::string& gname : g.object_names()) {
      std::string name = o.name.empty() ? gname : (g.object_names().size() == 1 ? o.name : o.name + "/" + gname);
      w.object_names.push_back(unique_name(name, object_names_taken));
    }
    for (const auto& [from, to] : o.material_map) {
      bool found = false;
      for (const auto& m : g.materials()) found = found || m.name == from;
      if (!found)
        throw InputError(d.file, o.json_path + "/materials/" + from,
                         "'" + o.geometry + "' has no material '" + from + "'");
    }
    for (size_t mi = 0; mi < g.materials().size(); ++mi) {
      const auto& rec = g.materials()[mi];
      if (!o.material.empty()) {
        inst.material_ids.push_back(scene_material.at(o.material));
      } else if (auto mm = o.material_map.find(rec.name); mm != o.material_map.end()) {
        inst.material_ids.push_back(scene_material.at(mm->second));
      } else {
        if (l.imported[mi] < 0) {
          nlohmann::json tree = nlohmann::json::parse(rec.tree_json);
          w.materials.push_back(pbs::compile_material(tree, rec.name, o.geometry, "/materials/" + rec.name,
                                                      parent_directory(o.geometry)));
          l.imported[mi] = int64_t(w.materials.size() - 1);
          w.material_names.push_back(unique_name(rec.name, material_names_taken));
        }
        inst.material_ids.push_back(uint32_t(l.imported[mi]));
      }
    }
    embree->add_instance(l.mesh, o.transform);
    w.instances.push_back(std::move(inst));
  }
  if (progress) progress(0.8, "building acceleration structure");
  embree->commit();
  w.bounds = embree->bounds();
  w.intersector = std::move(embree);

  // Light groups: every light belongs to exactly one group, so the groups sum to the beauty.
  std::map<std::string, uint32_t> group_of;
  for (const auto& [group, members] : d.light_groups) {
    w.light_group_names.push_back(group);
    for (const std::string& m : members) group_of[m] = uint32_t(w.light_group_names.size() - 1);
  }
  bool used_default = false;
  auto group_for = [&](const std::string& name, const std::string& alt) -> uint32_t {
    if (auto g = group_of.find(name); g != group_of.end()) return g->second;
    if (auto g = group_of.find(alt); g != group_of.end()) return g->second;
    used_default = true;
    return UINT32_MAX;  // patched below
  };

  for (const scene::LightDesc& ld : d.lights) {
    lights::Light l;
    if (ld.type == "sky") {
      add_sky(w, ld, group_for);
      continue;
    }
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
    l.group = group_for(ld.name, ld.name);
    w.light_names.push_back(ld.name);
    w.lights.add(l);
  }
  // Emissive triangles become area lights.
  for (size_t ii = 0; ii < w.instances.size(); ++ii) {
    Instance& inst = w.instances[ii];
    if (!inst.geometry) continue;  // heightfields never emit (checked above)
    const geometry::GeometryFile& g = *inst.geometry;
    bool any = false;
    for (uint32_t m : inst.material_ids) any = any || w.materials[m].has_emission();
    if (!any) continue;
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
      l.group = group_for(oname, d.objects[ii].name);
      inst.triangle_light[t] = int32_t(w.lights.size());
      w.light_names.push_back(oname);
      w.lights.add(l);
    }
  }
  // A member that names nothing is a typo that would silently move its light to "default".
  for (const auto& [group, members] : d.light_groups)
    for (size_t m = 0; m < members.size(); ++m) {
      bool known = std::find(w.light_names.begin(), w.light_names.end(), members[m]) != w.light_names.end() ||
                   std::find(w.object_names.begin(), w.object_names.end(), members[m]) != w.object_names.end() ||
                   std::any_of(d.objects.begin(), d.objects.end(),
                               [&](const scene::ObjectDesc& o) { return o.name == members[m]; }) ||
                   std::any_of(d.lights.begin(), d.lights.end(),
                               [&](const scene::LightDesc& l) { return l.name == members[m]; });
      if (!known)
        throw InputError(d.file, "/light_groups/" + group + "/" + std::to_string(m),
                         "'" + members[m] + "' is no light and no object of the scene");
    }
  if (!d.light_groups.empty() && used_default) w.light_group_names.push_back("default");
  // Patch lights without a group (they were added before the default group existed).
  {
    lights::LightSet patched;
    for (size_t i = 0; i < w.lights.size(); ++i) {
      lights::Light l = w.lights[i];
      if (l.group == UINT32_MAX) l.group = d.light_groups.empty() ? 0 : uint32_t(w.light_group_names.size() - 1);
      patched.add(l);
    }
    w.lights = std::move(patched);
  }
  w.lights.finalize(w.bounds);
  if (w.lights.size() == 0) log::warn(d.file + ": the scene has no lights; the image will be black");
  if (progress) progress(1.0, "scene ready");
  return world;
}

}  // namespace nytr::world
