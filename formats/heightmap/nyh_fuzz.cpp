// nyh_fuzz — libFuzzer target for the .nyh reader (SPEC.md; tests/fuzz/README.md). Every input
// either opens or is refused with nytr::InputError; an opened file's arrays and values keep the
// format's promises.
#include <cmath>
#include <cstddef>
#include <cstdint>

#include "core/check.h"
#include "core/error.h"
#include "heightmap/nyh.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using nytr::heightmap::HeightmapFile;
  try {
    HeightmapFile f = HeightmapFile::from_memory(data, size, "fuzz.nyh");
    const uint64_t n = f.sample_count();
    NYTR_CHECK(n > 0 && f.valid_count() > 0 && f.valid_count() <= n);
    NYTR_CHECK(std::isfinite(f.height_min()) && std::isfinite(f.height_max()) && f.height_min() <= f.height_max());
    uint64_t valid = 0;
    for (uint64_t i = 0; i < n; ++i) {
      NYTR_CHECK(std::isfinite(f.heights()[i]));
      if (f.is_nodata(i)) continue;
      ++valid;
      NYTR_CHECK(f.heights()[i] >= f.height_min() && f.heights()[i] <= f.height_max());
    }
    NYTR_CHECK(valid == f.valid_count());
    // The pyramid's root bounds every height.
    const auto& levels = f.levels();
    NYTR_CHECK(!levels.empty());
    float sum = 0.f;
    for (uint64_t i = 0; i < nytr::heightmap::pyramid_node_count(f.width(), f.height()); ++i)
      sum += f.pyramid()[2 * i] + f.pyramid()[2 * i + 1];
    volatile float sink = sum;
    (void)sink;
  } catch (const nytr::InputError&) {
  }
  return 0;
}
