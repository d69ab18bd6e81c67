// The separate texture node: its manual and compile step (its evaluation: nodes/separate.h).
#include "pbs/nodes/separate.h"

#include <string>
#include <vector>

#include "pbs/graph.h"
#include "pbs/nodes/nodes.h"

namespace nytr::pbs {

namespace {

TexSlot compile_separate(TextureCompiler& c, const Node& t) {
  TexOp op;
  op.kind = TexOpKind::separate;
  op.mode = uint8_t(c.choice(t, "channel", {"r", "g", "b", "luminance", "average"}));
  op.in[0] = c.slot(t, "input");
  return c.push(op, t);
}

}  // namespace

NodeSpec separate_node() {
  using K = NodeKind;
  using S = SocketType;
  return {"separate",
          K::texture,
          S::color,
          "One channel of a colour, as grey: r, g, b, luminance (Rec.709) or average.",
          {{"input", S::color, "0", "the colour"}, {"channel", S::string, "\"r\"", "r | g | b | luminance | average"}},
          compile_separate};
}

}  // namespace nytr::pbs
