// The slope texture node: its manual and compile step (its evaluation: nodes/slope.h).
#include "pbs/nodes/slope.h"

#include <string>
#include <vector>

#include "pbs/graph.h"
#include "pbs/nodes/nodes.h"
#include "pbs/nodes/texture_params.h"

namespace nytr::pbs {

namespace {

TexSlot compile_slope(TextureCompiler& c, const Node& t) {
  TexOp op;
  op.kind = TexOpKind::slope;
  op.mode = up_axis_mode(c, t, false);
  return c.push(op, t);
}

}  // namespace

NodeSpec slope_node() {
  using K = NodeKind;
  using S = SocketType;
  return {"slope",
          K::texture,
          S::color,
          "Steepness in degrees: 0 flat, 90 vertical (angle of the shading normal to up).",
          {{"up", S::string, "\"z\"", "x | y | z: the up axis"}, {"space", S::string, "\"object\"", "object | world"}},
          compile_slope};
}

}  // namespace nytr::pbs
