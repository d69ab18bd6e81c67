// The elevation texture node: its manual and compile step (its evaluation: nodes/elevation.h).
#include "pbs/nodes/elevation.h"

#include <string>
#include <vector>

#include "pbs/graph.h"
#include "pbs/nodes/nodes.h"
#include "pbs/nodes/texture_params.h"

namespace nytr::pbs {

namespace {

TexSlot compile_elevation(TextureCompiler& c, const Node& t) {
  TexOp op;
  op.kind = TexOpKind::elevation;
  op.mode = up_axis_mode(c, t, false);
  return c.push(op, t);
}

}  // namespace

NodeSpec elevation_node() {
  using K = NodeKind;
  using S = SocketType;
  return {"elevation",
          K::texture,
          S::color,
          "Height of the shading point: its coordinate along the up axis (heightmaps: metres above the datum).",
          {{"up", S::string, "\"z\"", "x | y | z: the up axis (heightmaps are z up; meshes usually y up)"},
           {"space", S::string, "\"object\"", "object | world"}},
          compile_elevation};
}

}  // namespace nytr::pbs
