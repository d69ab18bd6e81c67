// Small input files for the nytr-mesh tests, written by the tests themselves.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace nytr::mesh::testfiles {

// A fresh, empty directory under the system temp directory.
std::string fresh_dir(const std::string& name);
void write_text(const std::string& path, const std::string& text);
void write_bytes(const std::string& path, const std::vector<uint8_t>& bytes);

// Unit cube [0,1]^3 as 6 quads over 8 shared vertices, no normals.
std::string cube_obj();
// Unit sphere, `stacks` x `slices` quads (triangles at the poles), shared vertices, no normals.
std::string sphere_obj(int stacks, int slices);
// One triangle; `ply_ascii`/`ply_binary` with the given vertex index list.
std::string triangle_ply_ascii(const std::string& extra_vertex_line = "", uint32_t third_index = 2);
std::vector<uint8_t> triangle_ply_binary(uint32_t third_index = 2, float x0 = 0.f);

struct GltfOptions {
  std::string node_name = "tri_node";
  std::string translation = "[10, 0, 0]";
  std::string scale = "[2, 2, 2]";
  float x0 = 0.f;  // first vertex x: NaN for the bad-input test
  std::string material_json =
      R"({"name": "gold", "pbrMetallicRoughness": {"baseColorFactor": [1, 0.8, 0.2, 1], "metallicFactor": 1, "roughnessFactor": 0.05}, "emissiveFactor": [0, 0, 0]})";
  bool texture = false;        // baseColorTexture -> images[0]
  std::string external_image;  // uri of an external image; empty: embedded in the .glb
};
// A .gltf with one textured-uv triangle in a base64 data-URI buffer.
std::string triangle_gltf(const GltfOptions& o = {});
// The same as a .glb; with o.texture and no external image, a 1x1 PNG embedded in the BIN chunk.
std::vector<uint8_t> triangle_glb(const GltfOptions& o = {});
extern const std::vector<uint8_t> kTinyPng;

}  // namespace nytr::mesh::testfiles
