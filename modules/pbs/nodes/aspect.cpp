// The aspect texture node: its manual and compile step (its evaluation: nodes/aspect.h).
#include "pbs/nodes/aspect.h"

#include <string>
#include <vector>

#include "pbs/graph.h"
#include "pbs/nodes/nodes.h"
#include "pbs/nodes/texture_params.h"

namespace nytr::pbs {

namespace {

TexSlot compile_aspect(TextureCompiler& c, const Node& t) {
  TexOp op;
  op.kind = TexOpKind::aspect;
  op.mode = up_axis_mode(c, t, true);
  return c.push(op, t);
}

}  // namespace

NodeSpec aspect_node() {
  using K = NodeKind;
  using S = SocketType;
  return {"aspect",
          K::texture,
          S::color,
          "The compass direction a slope faces (downhill), in degrees clockwise from north: 0 north, 90 east; "
          "0 on flat ground. z up: north +y, east +x (heightmaps); y up: north -z, east +x.",
          {{"up", S::string, "\"z\"", "y | z"}, {"space", S::string, "\"object\"", "object | world"}},
          compile_aspect};
}

}  // namespace nytr::pbs
