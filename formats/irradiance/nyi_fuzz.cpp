// nyi_fuzz — libFuzzer target for the .nyi reader (SPEC.md, "Fuzzing").
//
// Every input must either open or be refused with nytr::InputError; anything else (a crash, a
// sanitizer report, another exception, an accepted record that breaks the format's promises) is a
// finding. nyi_fuzz_corpus_test calls the same entry point when libFuzzer is not built.
#include <cmath>
#include <cstddef>
#include <cstdint>

#include "core/check.h"
#include "core/error.h"
#include "irradiance/nyi.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace nytr::irradiance;
  try {
    CacheFile f = CacheFile::from_memory(data, size, "fuzz.nyi");
    for (size_t i = 0; i < f.size(); ++i) {
      const Record& r = f.records()[i];
      NYTR_CHECK(r.radius > 0.f && std::isfinite(r.radius));
      NYTR_CHECK(std::abs(glm::length(r.normal()) - 1.f) <= 1e-3f);
      for (int c = 0; c < 3; ++c) NYTR_CHECK(r.E[c] >= 0.f && std::isfinite(r.E[c]));
    }
  } catch (const nytr::InputError&) {
    // A refused file is the expected outcome for most inputs.
  }
  return 0;
}
