// mtl_fuzz — libFuzzer target for nytr-mesh's MTL reader and the MTL -> shade tree mapping
// (tests/fuzz/README.md). Each parsed material must map to a tree that is valid JSON.
#include <cstddef>
#include <cstdint>

#include "mesh_fuzz.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace nytr::fuzz;
  const std::string path = folder() + "lib.mtl";
  write_file(path, data, size);
  try {
    for (const nytr::mesh::MtlMaterial& m : nytr::mesh::parse_mtl(path)) {
      NYTR_CHECK(!m.name.empty() && printable_utf8(m.name));
      const nlohmann::json tree = nlohmann::json::parse(nytr::mesh::mtl_shade_tree(m));
      NYTR_CHECK(tree.contains("nodes") && tree.contains("output"));
    }
  } catch (const nytr::InputError&) {
  }
  return 0;
}
