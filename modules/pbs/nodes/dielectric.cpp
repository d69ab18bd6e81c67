// The dielectric light-integration node: its manual and compile step (a ClosureTerm::Kind::dielectric term,
// built into its lobe by CompiledMaterial, material.cpp; the lobe: bsdf.h (DielectricLobe)).
#include <string>
#include <vector>

#include "pbs/graph.h"
#include "pbs/nodes/nodes.h"

namespace nytr::pbs {

namespace {

void compile_dielectric(ClosureCompiler& c, const Node& n, const Color& weight,
                        const std::vector<WeightFactor>& factors) {
  ClosureTerm t = c.term(weight, factors);
  t.kind = ClosureTerm::Kind::dielectric;
  t.color = c.slot(n, "color");
  t.eta = c.ranged(n, "ior", 1e-3f, 100.f);
  c.emit(n, std::move(t));
}

}  // namespace

NodeSpec dielectric_node() {
  using K = NodeKind;
  using S = SocketType;
  return {"dielectric",
          K::light_integration,
          S::closure,
          "A smooth dielectric interface (glass, water): exact Fresnel reflection and Snell refraction.",
          {{"ior", S::scalar, "1.5", "index of refraction of the inside relative to the outside (> 0)"},
           {"color", S::color, "1", "transmission tint"}},
          nullptr,
          compile_dielectric};
}

}  // namespace nytr::pbs
