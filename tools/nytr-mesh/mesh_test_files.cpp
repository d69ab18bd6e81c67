#include "mesh_test_files.h"

#include <unistd.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace fs = std::filesystem;

namespace nytr::mesh::testfiles {

const std::vector<uint8_t> kTinyPng = {
    0x89, 0x50, 0x4e, 0x47, 0x0d, 0x0a, 0x1a, 0x0a, 0x00, 0x00, 0x00, 0x0d, 0x49, 0x48, 0x44, 0x52, 0x00,
    0x00, 0x00, 0x01, 0x00, 0x00, 0x00, 0x01, 0x08, 0x06, 0x00, 0x00, 0x00, 0x1f, 0x15, 0xc4, 0x89, 0x00,
    0x00, 0x00, 0x0a, 0x49, 0x44, 0x41, 0x54, 0x78, 0x9c, 0x63, 0x00, 0x01, 0x00, 0x00, 0x05, 0x00, 0x01,
    0x0d, 0x0a, 0x2d, 0xb4, 0x00, 0x00, 0x00, 0x00, 0x49, 0x45, 0x4e, 0x44, 0xae, 0x42, 0x60, 0x82};

std::string fresh_dir(const std::string& name) {
  fs::path d = fs::temp_directory_path() / ("nytr_mesh_test_" + std::to_string(getpid())) / name;
  fs::remove_all(d);
  fs::create_directories(d);
  return d.string();
}

void write_text(const std::string& path, const std::string& text) {
  std::ofstream f(path, std::ios::binary);
  f << text;
}

void write_bytes(const std::string& path, const std::vector<uint8_t>& bytes) {
  std::ofstream f(path, std::ios::binary);
  f.write(reinterpret_cast<const char*>(bytes.data()), std::streamsize(bytes.size()));
}

std::string cube_obj() {
  return "o cube\n"
         "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 0 0 1\nv 1 0 1\nv 1 1 1\nv 0 1 1\n"
         "f 1 4 3 2\nf 5 6 7 8\nf 1 2 6 5\nf 2 3 7 6\nf 3 4 8 7\nf 4 1 5 8\n";
}

std::string sphere_obj(int stacks, int slices) {
  std::ostringstream s;
  s << "o sphere\n";
  s.precision(9);
  s << "v 0 0 1\n";
  for (int i = 1; i < stacks; ++i)
    for (int j = 0; j < slices; ++j) {
      double th = M_PI * i / stacks, ph = 2 * M_PI * j / slices;
      s << "v " << std::sin(th) * std::cos(ph) << " " << std::sin(th) * std::sin(ph) << " " << std::cos(th) << "\n";
    }
  s << "v 0 0 -1\n";
  auto ring = [&](int i, int j) { return 2 + (i - 1) * slices + (j % slices); };
  const int bottom = 2 + (stacks - 1) * slices;
  for (int j = 0; j < slices; ++j) s << "f 1 " << ring(1, j) << " " << ring(1, j + 1) << "\n";
  for (int i = 1; i + 1 < stacks; ++i)
    for (int j = 0; j < slices; ++j)
      s << "f " << ring(i, j) << " " << ring(i + 1, j) << " " << ring(i + 1, j + 1) << " " << ring(i, j + 1) << "\n";
  for (int j = 0; j < slices; ++j)
    s << "f " << ring(stacks - 1, j) << " " << bottom << " " << ring(stacks - 1, j + 1) << "\n";
  return s.str();
}

std::string triangle_ply_ascii(const std::string& extra_vertex_line, uint32_t third_index) {
  std::ostringstream s;
  s << "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
       "element face 1\nproperty list uchar int vertex_indices\nend_header\n";
  s << (extra_vertex_line.empty() ? "0 0 0" : extra_vertex_line) << "\n1 0 0\n0 1 0\n3 0 1 " << third_index << "\n";
  return s.str();
}

std::vector<uint8_t> triangle_ply_binary(uint32_t third_index, float x0) {
  std::string header =
      "ply\nformat binary_little_endian 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
      "property float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n";
  std::vector<uint8_t> b(header.begin(), header.end());
  auto put = [&](const void* p, size_t n) { b.insert(b.end(), (const uint8_t*)p, (const uint8_t*)p + n); };
  float v[9] = {x0, 0, 0, 1, 0, 0, 0, 1, 0};
  put(v, sizeof v);
  uint8_t n = 3;
  put(&n, 1);
  int32_t idx[3] = {0, 1, int32_t(third_index)};
  put(idx, sizeof idx);
  return b;
}

namespace {

std::string base64(const std::vector<uint8_t>& d) {
  static const char* t = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  for (size_t i = 0; i < d.size(); i += 3) {
    uint32_t v =
        uint32_t(d[i]) << 16 | (i + 1 < d.size() ? uint32_t(d[i + 1]) << 8 : 0) | (i + 2 < d.size() ? d[i + 2] : 0);
    out += t[(v >> 18) & 63];
    out += t[(v >> 12) & 63];
    out += i + 1 < d.size() ? t[(v >> 6) & 63] : '=';
    out += i + 2 < d.size() ? t[v & 63] : '=';
  }
  return out;
}

// Geometry buffer: positions (36 bytes), uvs (24), indices (3 x uint16 = 6, padded to 8).
std::vector<uint8_t> geometry_buffer(float x0) {
  std::vector<uint8_t> b;
  auto put = [&](const void* p, size_t n) { b.insert(b.end(), (const uint8_t*)p, (const uint8_t*)p + n); };
  float pos[9] = {x0, 0, 0, 1, 0, 0, 0, 1, 0};
  float uv[6] = {0, 0, 1, 0, 0, 1};
  uint16_t idx[4] = {0, 1, 2, 0};
  put(pos, sizeof pos);
  put(uv, sizeof uv);
  put(idx, sizeof idx);
  return b;
}

std::string gltf_json(const GltfOptions& o, const std::string& buffer_entry, size_t buffer_length, bool embedded_image,
                      size_t image_offset) {
  std::ostringstream s;
  s << R"({"asset": {"version": "2.0"}, "scene": 0, "scenes": [{"nodes": [0]}],)"
    << R"("nodes": [{"name": ")" << o.node_name << R"(", "mesh": 0, "translation": )" << o.translation
    << R"(, "scale": )" << o.scale << "}],"
    << R"("meshes": [{"name": "tri_mesh", "primitives": [{"attributes": {"POSITION": 0, "TEXCOORD_0": 1}, "indices": 2, "material": 0}]}],)"
    << R"("buffers": [{)" << buffer_entry << R"("byteLength": )" << buffer_length << "}],"
    << R"("bufferViews": [{"buffer": 0, "byteOffset": 0, "byteLength": 36}, {"buffer": 0, "byteOffset": 36, "byteLength": 24}, {"buffer": 0, "byteOffset": 60, "byteLength": 6})";
  if (embedded_image)
    s << R"(, {"buffer": 0, "byteOffset": )" << image_offset << R"(, "byteLength": )" << kTinyPng.size() << "}";
  s << "],"
    << R"("accessors": [{"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3", "min": [0, 0, 0], "max": [1, 1, 0]},)"
    << R"({"bufferView": 1, "componentType": 5126, "count": 3, "type": "VEC2"},)"
    << R"({"bufferView": 2, "componentType": 5123, "count": 3, "type": "SCALAR"}],)";
  std::string material = o.material_json;
  if (o.texture) {
    // Splice the texture into pbrMetallicRoughness.
    size_t at = material.find("\"pbrMetallicRoughness\": {");
    material.insert(at + std::strlen("\"pbrMetallicRoughness\": {"), R"("baseColorTexture": {"index": 0}, )");
    s << R"("textures": [{"source": 0}], "images": [)";
    if (embedded_image)
      s << R"({"bufferView": 3, "mimeType": "image/png"})";
    else
      s << R"({"uri": ")" << o.external_image << R"("})";
    s << "],";
  }
  s << R"("materials": [)" << material << "]}";
  return s.str();
}

}  // namespace

std::string triangle_gltf(const GltfOptions& o) {
  std::vector<uint8_t> buf = geometry_buffer(o.x0);
  return gltf_json(o, R"("uri": "data:application/octet-stream;base64,)" + base64(buf) + R"(", )", buf.size(), false,
                   0);
}

std::vector<uint8_t> triangle_glb(const GltfOptions& o) {
  std::vector<uint8_t> bin = geometry_buffer(o.x0);
  const bool embed = o.texture && o.external_image.empty();
  size_t image_offset = bin.size();
  if (embed) bin.insert(bin.end(), kTinyPng.begin(), kTinyPng.end());
  while (bin.size() % 4) bin.push_back(0);
  std::string json = gltf_json(o, "", bin.size(), embed, image_offset);
  while (json.size() % 4) json += ' ';
  std::vector<uint8_t> out;
  auto u32 = [&](uint32_t v) { out.insert(out.end(), (uint8_t*)&v, (uint8_t*)&v + 4); };
  out.insert(out.end(), {'g', 'l', 'T', 'F'});
  u32(2);
  u32(uint32_t(12 + 8 + json.size() + 8 + bin.size()));
  u32(uint32_t(json.size()));
  u32(0x4e4f534a);  // JSON
  out.insert(out.end(), json.begin(), json.end());
  u32(uint32_t(bin.size()));
  u32(0x004e4942);  // BIN
  out.insert(out.end(), bin.begin(), bin.end());
  return out;
}

}  // namespace nytr::mesh::testfiles
