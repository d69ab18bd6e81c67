// scene_fuzz — libFuzzer target for the scene reader (parse_json_text + parse_scene; see
// tests/fuzz/README.md). Every input is either a scene or refused with nytr::InputError.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <string>

#include "core/check.h"
#include "core/error.h"
#include "fuzz_support.h"
#include "scene/scene.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    nytr::scene::SceneDesc s =
        nytr::scene::parse_scene(nytr::scene::parse_json_text(text, "fuzz.json"), "fuzz.json", nytr::fuzz::folder());
    NYTR_CHECK(s.film.width > 0 && s.film.height > 0 && s.film.spp > 0);
    NYTR_CHECK(nytr::is_finite(s.camera.position) && nytr::is_finite(s.camera.look_at) && std::isfinite(s.camera.fov));
    (void)s.document.dump();  // what a frame header stores
  } catch (const nytr::InputError&) {
  }
  return 0;
}
