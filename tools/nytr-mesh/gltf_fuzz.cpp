// gltf_fuzz — libFuzzer target for nytr-mesh's glTF 2.0 import (.gltf and .glb: gltf_check.cpp, then
// assimp; see tests/fuzz/README.md). An input starting with the GLB magic is read as model.glb,
// anything else as model.gltf; beside it lie `buffer.bin` (256 bytes: 0..63 as float32 little
// endian) and `tex.png`, so buffer and image URIs can resolve.
#include <cstddef>
#include <cstdint>
#include <cstring>

#include "mesh_fuzz.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace nytr::fuzz;
  static const bool companions = [] {
    float values[64];
    for (int i = 0; i < 64; ++i) values[i] = float(i);
    write_file(folder() + "buffer.bin", values, sizeof values);
    write_file(folder() + "tex.png", "\x89PNG\r\n\x1a\n");
    return true;
  }();
  (void)companions;
  const bool glb = size >= 4 && std::memcmp(data, "glTF", 4) == 0;
  const std::string path = folder() + (glb ? "model.glb" : "model.gltf");
  write_file(path, data, size);
  nytr::mesh::fuzz::import_and_check(path);
  return 0;
}
