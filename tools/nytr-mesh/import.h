// Internal to nytr-mesh: what each reader produces before vertices are built and normals computed.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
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
  std::vector<std::string> inputs;  // other files read or referenced (absolute)
};

// Every file the import read besides the input (material libraries, textures, buffers) is listed in
// Imported::inputs, so that the output can be checked against each.
Imported read_obj(const std::string& path, const MeshOptions& options);
// PLY, glTF and GLB through assimp.
Imported read_assimp(const std::string& path, const std::string& output_path, const MeshOptions& options);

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

// `ref` (a file name from `file`, at `where`, naming a `what` such as "material library") as an
// absolute path: relative names are resolved against the folder of `relative_to` (default: of
// `model`). Unless
// `allow_outside`, a name that leads out of that folder (`..`, an absolute path, a symbolic link
// pointing out) is refused with InputError: a model from the internet must not make the tool read
// other files.
std::string resolve_reference(const std::string& model, const std::string& ref, bool allow_outside,
                              const std::string& file, const std::string& where, const std::string& what,
                              const std::string& relative_to = "");
// True when both paths exist and are one file (the same inode: also a hard link or a symbolic link).
bool same_file(const std::string& a, const std::string& b);
// Empty when `name` is valid UTF-8 without control characters (C0, DEL, C1); else what is wrong,
// with the byte's position. check_name throws InputError(file, where, what + ": " + problem).
std::string name_problem(std::string_view name);
void check_name(std::string_view name, const std::string& file, const std::string& where, const std::string& what);

// Throws InputError ("JSON /path" or "byte N") for a glTF 2.0 file (`glb`: the binary container)
// that assimp would crash, assert, hang or allocate without bound on, or misread silently: GLB
// lengths not matching the file, JSON nested deeper than 64, indices out of range, accessors
// outside their buffer or with a byteStride smaller than the element, non-finite positions,
// material factors outside [0, 1], names that are not printable UTF-8, buffer or image URIs
// outside the model's folder (unless options.allow_outside_files), node cycles, sparse accessors
// and required extensions assimp does not read. Appends the external files it reads to `inputs`.
void check_gltf(const std::string& path, const std::vector<uint8_t>& bytes, bool glb, const MeshOptions& options,
                std::vector<std::string>& inputs);

// Throws InputError (line or byte) for a PLY file that assimp would hang on or misreport: no
// end_header, a truncated body, non-finite vertex coordinates, face indices out of range.
void check_ply(const std::string& path, const std::vector<uint8_t>& bytes);

}  // namespace nytr::mesh
