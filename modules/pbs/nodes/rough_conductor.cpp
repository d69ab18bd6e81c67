// The rough_conductor light-integration node: its manual and compile step (a ClosureTerm::Kind::rough_conductor term,
// built into its lobe by CompiledMaterial, material.cpp; the lobe: lobes/microfacet.h).
#include <string>
#include <vector>

#include "pbs/graph.h"
#include "pbs/nodes/closure_params.h"
#include "pbs/nodes/nodes.h"

namespace nytr::pbs {

namespace {

void compile_rough_conductor(ClosureCompiler& c, const Node& n, const Color& weight,
                             const std::vector<WeightFactor>& factors) {
  ClosureTerm t = c.term(weight, factors);
  t.kind = ClosureTerm::Kind::rough_conductor;
  conductor_ior(c, n, t);
  t.specular = c.slot(n, "color");
  ggx_alpha(c, n, t);
  c.emit(n, std::move(t));
}

}  // namespace

NodeSpec rough_conductor_node() {
  using K = NodeKind;
  using S = SocketType;
  return {"rough_conductor",
          K::light_integration,
          S::closure,
          "A rough metal: GGX (Trowbridge-Reitz) microfacets with Smith height-correlated masking, "
          "Fresnel for a complex IOR, sampled by visible normals (Heitz 2018). Single scattering: with "
          "F = 1 the albedo is below 1 at high roughness (0.99 at alpha 0.1, 0.69 at 0.5, 0.31 at 1.0, normal "
          "incidence). Glossy lobe (lobes/microfacet.h).",
          {{"preset", S::string, "\"gold\"",
            "gold | silver | copper | aluminium | perfect (F = 1) | custom (use eta and k)"},
           {"eta", S::color, "[0.2, 0.92, 1.1]", "real part of the IOR per channel (preset custom only)"},
           {"k", S::color, "[3.9, 2.45, 2.14]", "imaginary part per channel (preset custom only)"},
           {"color", S::color, "1", "tint multiplying the reflectance"},
           {"roughness", S::scalar, "0.3", "perceptual roughness r in [0, 1]; alpha = r^2"},
           {"alpha", S::scalar, "-1", "GGX width alpha in [0, 1] directly (overrides roughness when >= 0)"}},
          nullptr,
          compile_rough_conductor};
}

}  // namespace nytr::pbs
