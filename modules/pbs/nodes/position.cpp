// The position texture node: its manual and compile step (its evaluation: nodes/position.h).
#include "pbs/nodes/position.h"

#include <string>
#include <vector>

#include "pbs/graph.h"
#include "pbs/nodes/nodes.h"

namespace nytr::pbs {

namespace {

TexSlot compile_position(TextureCompiler& c, const Node& t) {
  TexOp op;
  op.kind = TexOpKind::position;
  op.mode = uint8_t(c.choice(t, "space", {"object", "world"}));
  return c.push(op, t);
}

}  // namespace

NodeSpec position_node() {
  using K = NodeKind;
  using S = SocketType;
  return {"position",
          K::texture,
          S::color,
          "The shading point's position.",
          {{"space", S::string, "\"world\"", "world | object (the geometry file's own coordinates)"}},
          compile_position};
}

}  // namespace nytr::pbs
