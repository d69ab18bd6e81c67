// The phong light-integration node: its manual and compile step (a ClosureTerm::Kind::phong term,
// built into its lobe by CompiledMaterial, material.cpp; the lobe: bsdf.h (PhongLobe)).
#include <string>
#include <vector>

#include "pbs/graph.h"
#include "pbs/nodes/nodes.h"

namespace nytr::pbs {

namespace {

void compile_phong(ClosureCompiler& c, const Node& n, const Color& weight, const std::vector<WeightFactor>& factors) {
  ClosureTerm t = c.term(weight, factors);
  t.kind = ClosureTerm::Kind::phong;
  t.color = c.slot(n, "diffuse");
  t.specular = c.slot(n, "specular");
  t.scalar = c.ranged(n, "exponent", 0.f, 1e6f);
  c.emit(n, std::move(t));
}

}  // namespace

NodeSpec phong_node() {
  using K = NodeKind;
  using S = SocketType;
  return {"phong",
          K::light_integration,
          S::closure,
          "The energy-conserving modified Phong model (Lafortune & Willems 1994): "
          "f = diffuse/pi + specular (n+2)/(2 pi) cos^n(alpha), alpha the angle to the mirror direction. "
          "Where diffuse + specular exceeds 1 in a channel, both are scaled down to sum to 1.",
          {{"diffuse", S::color, "0.5", "diffuse reflectance"},
           {"specular", S::color, "0.04", "specular reflectance"},
           {"exponent", S::scalar, "32", "Phong exponent n (>= 0); larger is shinier"}},
          nullptr,
          compile_phong};
}

}  // namespace nytr::pbs
