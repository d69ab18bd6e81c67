// effector/through_specular.h — path C live at points seen through mirrors and glass (README.md,
// "Path C"): the effects of the surfaces a mirror or a glass shows, on their physical light.
//
// For each pixel whose material (its majority id) has perfect mirror or refraction lobes, every
// effect sample's camera ray is followed through those lobes, as path A follows them
// (specular_lobes), to `max_depth` bounces. At each surface it reaches that is not purely specular,
// the physical part answers the light query (integrators::RadianceQuery, the radiance-query interface: the light
// leaving that point towards the ray, with its breakdown), and that surface's effect program runs on it. What the
// mirror shows is then the effected light instead of the physical one:
//   * a purely specular surface (no diffuse, no glossy lobe): its specular light is replaced, so it
//     shows the effected surfaces exactly as path A does;
//   * a surface with other lobes too: its specular light gets the difference effected - physical of
//     what its lobes see (unbiased; the noise of the estimate is added).
// Pixels whose lobes reach no material with effect nodes are left as they are (no query is made),
// and so are pixels where some sample hits another material (silhouettes). The work is a polatsk
// batch of `effect.specular` tasks over bands of rows; every query is a pure function of (scene
// seed, pixel, sample, lobe path), so the result does not depend on threads or order.
#pragma once

#include <cstdint>
#include <vector>

#include "core/math.h"
#include "effector/effect_render.h"
#include "film/effect_frame.h"
#include "integrators/integrator.h"

namespace nytr::effector {

struct SpecularReplacement {
  uint32_t pixel;  // row-major index
  float r, g, b;   // the pixel's effected light (before the outline)
};

struct SpecularStats {
  uint64_t pixels = 0;   // pixels replaced
  uint64_t queries = 0;  // light queries made
  uint64_t rays = 0;
};

// The replacements for `frame` (sorted by pixel): `spp` effect samples per pixel (apply_to_frame's),
// `samples` physical paths per light query, lobes followed to `max_depth`. The light queries go to
// `query` (the integrator that rendered the frame: Integrator::radiance_query) or, when null, to
// path tracing (integrators::make_radiance_query).
std::vector<SpecularReplacement> effects_through_specular(const EffectScene& scene, const film::EffectFrame& frame,
                                                          int spp, int samples, int max_depth, int threads,
                                                          SpecularStats* stats,
                                                          const integrators::RadianceQuery* query = nullptr);

void register_specular_tasks();

}  // namespace nytr::effector
