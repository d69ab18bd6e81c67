// ply_fuzz — libFuzzer target for nytr-mesh's PLY import (ply_check.cpp, then assimp; see
// tests/fuzz/README.md). Every input assimp could crash, assert or hang on must be refused first.
#include <cstddef>
#include <cstdint>

#include "mesh_fuzz.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string path = nytr::fuzz::folder() + "model.ply";
  nytr::fuzz::write_file(path, data, size);
  nytr::mesh::fuzz::import_and_check(path);
  return 0;
}
