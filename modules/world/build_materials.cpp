// world/build_materials.cpp — the world's material table (build.h).
#include <nlohmann/json.hpp>

#include "core/file.h"
#include "geometry/nyg.h"
#include "pbs/graph.h"
#include "world/build.h"

namespace nytr::world::build {

std::string unique_name(std::string name, std::set<std::string>& taken) {
  if (taken.insert(name).second) return name;
  for (int i = 2;; ++i) {
    std::string n = name + "#" + std::to_string(i);
    if (taken.insert(n).second) return n;
  }
}

MaterialTable::MaterialTable(World& w) : w_(w) {
  const scene::SceneDesc& d = w.desc;
  for (const auto& [name, m] : d.materials)
    scene_[name] = add(pbs::compile_material(m.tree, name, d.file, m.json_path, d.base_dir), name);
}

uint32_t MaterialTable::add(pbs::CompiledMaterial m, const std::string& name) {
  w_.materials.push_back(std::move(m));
  w_.material_names.push_back(unique_name(name, taken_));
  return uint32_t(w_.materials.size() - 1);
}

uint32_t MaterialTable::terrain(const scene::ObjectDesc& o) {
  const scene::SceneDesc& d = w_.desc;
  nlohmann::json tree =
      nlohmann::json::parse(R"({"nodes": {"ground": {"type": "lambert", "color": 0.5}}, "output": "ground"})");
  return add(pbs::compile_material(tree, "terrain", d.file, o.json_path, d.base_dir), "terrain");
}

uint32_t MaterialTable::imported(size_t file, const std::string& path, size_t index) {
  const geometry::GeometryFile& g = *w_.geometry_files[file];
  if (imported_.size() <= file) imported_.resize(file + 1);
  std::vector<int64_t>& ids = imported_[file];
  if (ids.empty()) ids.assign(g.materials().size(), -1);
  if (ids[index] < 0) {
    const auto& rec = g.materials()[index];
    nlohmann::json tree = nlohmann::json::parse(rec.tree_json);
    ids[index] =
        add(pbs::compile_material(tree, rec.name, path, "/materials/" + rec.name, parent_directory(path)), rec.name);
  }
  return uint32_t(ids[index]);
}

}  // namespace nytr::world::build
