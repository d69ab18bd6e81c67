// The constant texture node: its manual and compile step (its evaluation: none (a constant slot, no op)).
#include <string>
#include <vector>

#include "pbs/graph.h"
#include "pbs/nodes/nodes.h"

namespace nytr::pbs {

namespace {

TexSlot compile_constant(TextureCompiler& c, const Node& t) { return c.slot(t, "value"); }

}  // namespace

NodeSpec constant_node() {
  using K = NodeKind;
  using S = SocketType;
  return {"constant",
          K::texture,
          S::color,
          "A constant value: a number (grey) or [r, g, b].",
          {{"value", S::color, "", "the value"}},
          compile_constant};
}

}  // namespace nytr::pbs
