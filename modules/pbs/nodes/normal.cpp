// The normal texture node: its manual and compile step (its evaluation: nodes/normal.h).
#include "pbs/nodes/normal.h"

#include <string>
#include <vector>

#include "pbs/graph.h"
#include "pbs/nodes/nodes.h"

namespace nytr::pbs {

namespace {

TexSlot compile_normal(TextureCompiler& c, const Node& t) {
  TexOp op;
  op.kind = TexOpKind::normal;
  op.mode = uint8_t(c.choice(t, "space", {"object", "world"}));
  return c.push(op, t);
}

}  // namespace

NodeSpec normal_node() {
  using K = NodeKind;
  using S = SocketType;
  return {"normal",
          K::texture,
          S::color,
          "The shading normal, components in [-1, 1].",
          {{"space", S::string, "\"world\"", "world | object"}},
          compile_normal};
}

}  // namespace nytr::pbs
