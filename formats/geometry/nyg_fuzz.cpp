// nyg_fuzz — libFuzzer target for the .nyg reader (SPEC.md, "Fuzzing").
//
// Every input must either open or be refused with nytr::InputError; anything else (a crash, a
// sanitizer report, another exception, an accepted file whose arrays break the format's promises) is
// a finding. nyg_fuzz_corpus_test calls the same entry point when libFuzzer is not built.
#include <cstddef>
#include <cstdint>

#include "core/check.h"
#include "core/error.h"
#include "geometry/nyg.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using nytr::geometry::GeometryFile;
  try {
    GeometryFile f = GeometryFile::from_memory(data, size, "fuzz.nyg");
    // What the reader promised: touch every array it hands out.
    const uint32_t nv = f.vertex_count(), nt = f.triangle_count();
    NYTR_CHECK(nv > 0 && nt > 0);
    float sum = 0.f;
    for (uint32_t i = 0; i < 3 * nv; ++i) sum += f.positions()[i];
    for (uint32_t i = 0; i < 4; ++i) sum += f.positions()[3 * nv + i];  // the padding Embree reads
    if (f.normals())
      for (uint32_t i = 0; i < 3 * nv; ++i) sum += f.normals()[i];
    if (f.uvs())
      for (uint32_t i = 0; i < 2 * nv; ++i) sum += f.uvs()[i];
    for (uint32_t i = 0; i < 3 * nt; ++i) NYTR_CHECK(f.indices()[i] < nv);
    for (uint32_t t = 0; t < nt; ++t) {
      NYTR_CHECK(f.triangle_object()[t] < f.object_names().size());
      NYTR_CHECK(f.triangle_material()[t] < f.materials().size());
    }
    for (const std::string& name : f.object_names())
      for (char c : name) NYTR_CHECK(static_cast<unsigned char>(c) >= 0x20 && c != 0x7f);
    for (const auto& m : f.materials())
      for (char c : m.name) NYTR_CHECK(static_cast<unsigned char>(c) >= 0x20 && c != 0x7f);
    volatile float sink = sum;  // keeps the loads alive
    (void)sink;
    NYTR_CHECK(!f.bounds().empty());
  } catch (const nytr::InputError&) {
    // A refused file is the expected outcome for most inputs.
  }
  return 0;
}
