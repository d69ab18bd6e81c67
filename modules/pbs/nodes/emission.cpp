// The emission light-integration node: its manual and compile step.
#include <string>
#include <vector>

#include "pbs/graph.h"
#include "pbs/nodes/nodes.h"

namespace nytr::pbs {

namespace {

void compile_emission(ClosureCompiler& c, const Node& n, const Color& weight,
                      const std::vector<WeightFactor>& factors) {
  ClosureTerm t = c.term(weight, factors);
  t.kind = ClosureTerm::Kind::emission;
  t.color = c.slot(n, "color");
  t.scalar = c.ranged(n, "strength", 0.f, 1e30f);
  t.two_sided = n.inputs.at("two_sided").value.get<bool>();
  c.emit(n, std::move(t));
}

}  // namespace

NodeSpec emission_node() {
  using K = NodeKind;
  using S = SocketType;
  return {"emission",
          K::light_integration,
          S::closure,
          "Emits radiance color x strength from the front face (counter-clockwise winding).",
          {{"color", S::color, "1", "emitted radiance (W sr^-1 m^-2 per unit strength)"},
           {"strength", S::scalar, "1", "multiplies color"},
           {"two_sided", S::boolean, "false", "emit from the back face too"}},
          nullptr,
          compile_emission};
}

}  // namespace nytr::pbs
