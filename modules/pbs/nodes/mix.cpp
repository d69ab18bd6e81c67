// The mix light-integration node: its manual and compile step.
#include <string>
#include <vector>

#include "pbs/graph.h"
#include "pbs/nodes/nodes.h"

namespace nytr::pbs {

namespace {

void compile_mix(ClosureCompiler& c, const Node& n, const Color& weight, const std::vector<WeightFactor>& factors) {
  TexSlot f = c.slot(n, "factor");
  if (f.is_constant()) {
    float k = f.value.r;
    if (!(k >= 0.f && k <= 1.f)) throw c.error(n, "factor", "mix factor must be in [0, 1]");
    c.closure(n.inputs.at("a").node, weight * (1.f - k), factors);
    c.closure(n.inputs.at("b").node, weight * k, factors);
  } else {
    auto fa = factors, fb = factors;
    fa.push_back({f, true});
    fb.push_back({f, false});
    c.closure(n.inputs.at("a").node, weight, fa);
    c.closure(n.inputs.at("b").node, weight, fb);
  }
}

}  // namespace

NodeSpec mix_node() {
  using K = NodeKind;
  using S = SocketType;
  return {"mix",
          K::light_integration,
          S::closure,
          "Linear blend (1 - factor) a + factor b.",
          {{"a", S::closure, "", "result where factor = 0"},
           {"b", S::closure, "", "result where factor = 1"},
           {"factor", S::scalar, "0.5", "blend factor in [0, 1] (a texture gives a spatially varying blend)"}},
          nullptr,
          compile_mix};
}

}  // namespace nytr::pbs
