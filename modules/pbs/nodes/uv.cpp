// The uv texture node: its manual and compile step (its evaluation: nodes/uv.h).
#include "pbs/nodes/uv.h"

#include <string>
#include <vector>

#include "pbs/graph.h"
#include "pbs/nodes/nodes.h"

namespace nytr::pbs {

namespace {

TexSlot compile_uv(TextureCompiler& c, const Node& t) {
  TexOp op;
  op.kind = TexOpKind::uv;
  return c.push(op, t);
}

}  // namespace

NodeSpec uv_node() {
  using K = NodeKind;
  using S = SocketType;
  return {"uv", K::texture, S::color, "The surface uv as (u, v, 0).", {}, compile_uv};
}

}  // namespace nytr::pbs
