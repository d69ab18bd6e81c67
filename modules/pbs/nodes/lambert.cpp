// The lambert light-integration node: its manual and compile step (a ClosureTerm::Kind::lambert term,
// built into its lobe by CompiledMaterial, material.cpp; the lobe: bsdf.h (LambertLobe)).
#include <string>
#include <vector>

#include "pbs/graph.h"
#include "pbs/nodes/nodes.h"

namespace nytr::pbs {

namespace {

void compile_lambert(ClosureCompiler& c, const Node& n, const Color& weight, const std::vector<WeightFactor>& factors) {
  ClosureTerm t = c.term(weight, factors);
  t.kind = ClosureTerm::Kind::lambert;
  t.color = c.slot(n, "color");
  c.emit(n, std::move(t));
}

}  // namespace

NodeSpec lambert_node() {
  using K = NodeKind;
  using S = SocketType;
  return {"lambert",
          K::light_integration,
          S::closure,
          "Ideal diffuse reflection: f = color / pi.",
          {{"color", S::color, "0.8", "diffuse reflectance in [0, 1]"}},
          nullptr,
          compile_lambert};
}

}  // namespace nytr::pbs
