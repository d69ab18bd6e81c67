// The rough_dielectric light-integration node: its manual and compile step (a ClosureTerm::Kind::rough_dielectric term,
// built into its lobe by CompiledMaterial, material.cpp; the lobe: lobes/microfacet.h).
#include <string>
#include <vector>

#include "pbs/graph.h"
#include "pbs/nodes/closure_params.h"
#include "pbs/nodes/nodes.h"

namespace nytr::pbs {

namespace {

void compile_rough_dielectric(ClosureCompiler& c, const Node& n, const Color& weight,
                              const std::vector<WeightFactor>& factors) {
  ClosureTerm t = c.term(weight, factors);
  t.kind = ClosureTerm::Kind::rough_dielectric;
  t.color = c.slot(n, "color");
  t.eta = c.ranged(n, "ior", 1e-3f, 100.f);
  ggx_alpha(c, n, t);
  c.emit(n, std::move(t));
}

}  // namespace

NodeSpec rough_dielectric_node() {
  using K = NodeKind;
  using S = SocketType;
  return {"rough_dielectric",
          K::light_integration,
          S::closure,
          "Rough glass: GGX microfacets (Walter et al. 2007) with Fresnel reflection and refraction, "
          "sampled by visible normals. The light response omits the 1/eta^2 radiance scaling. Glossy "
          "reflection + transmission lobe (lobes/microfacet.h).",
          {{"ior", S::scalar, "1.5", "index of refraction of the inside relative to the outside (> 0)"},
           {"color", S::color, "1", "transmission tint"},
           {"roughness", S::scalar, "0.3", "perceptual roughness r in [0, 1]; alpha = r^2"},
           {"alpha", S::scalar, "-1", "GGX width alpha directly (overrides roughness when >= 0)"}},
          nullptr,
          compile_rough_dielectric};
}

}  // namespace nytr::pbs
