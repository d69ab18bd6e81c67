// geometry/nyg.h — the .nyg triangle-geometry file (formats/geometry/SPEC.md): writer and
// read-only, mmap-backed reader.
//
// The reader validates every byte it hands out (offsets, sizes, counts, indices, ids, floats, names,
// material JSON, bounds) before use, so arrays from a GeometryFile can go to Embree unchecked: the
// positions are 64-byte aligned and followed by 16 zero bytes (Embree reads past the last vertex).
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "core/math.h"

namespace nytr::geometry {

inline constexpr uint32_t kFormatVersion = 1;

struct MaterialRecord {
  std::string name;
  std::string tree_json;  // shade tree, docs/CONVENTIONS.md syntax
};

// What a builder fills and write_geometry writes. Arrays are flat: positions/normals x,y,z per
// vertex, uvs u,v per vertex, indices three per triangle.
struct MeshData {
  std::vector<float> positions, normals, uvs;  // normals/uvs empty or one per vertex
  std::vector<uint32_t> indices, triangle_object, triangle_material;
  std::vector<std::string> object_names;
  std::vector<MaterialRecord> materials;
  std::string source_path, source_hash, settings_json;  // settings_json empty = "{}"
};

// Writes `mesh` to `path` (computes the bounds; records nytr::version_string() as the tool version)
// through AtomicOutput. Throws OutputError when the file cannot be written, and RuntimeError when
// `mesh` breaks a rule of the format (a builder bug): the writer never writes a file the reader
// would refuse.
void write_geometry(const std::string& path, const MeshData& mesh);

// Same bytes in memory (tests, fuzzing, polatsk blobs).
std::vector<uint8_t> encode_geometry(const MeshData& mesh);

// One entry of the section table, for inspectors.
struct SectionInfo {
  uint32_t id = 0;
  std::string name;  // "positions", ... or "unknown"
  uint32_t element_type = 0, components = 0, count = 0;
  uint64_t offset = 0, size = 0;
};

class GeometryFile {
 public:
  // Maps and validates the file; throws nytr::InputError(path, "byte N (section S)", message).
  static GeometryFile open(const std::string& path);
  // Validates a copy of a memory buffer; `name` is used in error messages.
  static GeometryFile from_memory(const void* data, size_t size, const std::string& name = "<memory>");

  GeometryFile(GeometryFile&&) noexcept;
  GeometryFile& operator=(GeometryFile&&) noexcept;
  GeometryFile(const GeometryFile&) = delete;
  GeometryFile& operator=(const GeometryFile&) = delete;
  ~GeometryFile();

  uint32_t vertex_count() const { return vertex_count_; }
  uint32_t triangle_count() const { return triangle_count_; }
  const float* positions() const { return positions_; }  // 3 per vertex, 16 zero bytes after
  const float* normals() const { return normals_; }      // 3 per vertex, or nullptr
  const float* uvs() const { return uvs_; }              // 2 per vertex, or nullptr
  const uint32_t* indices() const { return indices_; }   // 3 per triangle
  const uint32_t* triangle_object() const { return triangle_object_; }
  const uint32_t* triangle_material() const { return triangle_material_; }
  const std::vector<std::string>& object_names() const { return object_names_; }
  const std::vector<MaterialRecord>& materials() const { return materials_; }
  Bounds3 bounds() const { return bounds_; }
  const std::string& source_path() const { return source_path_; }
  const std::string& source_hash() const { return source_hash_; }
  const std::string& settings_json() const { return settings_json_; }
  const std::string& tool_version() const { return tool_version_; }
  uint32_t version() const { return version_; }
  const std::string& path() const { return path_; }
  uint64_t file_size() const { return file_size_; }
  const std::vector<SectionInfo>& sections() const { return sections_; }

  struct Storage;  // the mapping or the aligned copy; defined in nyg.cpp

 private:
  GeometryFile() = default;
  void validate();

  std::unique_ptr<Storage> storage_;
  std::string path_;
  uint32_t version_ = 0, vertex_count_ = 0, triangle_count_ = 0;
  uint64_t file_size_ = 0;
  const float* positions_ = nullptr;
  const float* normals_ = nullptr;
  const float* uvs_ = nullptr;
  const uint32_t* indices_ = nullptr;
  const uint32_t* triangle_object_ = nullptr;
  const uint32_t* triangle_material_ = nullptr;
  std::vector<std::string> object_names_;
  std::vector<MaterialRecord> materials_;
  Bounds3 bounds_;
  std::string source_path_, source_hash_, settings_json_, tool_version_;
  std::vector<SectionInfo> sections_;
};

}  // namespace nytr::geometry
