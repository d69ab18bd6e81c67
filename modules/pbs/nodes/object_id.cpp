// The object_id texture node: its manual and compile step (its evaluation: nodes/object_id.h).
#include "pbs/nodes/object_id.h"

#include <string>
#include <vector>

#include "pbs/graph.h"
#include "pbs/nodes/nodes.h"

namespace nytr::pbs {

namespace {

TexSlot compile_object_id(TextureCompiler& c, const Node& t) {
  TexOp op;
  op.kind = TexOpKind::object_id;
  op.mode = uint8_t(c.choice(t, "output", {"id", "random"}));
  op.in[0] = c.ranged(t, "seed", 0.f, 65535.f);
  return c.push(op, t);
}

}  // namespace

NodeSpec object_id_node() {
  using K = NodeKind;
  using S = SocketType;
  return {"object_id",
          K::texture,
          S::color,
          "The object's id (its index in the EXR header's object list) as a number, or a random colour per object.",
          {{"output", S::string, "\"id\"", "id | random"},
           {"seed", S::scalar, "0", "random: a different integer in [0, 65535] gives other colours"}},
          compile_object_id};
}

}  // namespace nytr::pbs
