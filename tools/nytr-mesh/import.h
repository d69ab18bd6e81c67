// Internal to nytr-mesh: what each reader produces before vertices are built and normals computed.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "core/math.h"
#include "mesh_lib.h"

namespace nytr::mesh {

// Triangles over shared attribute pools, one Corner per triangle corner.
struct Imported {
  struct Corner {
    uint32_t p = 0;
    int32_t uv = -1, n = -1;  // -1: the file has none for this corner
  };
  std::vector<Vec3> positions;
  std::vector<Vec2> uvs;
  std::vector<Vec3> normals;
  std::vector<Corner> corners;                     // 3 per triangle
  std::vector<uint32_t> tri_object, tri_material;  // indices into the two lists below
  std::vector<std::string> object_names;           // equal names are merged later
  std::vector<geometry::MaterialRecord> materials;
  std::vector<TextureFile> textures;
};

Imported read_obj(const std::string& path);
// PLY, glTF and GLB through assimp.
Imported read_assimp(const std::string& path, const std::string& output_path);

// Normals for triangles over `points` (indices three per triangle): smooth across edges whose face
// normals differ by less than `crease_angle_deg`, split along the others. normals[corner[3t+k]] is
// the normal of corner k of triangle t. (crease_normals.cpp: the only file that includes CGAL.)
struct CornerNormals {
  std::vector<Vec3> normals;
  std::vector<uint32_t> corner;
};
CornerNormals crease_normals(const std::vector<Vec3>& points, const std::vector<uint32_t>& triangles,
                             double crease_angle_deg);

std::string file_stem(const std::string& path);

// Throws InputError (line or byte) for a PLY file that assimp would hang on or misreport: no
// end_header, a truncated body, non-finite vertex coordinates, face indices out of range.
void check_ply(const std::string& path, const std::vector<uint8_t>& bytes);

}  // namespace nytr::mesh
