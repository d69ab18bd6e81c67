// The add light-integration node: its manual and compile step.
#include <string>
#include <vector>

#include "pbs/graph.h"
#include "pbs/nodes/nodes.h"

namespace nytr::pbs {

namespace {

void compile_add(ClosureCompiler& c, const Node& n, const Color& weight, const std::vector<WeightFactor>& factors) {
  c.closure(n.inputs.at("a").node, weight, factors);
  c.closure(n.inputs.at("b").node, weight, factors);
}

}  // namespace

NodeSpec add_node() {
  using K = NodeKind;
  using S = SocketType;
  return {"add",
          K::light_integration,
          S::closure,
          "The sum of two light-integration results.",
          {{"a", S::closure, "", "first term"}, {"b", S::closure, "", "second term"}},
          nullptr,
          compile_add};
}

}  // namespace nytr::pbs
