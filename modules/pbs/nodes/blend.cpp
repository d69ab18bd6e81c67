// The blend texture node: its manual and compile step (its evaluation: nodes/blend.h).
#include "pbs/nodes/blend.h"

#include <string>
#include <vector>

#include "pbs/graph.h"
#include "pbs/nodes/nodes.h"

namespace nytr::pbs {

namespace {

TexSlot compile_blend(TextureCompiler& c, const Node& t) {
  TexOp op;
  op.kind = TexOpKind::blend;
  op.in[0] = c.slot(t, "a");
  op.in[1] = c.slot(t, "b");
  op.in[2] = c.ranged(t, "factor", 0.f, 1.f);
  return c.push(op, t);
}

}  // namespace

NodeSpec blend_node() {
  using K = NodeKind;
  using S = SocketType;
  return {"blend",
          K::texture,
          S::color,
          "Linear blend of two textures: (1 - factor) a + factor b.",
          {{"a", S::color, "0", "value where factor = 0"},
           {"b", S::color, "1", "value where factor = 1"},
           {"factor", S::scalar, "0.5", "blend factor, clamped to [0, 1]"}},
          compile_blend};
}

}  // namespace nytr::pbs
