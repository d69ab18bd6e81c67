// frame_fuzz — libFuzzer target for the frame readers (formats/frame/SPEC.md; tests/fuzz/README.md):
// film::read_exr (every channel of part 0) and film::read_effect_frame (path C's cached input). Each
// input is written to a private folder as frame.exr; each reader either reads it or refuses it with
// nytr::InputError.
#include <cstddef>
#include <cstdint>

#include "core/check.h"
#include "core/error.h"
#include "film/effect_frame.h"
#include "film/film.h"
#include "fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string path = nytr::fuzz::folder() + "frame.exr";
  nytr::fuzz::write_file(path, data, size);
  try {
    nytr::film::ExrImage img = nytr::film::read_exr(path);
    const size_t n = size_t(img.width) * size_t(img.height);
    NYTR_CHECK(img.width > 0 && img.height > 0);
    for (const auto& [name, values] : img.channels) NYTR_CHECK(values.size() == n);
  } catch (const nytr::InputError&) {
  }
  try {
    nytr::film::EffectFrame f = nytr::film::read_effect_frame(path);
    NYTR_CHECK(f.width > 0 && f.height > 0);
    NYTR_CHECK(f.pixels.size() == size_t(f.width) * size_t(f.height));
    NYTR_CHECK(f.groups.size() == f.pixels.size() * f.light_groups.size() * 3);
  } catch (const nytr::InputError&) {
  }
  return 0;
}
