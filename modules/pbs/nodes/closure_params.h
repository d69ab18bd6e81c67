// pbs/nodes/closure_params.h — parameters several light-integration nodes share, parsed the same way.
#pragma once

#include <string>

#include "pbs/graph.h"

namespace nytr::pbs {

// The complex IOR of conductor and rough_conductor: a named preset (lobes/conductor.h) or, for
// preset custom, the eta and k parameters.
inline void conductor_ior(ClosureCompiler& c, const Node& n, ClosureTerm& t) {
  std::string preset = n.inputs.at("preset").value.get<std::string>();
  if (preset == "custom") {
    t.eta = c.slot(n, "eta");
    t.k = c.slot(n, "k");
  } else {
    Color eta, k;
    if (!conductor_preset(preset, &eta, &k))
      throw c.error(n, "preset",
                    "unknown conductor preset '" + preset + "'; valid: " + conductor_preset_names() + ", custom");
    t.eta.value = eta;
    t.k.value = k;
  }
}

// The GGX width of rough_conductor and rough_dielectric: `alpha` when >= 0, else roughness²
// (lobes/microfacet.h).
inline void ggx_alpha(ClosureCompiler& c, const Node& n, ClosureTerm& t) {
  TexSlot a = c.ranged(n, "alpha", -1.f, 1.f);
  if (!a.is_constant() || a.value.r >= 0.f) {
    t.scalar = a;
  } else {
    t.scalar = c.ranged(n, "roughness", 0.f, 1.f);
    t.alpha_from_roughness = true;
  }
}

}  // namespace nytr::pbs
