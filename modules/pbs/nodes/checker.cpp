// The checker texture node: its manual and compile step (its evaluation: nodes/checker.h).
#include "pbs/nodes/checker.h"

#include <string>
#include <vector>

#include "pbs/graph.h"
#include "pbs/nodes/nodes.h"
#include "pbs/nodes/texture_params.h"

namespace nytr::pbs {

namespace {

TexSlot compile_checker(TextureCompiler& c, const Node& t) {
  TexOp op;
  op.kind = TexOpKind::checker;
  op.mode = uint8_t(c.choice(t, "coordinates", kCoordinateNames));
  op.in[0] = c.slot(t, "color1");
  op.in[1] = c.slot(t, "color2");
  op.in[2] = c.slot(t, "scale");
  return c.push(op, t);
}

}  // namespace

NodeSpec checker_node() {
  using K = NodeKind;
  using S = SocketType;
  return {"checker",
          K::texture,
          S::color,
          "A checkerboard: color1 where floor(s x) + floor(s y) (+ floor(s z) in 3D) is even, color2 where odd; "
          "2D over uv, 3D over world or object position.",
          {{"color1", S::color, "0.8", "colour of the even cells"},
           {"color2", S::color, "0.2", "colour of the odd cells"},
           {"scale", S::scalar, "8", "cells per unit (per uv unit, or per scene unit in 3D)"},
           {"coordinates", S::string, "\"uv\"", "uv | world | object"}},
          compile_checker};
}

}  // namespace nytr::pbs
