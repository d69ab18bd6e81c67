// nyp_fuzz — libFuzzer target for the .nyp reader (SPEC.md, "Fuzzing").
//
// Every input must either open or be refused with nytr::InputError; anything else (a crash, a
// sanitizer report, another exception, an accepted file whose trees break the format's promises) is
// a finding. nyp_fuzz_corpus_test calls the same entry point when libFuzzer is not built.
#include <cstddef>
#include <cstdint>
#include <vector>

#include "core/check.h"
#include "core/error.h"
#include "photons/nyp.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace nytr::photons;
  try {
    PhotonMapFile f = PhotonMapFile::from_memory(data, size, "fuzz.nyp");
    // What the reader promised: the queries over each tree agree with a linear scan.
    std::vector<Neighbour> knn;
    for (PhotonTree t : {f.global(), f.caustic(), f.irradiance()}) {
      if (t.size() == 0) continue;
      const nytr::Vec3 x = t[t.size() / 2].position() + nytr::Vec3(0.01f, -0.02f, 0.03f);
      size_t brute = 0;
      for (size_t i = 0; i < t.size(); ++i) {
        nytr::Vec3 d = t[i].position() - x;
        if (glm::dot(d, d) <= 1.f) ++brute;
      }
      size_t found = 0;
      t.within(x, 1.f, [&](uint32_t i, float) {
        NYTR_CHECK(i < t.size());
        ++found;
      });
      NYTR_CHECK(found == brute);
      t.k_nearest(x, 4, nytr::kInfinity, knn);
      NYTR_CHECK(knn.size() == std::min<size_t>(4, t.size()));
    }
  } catch (const nytr::InputError&) {
    // A refused file is the expected outcome for most inputs.
  }
  return 0;
}
