#include "mesh_lib.h"

#include <algorithm>
#include <bit>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <unordered_map>

#include "core/error.h"
#include "core/file.h"
#include "core/log.h"
#include "core/tool.h"
#include "import.h"

namespace fs = std::filesystem;

namespace nytr::mesh {

std::string file_stem(const std::string& path) {
  std::string s = fs::path(path).stem().string();
  // A file name is not checked like a name inside the file: one that is not printable stands aside.
  return s.empty() || !name_problem(s).empty() ? "object" : s;
}

namespace {

struct Key3 {
  uint32_t a, b, c;
  bool operator==(const Key3&) const = default;
};
struct Key3Hash {
  size_t operator()(const Key3& k) const {
    uint64_t h = k.a * 0x9e3779b97f4a7c15ull;
    h ^= (k.b + 0x7f4a7c15ull + (h << 6) + (h >> 2));
    h ^= (k.c * 0xc2b2ae3d27d4eb4full + (h << 6) + (h >> 2));
    return size_t(h);
  }
};
Key3 bits(const Vec3& p) {
  // + 0.f turns -0 into +0, so the two weld.
  return {std::bit_cast<uint32_t>(p.x + 0.f), std::bit_cast<uint32_t>(p.y + 0.f), std::bit_cast<uint32_t>(p.z + 0.f)};
}

// Normals for every triangle the file gave none, per object (objects are shaded apart).
void compute_missing_normals(Imported& in, double crease_angle_deg) {
  const size_t nt = in.corners.size() / 3;
  std::map<uint32_t, std::vector<uint32_t>> by_object;
  for (size_t t = 0; t < nt; ++t)
    for (int k = 0; k < 3; ++k)
      if (in.corners[3 * t + k].n < 0) {
        by_object[in.tri_object[t]].push_back(uint32_t(t));
        break;
      }
  for (const auto& [object, tris] : by_object) {
    // Weld by position so that uv seams and duplicated vertices do not cut the surface apart.
    std::unordered_map<Key3, uint32_t, Key3Hash> weld;
    std::vector<Vec3> points;
    std::vector<uint32_t> local;
    local.reserve(3 * tris.size());
    for (uint32_t t : tris)
      for (int k = 0; k < 3; ++k) {
        const Vec3& p = in.positions[in.corners[3 * t + k].p];
        auto [it, added] = weld.emplace(bits(p), uint32_t(points.size()));
        if (added) points.push_back(p);
        local.push_back(it->second);
      }
    CornerNormals cn = crease_normals(points, local, crease_angle_deg);
    const int32_t base = int32_t(in.normals.size());
    in.normals.insert(in.normals.end(), cn.normals.begin(), cn.normals.end());
    for (size_t i = 0; i < tris.size(); ++i)
      for (int k = 0; k < 3; ++k) in.corners[3 * tris[i] + k].n = base + int32_t(cn.corner[3 * i + k]);
  }
}

geometry::MeshData assemble(Imported& in) {
  geometry::MeshData m;
  const size_t nt = in.corners.size() / 3;
  // Objects merged by name; materials and objects kept only when used, in order of first use.
  std::map<std::string, uint32_t> object_ids;
  std::vector<int64_t> object_map(in.object_names.size(), -1), material_map(in.materials.size(), -1);
  std::set<std::string> material_names;
  std::map<std::pair<std::string, std::string>, uint32_t> material_ids;  // (name, tree) -> id
  bool has_uv = false;
  for (const auto& c : in.corners) has_uv |= c.uv >= 0;
  std::unordered_map<Key3, uint32_t, Key3Hash> vertex_ids;
  for (size_t t = 0; t < nt; ++t) {
    uint32_t o = in.tri_object[t], mat = in.tri_material[t];
    if (object_map[o] < 0) {
      auto [it, added] = object_ids.emplace(in.object_names[o], uint32_t(m.object_names.size()));
      if (added) m.object_names.push_back(in.object_names[o]);
      object_map[o] = it->second;
    }
    if (material_map[mat] < 0) {
      const geometry::MaterialRecord& r = in.materials[mat];
      auto [it, added] = material_ids.emplace(std::make_pair(r.name, r.tree_json), uint32_t(m.materials.size()));
      if (added) {
        // Two different materials of one name (glTF allows it) become "name", "name.2", ...
        std::string name = r.name;
        for (int n = 2; material_names.count(name); ++n) name = r.name + "." + std::to_string(n);
        material_names.insert(name);
        m.materials.push_back({name, r.tree_json});
      }
      material_map[mat] = it->second;
    }
    m.triangle_object.push_back(uint32_t(object_map[o]));
    m.triangle_material.push_back(uint32_t(material_map[mat]));
    for (int k = 0; k < 3; ++k) {
      const Imported::Corner& c = in.corners[3 * t + k];
      Key3 key{c.p, uint32_t(c.uv), uint32_t(c.n)};
      auto [it, added] = vertex_ids.emplace(key, uint32_t(m.positions.size() / 3));
      if (added) {
        const Vec3& p = in.positions[c.p];
        const Vec3& n = in.normals[size_t(c.n)];
        m.positions.insert(m.positions.end(), {p.x, p.y, p.z});
        m.normals.insert(m.normals.end(), {n.x, n.y, n.z});
        if (has_uv) {
          Vec2 uv = c.uv >= 0 ? in.uvs[size_t(c.uv)] : Vec2(0.f);
          m.uvs.insert(m.uvs.end(), {uv.x, uv.y});
        }
      }
      m.indices.push_back(it->second);
    }
  }
  return m;
}

// The shade trees name texture files by absolute path; in the .nyg a file in the output's folder or
// below it (every extracted texture, and a model's own textures when the .nyg is written beside the
// model) is named relative to that folder, which the renderer resolves against the .nyg's own
// folder: the folder can be moved or copied whole. Files elsewhere keep their absolute path.
void relative_texture_paths(std::vector<geometry::MaterialRecord>& materials, const std::string& output_path) {
  const fs::path dir = fs::absolute(output_path).lexically_normal().parent_path();
  for (geometry::MaterialRecord& m : materials) {
    nlohmann::ordered_json tree = nlohmann::ordered_json::parse(m.tree_json, nullptr, false);
    if (!tree.is_object() || !tree.contains("nodes") || !tree["nodes"].is_object()) continue;
    bool changed = false;
    for (auto& [name, node] : tree["nodes"].items()) {
      if (!node.is_object() || !node.contains("file") || !node["file"].is_string()) continue;
      const fs::path file = fs::path(node["file"].get<std::string>()).lexically_normal();
      if (!file.is_absolute()) continue;
      const fs::path rel = file.lexically_relative(dir);
      if (rel.empty() || *rel.begin() == "..") continue;
      node["file"] = rel.generic_string();
      changed = true;
    }
    if (changed) m.tree_json = tree.dump();
  }
}

}  // namespace

ImportResult import_mesh(const std::string& input, const std::string& output_path, const MeshOptions& options,
                         const ProgressFn& progress) {
  auto report = [&](double f, const char* label) {
    if (progress && !progress(f, label)) throw RuntimeError("cancelled");
  };
  std::error_code ec;
  if (!fs::exists(input, ec)) throw InputError(input, "", "no such file");
  if (!fs::is_regular_file(input, ec)) throw InputError(input, "", "not a regular file");
  if (!(options.crease_angle_deg >= 0 && options.crease_angle_deg <= 180))
    throw UsageError("--crease-angle must be between 0 and 180 degrees");
  const std::string format = file_extension(input);
  report(0.0, "import");
  const std::string source_hash = hash_file_hex(input);  // also: unreadable input fails here
  Imported in;
  if (format == "obj")
    in = read_obj(input, options);
  else if (format == "ply" || format == "gltf" || format == "glb")
    in = read_assimp(input, output_path, options);
  else
    throw InputError(input, "",
                     "unsupported input format '." + format + "' (nytr-mesh reads .obj, .ply, .gltf and .glb)");
  if (in.corners.empty())
    throw InputError(input, "", "empty mesh: the file holds no triangles (faces with 3 or more vertices)");
  report(0.4, "normals");
  compute_missing_normals(in, options.crease_angle_deg);
  report(0.8, "vertices");
  ImportResult result;
  result.mesh = assemble(in);
  result.textures = std::move(in.textures);
  for (TextureFile& t : result.textures) t.path = fs::absolute(t.path).lexically_normal().string();
  relative_texture_paths(result.mesh.materials, output_path);
  result.inputs.push_back(fs::absolute(input).lexically_normal().string());
  for (const std::string& f : in.inputs)
    if (std::find(result.inputs.begin(), result.inputs.end(), f) == result.inputs.end()) result.inputs.push_back(f);
  // Every reader checks names where it reads them, with its own place; this is the format's rule.
  for (const std::string& name : result.mesh.object_names) check_name(name, input, "object '" + name + "'", "name");
  for (const auto& m : result.mesh.materials) check_name(m.name, input, "material '" + m.name + "'", "name");
  result.mesh.source_path = fs::absolute(input).lexically_normal().string();
  result.mesh.source_hash = source_hash;
  result.mesh.settings_json = nlohmann::ordered_json{
      {"tool", "nytr-mesh"},
      {"input_format", format},
      {"crease_angle_deg",
       options.crease_angle_deg}}.dump();
  log::debug(input + ": " + std::to_string(result.mesh.positions.size() / 3) + " vertices, " +
             std::to_string(result.mesh.indices.size() / 3) + " triangles, " +
             std::to_string(result.mesh.object_names.size()) + " objects, " +
             std::to_string(result.mesh.materials.size()) + " materials");
  report(0.9, "write");
  return result;
}

void check_output(const std::string& output, const std::vector<std::string>& inputs) {
  check_output_extension(output, {"nyg"});
  check_output_not_input(output, inputs);
}

void build_geometry(const std::string& input, const std::string& output, const MeshOptions& options,
                    const ProgressFn& progress) {
  check_output(output, {input});
  { AtomicOutput check(output); }  // an unwritable output fails before the work, not after
  ImportResult r = import_mesh(input, output, options, progress);
  // The files the import read are known now: neither the output nor an extracted texture may be one.
  check_output(output, r.inputs);
  for (const TextureFile& t : r.textures)
    for (const std::string& in : r.inputs)
      if (same_file(in, t.path))
        throw UsageError("extracted texture '" + t.path + "' would overwrite the input '" + in +
                         "': choose another output name");
  // AtomicOutput lists every temporary for removal when a signal ends the process (core/file.h).
  std::vector<std::unique_ptr<AtomicOutput>> textures;
  for (const TextureFile& t : r.textures) {
    textures.push_back(std::make_unique<AtomicOutput>(t.path));
    std::ofstream f(textures.back()->temp_path(), std::ios::binary | std::ios::trunc);
    f.write(reinterpret_cast<const char*>(t.bytes.data()), std::streamsize(t.bytes.size()));
    f.close();
    if (!f) throw OutputError(t.path, "write failed (disk full?)");
  }
  geometry::write_geometry(output, r.mesh);
  for (auto& t : textures) t->commit();
  if (progress) progress(1.0, "done");
  // Where the model's embedded images went (the .nyg names them relative to its folder).
  for (const TextureFile& t : r.textures)
    log::info("extracted texture " + t.path + " (" + std::to_string(t.bytes.size()) + " bytes)");
}

}  // namespace nytr::mesh
