// world/build_objects.cpp — the scene's objects as instances (build.h): meshes (.nyg) and height
// grids (.nyh), each file opened and handed to the intersector once however often it is placed.
#include <filesystem>
#include <map>

#include "core/error.h"
#include "core/file.h"
#include "geometry/nyg.h"
#include "heightmap/nyh.h"
#include "intersect/heightmap.h"
#include "world/build.h"

namespace nytr::world::build {

namespace {

// What every instance shares, mesh or height grid: its placement and its first object id.
Instance place(const scene::ObjectDesc& o, uint32_t object_id_base) {
  Instance inst;
  inst.to_world = o.transform;
  inst.identity = o.transform == Mat4(1.f);
  inst.normal_to_world = glm::transpose(glm::inverse(glm::mat3(o.transform)));
  inst.to_object = glm::inverse(o.transform);
  inst.normal_to_object = glm::transpose(glm::mat3(o.transform));
  inst.object_id_base = object_id_base;
  return inst;
}

class ObjectLoader {
 public:
  ObjectLoader(World& w, MaterialTable& materials, intersect::EmbreeScene& embree)
      : w_(w), d_(w.desc), materials_(materials), embree_(embree) {}

  void add(const scene::ObjectDesc& o) {
    if (file_extension(o.geometry) == "nyh")
      add_heightmap(o);
    else
      add_mesh(o);
  }

 private:
  struct LoadedMesh {
    size_t file;    // index into World::geometry_files
    uint32_t mesh;  // the intersector's geometry id
  };

  // A height grid: one object with one material (the scene's, or a grey default).
  void add_heightmap(const scene::ObjectDesc& o) {
    std::error_code ec;
    if (!std::filesystem::is_regular_file(o.geometry, ec))
      throw InputError(d_.file, o.json_path + "/geometry",
                       "cannot open heightmap file '" + o.geometry + "': No such file or directory");
    w_.heightmap_files.push_back(
        std::make_unique<heightmap::HeightmapFile>(heightmap::HeightmapFile::open(o.geometry)));
    w_.heightfields.push_back(std::make_unique<intersect::HeightField>(
        intersect::HeightField::from_file(*w_.heightmap_files.back(), o.smooth_normals)));
    Instance inst = place(o, uint32_t(w_.object_names.size()));
    inst.heightfield = w_.heightfields.back().get();
    w_.object_names.push_back(
        unique_name(o.name.empty() ? std::filesystem::path(o.geometry).stem().string() : o.name, object_names_));
    if (!o.material_map.empty())
      throw InputError(d_.file, o.json_path + "/materials",
                       "a heightmap has no materials of its own to map; use \"material\"");
    inst.material_ids.push_back(o.material.empty() ? materials_.terrain(o) : materials_.scene(o.material));
    if (w_.materials[inst.material_ids[0]].has_emission())
      throw InputError(d_.file, o.json_path + "/material",
                       "emissive heightmaps are not supported (use a mesh as the light)");
    uint32_t mesh = intersect::HeightfieldGeometry::add_to(embree_, *inst.heightfield);
    embree_.add_instance(mesh, o.transform);
    w_.instances.push_back(std::move(inst));
  }

  // The mesh of a .nyg file, loaded on its first use.
  const LoadedMesh& mesh_of(const scene::ObjectDesc& o) {
    auto it = loaded_.find(o.geometry);
    if (it != loaded_.end()) return it->second;
    if (file_extension(o.geometry) != "nyg")
      throw InputError(
          d_.file, o.json_path + "/geometry",
          "'" + o.geometry + "' is neither a .nyg geometry file (nytr-mesh) nor a .nyh heightmap (nytr-heightmap)");
    std::error_code ec;
    if (!std::filesystem::is_regular_file(o.geometry, ec))
      throw InputError(
          d_.file, o.json_path + "/geometry",
          "cannot open geometry file '" + o.geometry +
              "': " + (std::filesystem::exists(o.geometry, ec) ? "not a regular file" : "No such file or directory"));
    auto g = std::make_unique<geometry::GeometryFile>(geometry::GeometryFile::open(o.geometry));
    LoadedMesh l;
    l.mesh = embree_.add_mesh(g->positions(), g->vertex_count(), g->indices(), g->triangle_count());
    l.file = w_.geometry_files.size();
    w_.geometry_files.push_back(std::move(g));
    return loaded_.emplace(o.geometry, l).first->second;
  }

  // A triangle mesh: its objects named after the scene object (or the file's own names), its
  // materials the scene's when the object names one or maps them, the file's own otherwise.
  void add_mesh(const scene::ObjectDesc& o) {
    const LoadedMesh& l = mesh_of(o);
    const geometry::GeometryFile& g = *w_.geometry_files[l.file];
    Instance inst = place(o, uint32_t(w_.object_names.size()));
    inst.geometry = &g;
    for (const std::string& gname : g.object_names()) {
      std::string name = o.name.empty() ? gname : (g.object_names().size() == 1 ? o.name : o.name + "/" + gname);
      w_.object_names.push_back(unique_name(name, object_names_));
    }
    for (const auto& [from, to] : o.material_map) {
      bool found = false;
      for (const auto& m : g.materials()) found = found || m.name == from;
      if (!found)
        throw InputError(d_.file, o.json_path + "/materials/" + from,
                         "'" + o.geometry + "' has no material '" + from + "'");
    }
    for (size_t mi = 0; mi < g.materials().size(); ++mi) {
      if (!o.material.empty())
        inst.material_ids.push_back(materials_.scene(o.material));
      else if (auto mm = o.material_map.find(g.materials()[mi].name); mm != o.material_map.end())
        inst.material_ids.push_back(materials_.scene(mm->second));
      else
        inst.material_ids.push_back(materials_.imported(l.file, o.geometry, mi));
    }
    embree_.add_instance(l.mesh, o.transform);
    w_.instances.push_back(std::move(inst));
  }

  World& w_;
  const scene::SceneDesc& d_;
  MaterialTable& materials_;
  intersect::EmbreeScene& embree_;
  std::map<std::string, LoadedMesh> loaded_;  // by the object's geometry path
  std::set<std::string> object_names_;
};

}  // namespace

void add_objects(World& w, MaterialTable& materials, intersect::EmbreeScene& embree, const ProgressFn& progress) {
  ObjectLoader loader(w, materials, embree);
  const std::vector<scene::ObjectDesc>& objects = w.desc.objects;
  for (size_t i = 0; i < objects.size(); ++i) {
    if (progress) progress(0.8 * double(i) / double(objects.size()), "loading geometry");
    loader.add(objects[i]);
  }
}

}  // namespace nytr::world::build
