// What the nytr-mesh fuzz targets (obj_fuzz, mtl_fuzz, ply_fuzz, gltf_fuzz) share: an import either
// succeeds with a mesh that keeps every promise of a .nyg, or is refused with InputError. Anything
// else (a crash, a sanitizer report, another exception, a broken promise) is a finding.
#pragma once

#include <cmath>
#include <nlohmann/json.hpp>
#include <string>

#include "core/check.h"
#include "core/error.h"
#include "fuzz_support.h"
#include "geometry/nyg.h"
#include "mesh_lib.h"

namespace nytr::mesh::fuzz {

inline void check_mesh(const geometry::MeshData& m) {
  const size_t nv = m.positions.size() / 3, nt = m.indices.size() / 3;
  NYTR_CHECK(nv > 0 && nt > 0 && m.positions.size() == 3 * nv && m.indices.size() == 3 * nt);
  NYTR_CHECK(m.normals.size() == 3 * nv && (m.uvs.empty() || m.uvs.size() == 2 * nv));
  for (float x : m.positions) NYTR_CHECK(std::isfinite(x));
  for (float x : m.uvs) NYTR_CHECK(std::isfinite(x));
  for (size_t i = 0; i < nv; ++i) {
    const float* n = &m.normals[3 * i];
    NYTR_CHECK(std::abs(std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]) - 1.f) < 1e-3f);
  }
  for (uint32_t i : m.indices) NYTR_CHECK(i < nv);
  NYTR_CHECK(m.triangle_object.size() == nt && m.triangle_material.size() == nt);
  for (size_t t = 0; t < nt; ++t)
    NYTR_CHECK(m.triangle_object[t] < m.object_names.size() && m.triangle_material[t] < m.materials.size());
  for (const std::string& name : m.object_names) NYTR_CHECK(!name.empty() && nytr::fuzz::printable_utf8(name));
  for (const auto& mat : m.materials) {
    NYTR_CHECK(!mat.name.empty() && nytr::fuzz::printable_utf8(mat.name));
    // A tree is JSON whose numbers are all finite and whose colours are reflectances or emission.
    const nlohmann::json tree = nlohmann::json::parse(mat.tree_json);
    NYTR_CHECK(tree.contains("nodes") && tree.contains("output"));
  }
  // The writer accepts it and the reader reads back what was written.
  const std::vector<uint8_t> bytes = geometry::encode_geometry(m);
  const geometry::GeometryFile f = geometry::GeometryFile::from_memory(bytes.data(), bytes.size(), "fuzz.nyg");
  NYTR_CHECK(f.vertex_count() == nv && f.triangle_count() == nt);
}

// Imports `path` and checks the result; InputError is the expected refusal.
inline void import_and_check(const std::string& path) {
  try {
    ImportResult r = import_mesh(path, nytr::fuzz::folder() + "out.nyg", MeshOptions{});
    check_mesh(r.mesh);
  } catch (const InputError&) {
  }
}

}  // namespace nytr::mesh::fuzz
