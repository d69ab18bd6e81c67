// obj_fuzz — libFuzzer target for nytr-mesh's OBJ reader (tests/fuzz/README.md). The input is the
// .obj; beside it lie a material library `lib.mtl` (materials red, glass, textured, lamp) and the
// texture it names, so `mtllib lib.mtl` and `usemtl` reach the MTL and material code.
#include <cstddef>
#include <cstdint>

#include "mesh_fuzz.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace nytr::fuzz;
  static const bool companions = [] {
    write_file(folder() + "lib.mtl",
               "newmtl red\nKd 0.8 0.1 0.1\nKs 0.2 0.2 0.2\nNs 40\n"
               "newmtl glass\nillum 7\nNi 1.5\nTf 0.9 1 0.9\n"
               "newmtl textured\nmap_Kd -s 2 2 1 tex.png\nbump -bm 0.5 tex.png\n"
               "newmtl lamp\nKe 4 4 3\nKd 0 0 0\n");
    write_file(folder() + "tex.png", "\x89PNG\r\n\x1a\n");
    return true;
  }();
  (void)companions;
  const std::string path = folder() + "model.obj";
  write_file(path, data, size);
  nytr::mesh::fuzz::import_and_check(path);
  return 0;
}
