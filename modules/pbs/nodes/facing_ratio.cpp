// The facing_ratio texture node: its manual and compile step (its evaluation: nodes/facing_ratio.h).
#include "pbs/nodes/facing_ratio.h"

#include <string>
#include <vector>

#include "pbs/graph.h"
#include "pbs/nodes/nodes.h"

namespace nytr::pbs {

namespace {

TexSlot compile_facing_ratio(TextureCompiler& c, const Node& t) {
  TexOp op;
  op.kind = TexOpKind::facing_ratio;
  return c.push(op, t);
}

}  // namespace

NodeSpec facing_ratio_node() {
  using K = NodeKind;
  using S = SocketType;
  return {"facing_ratio",
          K::texture,
          S::color,
          "|cos| of the angle between the shading normal and the direction to the viewer: 1 facing, 0 grazing.",
          {},
          compile_facing_ratio};
}

}  // namespace nytr::pbs
