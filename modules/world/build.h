// world/build.h — the parts build_world (world.h) is made of, in the order it runs them: the
// material table, the objects (meshes and height grids, each placed as an instance), then the lights
// and their groups. Internal to modules/world.
#pragma once

#include <map>
#include <set>
#include <string>
#include <vector>

#include "core/progress.h"
#include "world/world.h"

namespace nytr::intersect {
class EmbreeScene;
}

namespace nytr::world::build {

// `name`, or `name#2`, `name#3`, ... : the first not yet in `taken` (which receives it).
std::string unique_name(std::string name, std::set<std::string>& taken);

// The world's materials and their names (build_materials.cpp). The scene's materials are compiled
// first, so their ids are the scene's order; a height grid's default and a geometry file's own
// materials are added as objects need them, each file's once however often it is instanced.
class MaterialTable {
 public:
  explicit MaterialTable(World& w);
  // The id of the scene material `name` (the scene parser checked that it exists).
  uint32_t scene(const std::string& name) const { return scene_.at(name); }
  // A new grey Lambert material for a height grid without a scene material.
  uint32_t terrain(const scene::ObjectDesc& o);
  // Material `index` of geometry file `file` (an index into World::geometry_files, read from `path`).
  uint32_t imported(size_t file, const std::string& path, size_t index);

 private:
  uint32_t add(pbs::CompiledMaterial m, const std::string& name);
  World& w_;
  std::map<std::string, uint32_t> scene_;
  std::set<std::string> taken_;
  std::vector<std::vector<int64_t>> imported_;  // per geometry file: its material -> id (-1: not yet)
};

// Loads every object of the scene (build_objects.cpp): opens its .nyg or .nyh, hands it to the
// intersector once, and places one instance per object with its names and materials. Reports
// progress from 0 to 0.8.
void add_objects(World& w, MaterialTable& materials, intersect::EmbreeScene& embree, const ProgressFn& progress);

// The scene's lights, the emissive triangles of the instances as area lights, and every light's
// group (build_lights.cpp); needs the instances and the world's bounds.
void add_lights(World& w);

}  // namespace nytr::world::build
